"""The ``rerun`` plugin's entry point.

famsec_rerun is a library (``famsec_rerun.TraceRecorder``) that ``famsec reproduce --rerun``
calls; it registers no components or commands. This module exists so plugin discovery
lists the distribution, and it stays import-light: rerun itself loads only when a
recorder is made.
"""

from __future__ import annotations

__all__: list[str] = []
