"""Writing an experiment's outputs: CSV tables and a JSON summary (atomically), figures."""

from __future__ import annotations

import csv
import io
import json
import platform
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from types import ModuleType
from typing import Any

from famsec_core import versions
from famsec_core.atomic_files import atomic_write_text
from famsec_core.extras import has_extra
from famsec_core.values import to_jsonable

__all__ = ["write_csv", "write_json", "package_versions", "draw_figures"]

_PACKAGES = ("famsec", "numpy", "scipy", "numba", "networkx", "scikit-learn",
             "xgboost-cpu", "matplotlib")


def package_versions() -> dict[str, str]:
    """Python, the platform and the versions of the packages that produced the results."""
    return {**versions.package_versions(_PACKAGES), "platform": platform.platform()}


def write_csv(path: Path, rows: Sequence[Mapping[str, Any]]) -> Path:
    """Write ``rows`` (dicts with the same keys, in order of first appearance) as CSV."""
    fields: list[str] = []
    for row in rows:
        fields += [k for k in row if k not in fields]
    buf = io.StringIO()
    writer = csv.DictWriter(buf, fieldnames=fields, lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({k: _cell(row.get(k)) for k in fields})
    return atomic_write_text(path, buf.getvalue())


def _cell(value: Any) -> Any:
    if isinstance(value, float):
        return repr(value)
    return "" if value is None else value


def write_json(path: Path, obj: Any) -> Path:
    return atomic_write_text(path, json.dumps(to_jsonable(obj), indent=2, allow_nan=False)
                             + "\n")


def draw_figures(draw: Callable[[ModuleType], list[Path]]) -> list[Path]:
    """The figures ``draw`` makes with :mod:`famsec_paper.figures`; none without matplotlib
    (``famsec reproduce`` then says so once: the figures need the ``figures`` extra)."""
    if not has_extra("figures"):
        return []
    from . import figures

    return draw(figures)
