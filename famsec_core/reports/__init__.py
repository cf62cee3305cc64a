"""famsec's HTML reports: shared page pieces, inline SVG figures, the assessment page."""

from __future__ import annotations

from .assessment import assessment_page
from .figures import IntervalPanel, IntervalRow, interval_chart
from .page import badge, bullet_list, details, escape, page, png_image, table

__all__ = ["assessment_page", "IntervalPanel", "IntervalRow", "interval_chart", "page",
           "badge", "table", "details", "bullet_list", "png_image", "escape"]
