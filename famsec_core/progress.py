"""Progress bars that show on a terminal and stay silent everywhere else.

``progress=None`` (the default everywhere in famsec) shows a tqdm bar on standard error
only when it is a terminal and the ``CI`` environment variable is unset; ``False``
silences it; ``True`` forces it; a callable ``f(done, total)`` receives the counts
instead (for callers that draw their own, e.g. one bar per experiment).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Callable
from typing import Any, TextIO

from tqdm import tqdm

__all__ = ["ProgressSpec", "progress_enabled", "Progress"]

#: What a ``progress`` argument may be.
ProgressSpec = bool | None | Callable[[int, int], Any]


def progress_enabled(flag: bool | None, stream: TextIO | None = None) -> bool:
    """Whether a bar should be drawn for ``flag`` (None: only on a terminal, not in CI)."""
    if flag is not None:
        return bool(flag)
    if os.environ.get("CI"):
        return False
    stream = sys.stderr if stream is None else stream
    try:
        return bool(stream.isatty())
    except (AttributeError, ValueError):  # closed or replaced streams
        return False


class _Bar(tqdm):
    # No monitor thread: engines fork worker processes while a bar is open, and a
    # process that forks should have no other threads.
    monitor_interval = 0


class Progress:
    """Counts finished units of ``total``; draws a bar or calls back as ``spec`` says."""

    def __init__(self, total: int, spec: ProgressSpec = None, *, desc: str = "",
                 unit: str = "it") -> None:
        self.total, self.done = int(total), 0
        self._callback = spec if callable(spec) and not isinstance(spec, bool) else None
        self._bar = None
        if self._callback is None and progress_enabled(spec):  # type: ignore[arg-type]
            self._bar = _Bar(total=self.total, desc=desc or None, unit=unit,
                             file=sys.stderr, leave=False, dynamic_ncols=True,
                             mininterval=0.2)

    @property
    def visible(self) -> bool:
        """Whether anyone watches (a bar is drawn or a callback is set)."""
        return self._bar is not None or self._callback is not None

    def update(self, n: int) -> None:
        self.done += n
        if self._bar is not None:
            self._bar.update(n)
        if self._callback is not None:
            self._callback(self.done, self.total)

    def close(self) -> None:
        if self._bar is not None:
            self._bar.close()
            self._bar = None

    def __enter__(self) -> Progress:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
