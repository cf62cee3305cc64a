"""Atomic file writes: a temporary file in the same folder, fsynced, renamed over the target.

Either the old file or the complete new one is visible at every moment, and a process
killed midway leaves at most a stray temporary file (``.<name>.<random>.tmp``), which
:func:`is_temporary_file` recognises. :func:`atomic_writer` gives the temporary file to
write in pieces (a file too large to build in memory first); :func:`atomic_write_bytes`
and :func:`atomic_write_text` write bytes or text held in memory.
"""

from __future__ import annotations

import contextlib
import functools
import os
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO

__all__ = ["atomic_writer", "atomic_write_bytes", "atomic_write_text", "is_temporary_file"]

_TMP_PREFIX = "."
_TMP_SUFFIX = ".tmp"


def is_temporary_file(name: str) -> bool:
    """Whether the file name ``name`` is that of a temporary file an atomic write left."""
    return name.startswith(_TMP_PREFIX) and name.endswith(_TMP_SUFFIX)


def _fsync_dir(folder: Path) -> None:
    if os.name != "posix":  # pragma: no cover - directories cannot be fsynced there
        return
    fd = os.open(folder, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _read_umask() -> int:
    """The process umask, read without changing it where the OS allows."""
    # Linux >= 4.7: no race with threads
    with contextlib.suppress(OSError, ValueError), open("/proc/self/status",
                                                        encoding="ascii") as fh:
            for line in fh:
                if line.startswith("Umask:"):
                    return int(line.split()[1], 8)
    old = os.umask(0)  # elsewhere: the only portable way is to set it and put it back
    os.umask(old)
    return old


@functools.cache
def _new_file_mode() -> int:
    """The mode ``open()`` gives a new file: ``0o666`` less the umask (read once)."""
    return 0o666 & ~_read_umask()


@contextlib.contextmanager
def atomic_writer(path: str | os.PathLike[str]) -> Iterator[BinaryIO]:
    """A binary file to write ``path``'s new content in, put in place when the block ends.

    The file is a temporary one in ``path``'s folder (which must exist); when the block
    ends normally it is flushed, fsynced and renamed over ``path``, and the folder is
    fsynced. When the block raises (any exception, ``KeyboardInterrupt`` too) the
    temporary file is removed and ``path`` is left as it was. Either the old file or the
    complete new one is visible at every moment, and a process killed midway leaves no
    partial ``path``, only a stray temporary file. The file gets the permissions of an
    ordinarily created one (``0o666`` less the umask), not the private ``0o600`` of a
    temporary file.
    """
    target = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f"{_TMP_PREFIX}{target.name}.", suffix=_TMP_SUFFIX,
                               dir=target.parent)
    try:
        if hasattr(os, "fchmod"):  # pragma: no branch - absent on Windows before 3.13
            os.fchmod(fd, _new_file_mode())
        with os.fdopen(fd, "wb") as fh:
            yield fh
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, target)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(tmp)
        raise
    _fsync_dir(target.parent)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` atomically (:func:`atomic_writer`: temp file in the same
    folder, fsync, rename); the folder must exist."""
    with atomic_writer(path) as fh:
        fh.write(data)
    return Path(path)


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """:func:`atomic_write_bytes` of ``text`` encoded as UTF-8."""
    return atomic_write_bytes(path, text.encode("utf-8"))
