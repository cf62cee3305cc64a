"""Where a recording goes, and whether one is written at all (``RERUN=off``).

Nothing here imports rerun, so the checks are cheap enough to run before any work starts.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from pathlib import Path

from famsec_core.errors import ParameterError

__all__ = ["RECORDING_SUFFIX", "check_recording_path", "recording_enabled"]

#: The viewer recognises recordings by this extension.
RECORDING_SUFFIX = ".rrd"

_OFF = {"0", "off", "false"}


def recording_enabled(environ: Mapping[str, str] | None = None) -> bool:
    """False when the ``RERUN`` environment variable is ``off`` (or ``0``/``false``).

    The same values the rerun SDK itself treats as "logging disabled" (case-insensitive);
    any other value, or none, leaves recording on.
    """
    env = os.environ if environ is None else environ
    return env.get("RERUN", "").strip().lower() not in _OFF


def check_recording_path(path: str | os.PathLike[str]) -> Path:
    """Validate a recording path and return it as an absolute ``Path``.

    Raises ``ParameterError`` (naming the path and what is allowed) when the name does not end
    in ``.rrd``, names a folder, or its folder is missing, not a folder or not writable. Writes
    nothing.
    """
    try:
        p = Path(os.fspath(path)).expanduser()
    except TypeError:
        raise ParameterError(
            f"rerun recording path {path!r} must be a file path ending in {RECORDING_SUFFIX}"
        ) from None
    if not p.name or p.suffix.lower() != RECORDING_SUFFIX:
        raise ParameterError(
            f"rerun recording path {str(path)!r} must end in {RECORDING_SUFFIX} "
            "(the rerun viewer recognises recordings by that extension)")
    p = p.absolute()
    if p.is_dir():
        raise ParameterError(
            f"rerun recording path {str(path)!r} is a folder; give a file name ending in "
            f"{RECORDING_SUFFIX}")
    parent = p.parent
    if not parent.exists():
        raise ParameterError(
            f"the folder {str(parent)!r} of rerun recording path {str(path)!r} does not exist; "
            "create it first or choose an existing folder")
    if not parent.is_dir():
        raise ParameterError(
            f"{str(parent)!r}, the folder of rerun recording path {str(path)!r}, is not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParameterError(
            f"the folder {str(parent)!r} of rerun recording path {str(path)!r} is not writable")
    return p
