"""What this machine can hold: the usable CPUs, the available memory, and the bounds
famsec derives from them (worker processes, episodes held in memory).

A request beyond a bound is refused with one :class:`~famsec_core.errors.ParameterError`
line naming the value, the limit and why, before any work starts: ``--workers 400`` on 2
CPUs, or a run whose episode records would not fit in the memory available.
"""

from __future__ import annotations

import os
from collections.abc import Sequence

from .errors import ParameterError
from .process_limits import POOL_THREADS, process_room

__all__ = ["usable_cpus", "available_memory", "WORKERS_PER_CPU", "WORKER_BYTES",
           "EPISODE_BYTES", "RECORD_EPISODE_BYTES", "KEPT_EPISODE_BYTES",
           "RECORD_KEPT_EPISODE_BYTES", "batch_bytes", "worker_limit", "check_workers",
           "check_fits", "describe_bytes"]

#: Worker processes allowed per usable CPU (more only queue for the same cores).
WORKERS_PER_CPU = 4
#: Memory a worker process is assumed to need (a forked interpreter with numpy, numba and
#: the task): the worker bound also keeps ``workers * WORKER_BYTES`` within the memory
#: available.
WORKER_BYTES = 100 * 2**20
#: Memory one episode is assumed to take at the peak of a run: about twice the most the
#: VIP escort with value iteration measured over 10 million episodes (peak RSS above the
#: interpreter's), 145 bytes, whether the run is not stored, written to the store with
#: ``--json`` or served from it (97 bytes): the store's entries are written and read as
#: streams, so the peak is the run's own episode table. docs/reliability.md has the
#: measurements.
EPISODE_BYTES = 300
#: The same for a run with ``record``: about twice the 661 bytes measured with the store
#: and ``--json`` (the per-step and per-state columns; more for tasks with longer
#: episodes than the VIP escort's, whose steps the estimate does not know beforehand).
RECORD_EPISODE_BYTES = 1400
#: Memory a finished run keeps per episode while later runs of its batch go on (its
#: episode table: 56 bytes measured, reward, discounted return, steps, outcome, index and
#: seed stream), about twice what was measured, as above.
KEPT_EPISODE_BYTES = 120
#: The same for a recorded run (589 bytes measured for the VIP escort's recorded table).
RECORD_KEPT_EPISODE_BYTES = 1200

def usable_cpus() -> int:
    """The CPUs this process may run on (its affinity mask where the OS has one)."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not on Linux
        return max(1, os.cpu_count() or 1)


def available_memory() -> int | None:
    """Bytes of memory available to new work (Linux ``MemAvailable``, else the physical
    memory from ``sysconf``), or None when the OS does not say."""
    try:
        with open("/proc/meminfo", encoding="ascii") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    try:
        return int(os.sysconf("SC_PAGE_SIZE")) * int(os.sysconf("SC_AVPHYS_PAGES"))
    except (AttributeError, ValueError, OSError):  # pragma: no cover - not POSIX
        return None


def describe_bytes(n: float) -> str:
    """``n`` bytes for people: ``3.2 GiB``, ``512 MiB``."""
    for unit, size in (("TiB", 2**40), ("GiB", 2**30), ("MiB", 2**20), ("KiB", 2**10)):
        if n >= size:
            return f"{n / size:.1f} {unit}"
    return f"{int(n)} B"


def worker_limit() -> tuple[int, str]:
    """The most worker processes allowed here, and why: :data:`WORKERS_PER_CPU` per usable
    CPU, no more than the available memory holds at :data:`WORKER_BYTES` each, and no
    more than the limits on processes and threads leave room for
    (:func:`~famsec_core.process_limits.process_room`)."""
    cpus = usable_cpus()
    limit, why = WORKERS_PER_CPU * cpus, f"{WORKERS_PER_CPU} per usable CPU, of {cpus}"
    memory = available_memory()
    if memory is not None and memory // WORKER_BYTES < limit:
        limit = max(1, memory // WORKER_BYTES)
        why = (f"{describe_bytes(WORKER_BYTES)} each in the {describe_bytes(memory)} of "
               "memory available")
    room = process_room()
    # This process is one of the workers; the others are processes, plus the pool's
    # threads in this one.
    if room is not None and room.free - POOL_THREADS + 1 < limit:
        limit = max(1, room.free - POOL_THREADS + 1)
        why = f"the room left for processes and threads: {room.limit}"
    return limit, why


def check_workers(workers: int, option: str = "--workers") -> int:
    """``workers`` if within :func:`worker_limit`, else a ParameterError saying the limit."""
    limit, why = worker_limit()
    if workers > limit:
        raise ParameterError(f"{option} {workers}: at most {limit} worker processes on this "
                             f"machine ({why})")
    return workers


def batch_bytes(runs: Sequence[tuple[int, bool]]) -> float:
    """The memory estimated for a batch of runs ``(episodes, record)`` done one after
    another, every finished run kept until the batch ends: all the runs' kept tables,
    plus the largest peak of one run above its own kept table."""
    kept = [n * (RECORD_KEPT_EPISODE_BYTES if rec else KEPT_EPISODE_BYTES) for n, rec in runs]
    peaks = [n * (RECORD_EPISODE_BYTES if rec else EPISODE_BYTES) for n, rec in runs]
    return float(sum(kept) + max((p - k for p, k in zip(peaks, kept, strict=True)),
                                 default=0))


def check_fits(needed: float, what: str) -> None:
    """Refuse work whose estimated memory ``needed`` (bytes) exceeds what is available;
    ``what`` names the request (``episodes=1000000000``)."""
    memory = available_memory()
    if memory is not None and needed > memory:
        raise ParameterError(f"{what} needs about {describe_bytes(needed)} of memory and "
                             f"{describe_bytes(memory)} is available; ask for less")
