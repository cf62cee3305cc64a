"""How many more processes (and threads: the kernel counts both) this process may start.

Two limits can stop a worker pool before memory or CPUs do: the per-user limit
``RLIMIT_NPROC`` (``ulimit -u``; root is exempt from it), which counts every thread of
every process of the user, and a control group's ``pids.max`` (containers), which counts
those of the group. :func:`process_room` reports the smaller room left under them, so
``--workers`` can be refused in one line before any work instead of failing mid-start.
"""

from __future__ import annotations

import os
from pathlib import Path

import attrs

__all__ = ["ProcessRoom", "process_room", "cgroup_room", "POOL_THREADS"]

#: Threads a local pool adds to the parent besides its worker processes (the pool's
#: manager thread and its queue's feeder thread, and one to spare).
POOL_THREADS = 3


@attrs.frozen
class ProcessRoom:
    """``free`` more tasks (processes or threads) may start under ``limit``, which
    names the limit in words (``RLIMIT_NPROC 64 for this user, 60 in use``)."""

    free: int
    limit: str


def process_room(cgroup_root: str = "/sys/fs/cgroup") -> ProcessRoom | None:
    """The tightest room left under ``RLIMIT_NPROC`` and the cgroup's ``pids.max``, or
    None when neither limit applies (or the OS does not say)."""
    rooms = [r for r in (_rlimit_room(), _cgroup_room(Path(cgroup_root))) if r is not None]
    return min(rooms, key=lambda r: r.free) if rooms else None


def _rlimit_room() -> ProcessRoom | None:
    try:
        import resource
    except ImportError:  # pragma: no cover - not POSIX
        return None
    soft, _ = resource.getrlimit(resource.RLIMIT_NPROC)
    uid = os.getuid()
    if soft == resource.RLIM_INFINITY or uid == 0:
        return None
    used = _tasks_of_user(uid)
    if used is None:
        return None
    return ProcessRoom(max(0, soft - used),
                       f"RLIMIT_NPROC {soft} for this user, {used} in use")


def _tasks_of_user(uid: int) -> int | None:
    """Threads of every process whose real user is ``uid`` (what RLIMIT_NPROC counts)."""
    proc = Path("/proc")
    if not proc.is_dir():
        return None
    total = 0
    for entry in proc.iterdir():
        if not entry.name.isdigit():
            continue
        try:
            real_uid = threads = None
            for line in (entry / "status").read_text(encoding="ascii",
                                                     errors="replace").splitlines():
                if line.startswith("Uid:"):
                    real_uid = int(line.split()[1])
                elif line.startswith("Threads:"):
                    threads = int(line.split()[1])
            if real_uid == uid and threads is not None:
                total += threads
        except (OSError, ValueError, IndexError):
            continue  # the process ended while being read
    return total


def _cgroup_room(root: Path) -> ProcessRoom | None:
    try:
        lines = Path("/proc/self/cgroup").read_text(encoding="ascii").splitlines()
    except OSError:
        return None
    return cgroup_room(root, lines)


def cgroup_room(root: Path, cgroup_lines: list[str]) -> ProcessRoom | None:
    """The room under ``pids.max`` of the cgroup that ``cgroup_lines`` (the lines of
    ``/proc/self/cgroup``) place this process in, under the cgroup folder ``root``."""
    folder = _pids_folder(root, cgroup_lines)
    if folder is None:
        return None
    try:
        text = (folder / "pids.max").read_text(encoding="ascii").strip()
        if text == "max":
            return None
        cap, used = int(text), int((folder / "pids.current").read_text(encoding="ascii"))
    except (OSError, ValueError):
        return None
    return ProcessRoom(max(0, cap - used), f"the control group's pids.max {cap}, "
                                           f"{used} in use")


def _pids_folder(root: Path, lines: list[str]) -> Path | None:
    """The cgroup folder holding ``pids.max`` (cgroup v2, or v1's pids controller)."""
    for line in lines:
        parts = line.split(":", 2)
        if len(parts) != 3:
            continue
        _, controllers, path = parts
        if controllers == "":
            folder = root / path.lstrip("/")
        elif "pids" in controllers.split(","):
            folder = root / "pids" / path.lstrip("/")
        else:
            continue
        if (folder / "pids.max").is_file():
            return folder
    return None
