"""Entity paths: validation and joining, so every path in a recording is well formed."""

from __future__ import annotations

import re

from famsec_core.errors import ParameterError

__all__ = ["entity_path", "child", "check_timeline"]

_PART = re.compile(r"[A-Za-z0-9_.\-]+")
_TIMELINE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")


def entity_path(entity: str) -> str:
    """Normalise ``"a/b"`` or ``"/a/b"`` to ``"/a/b"``.

    Each part may hold letters, digits, ``_``, ``-`` and ``.`` (nothing rerun would have to
    escape). Raises ``ParameterError`` otherwise.
    """
    if not isinstance(entity, str):
        raise ParameterError(f"entity path {entity!r} must be a string such as 'episodes/ep0'")
    parts = entity.strip("/").split("/")
    for part in parts:
        if not _PART.fullmatch(part):
            raise ParameterError(
                f"entity path {entity!r} has the part {part!r}; parts are separated by '/' and "
                "may hold only letters, digits, '_', '-' and '.'")
    return "/" + "/".join(parts)


def child(parent: str, *names: str) -> str:
    """``parent`` (already normalised) with ``names`` appended."""
    return "/".join((parent, *names))


def check_timeline(name: str) -> str:
    """A timeline name: a letter or ``_`` followed by letters, digits or ``_``."""
    if not isinstance(name, str) or not _TIMELINE.fullmatch(name):
        raise ParameterError(
            f"timeline name {name!r} must be a word of letters, digits and '_' (e.g. 'depth')")
    if name in ("log_time", "log_tick"):
        raise ParameterError(f"timeline name {name!r} is reserved by rerun; choose another")
    return name
