"""How ``famsec`` meets signals and Python warnings: SIGTERM as Ctrl-C, warnings as lines.

- :func:`sigterm_as_interrupt`: while a command runs, SIGTERM raises :class:`Terminated`,
  a ``KeyboardInterrupt``, so every path that handles Ctrl-C (the store keeps what has
  finished, atomic writes leave no partial file, worker pools are stopped) handles a
  ``kill`` alike; ``famsec`` then exits with status 143.
- :func:`one_line_warnings`: every Python warning (famsec's own, numpy's overflow,
  scikit-learn's convergence, ...) is printed as one line ``famsec: warning: ...``, not
  as the default two lines naming a source file and a line of code.
"""

from __future__ import annotations

import contextlib
import signal
import sys
import threading
import warnings
from collections.abc import Iterator
from types import FrameType
from typing import TextIO

from ..plugins import loaded_plugin_of

__all__ = ["Terminated", "sigterm_as_interrupt", "one_line_warnings", "warning_line"]

_DEFAULT_IMPL = getattr(warnings, "_showwarnmsg_impl", None)


class Terminated(KeyboardInterrupt):
    """SIGTERM arrived: handled exactly as Ctrl-C (a ``KeyboardInterrupt``)."""


def _raise_terminated(signum: int, frame: FrameType | None) -> None:
    raise Terminated()


@contextlib.contextmanager
def sigterm_as_interrupt() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Terminated` (main thread only; elsewhere
    nothing changes). The previous handler is put back afterwards."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


def warning_line(message: Warning | str, category: type[Warning], filename: str) -> str:
    """The one line a warning is printed as: ``famsec: warning: MESSAGE``; a warning from
    outside famsec also names its category and package (``(RuntimeWarning from numpy)``),
    or the plugin whose package it is (``(UserWarning from plugin 'bandit')``)."""
    text = " ".join(str(message).split())
    package = _package_of(filename)
    if package in ("famsec_core", "") or package.startswith("famsec_"):
        return f"famsec: warning: {text}"
    plugin = loaded_plugin_of(package)
    source = package if plugin is None else f"plugin {plugin!r}"
    return f"famsec: warning: {text} ({category.__name__} from {source})"


def _package_of(filename: str) -> str:
    parts = filename.replace("\\", "/").split("/")
    if "site-packages" in parts:
        rest = parts[parts.index("site-packages") + 1:]
        return rest[0].removesuffix(".py") if rest else ""
    for i in range(len(parts) - 1, -1, -1):  # the famsec checkout: .../famsec_x/...
        if parts[i].startswith("famsec_"):
            return parts[i]
    return parts[-1].removesuffix(".py") if parts else ""


def _show(message: Warning | str, category: type[Warning], filename: str, lineno: int,
          file: TextIO | None = None, line: str | None = None) -> None:
    stream = file if file is not None else sys.stderr
    with contextlib.suppress(OSError, ValueError):
        print(warning_line(message, category, filename), file=stream)


@contextlib.contextmanager
def one_line_warnings(*, force: bool = False) -> Iterator[None]:
    """Within the block, warnings print as :func:`warning_line`. Left alone (unless
    ``force``) while something records warnings (pytest, ``catch_warnings(record=True)``),
    so the recorder still sees them."""
    recording = getattr(warnings, "_showwarnmsg_impl", None) is not _DEFAULT_IMPL or \
        warnings.showwarning is not getattr(warnings, "_showwarning_orig", warnings.showwarning)
    if recording and not force:
        yield
        return
    with warnings.catch_warnings():
        warnings.showwarning = _show
        yield

