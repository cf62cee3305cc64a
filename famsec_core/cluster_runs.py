"""Many simulations as tasks on a dask cluster, assembled in this process.

Each simulation of a batch (a *setting*: task, solver, episodes, seed) is cut into
contiguous chunks of episodes, and each chunk is one dask task that carries everything it
needs: the pickled task and solver, the run seed and its episode range (a worker keeps the
tasks it unpickled, so a sweep's settings on one task share it as they do locally). Its
result therefore depends on its arguments alone (episode ``i`` draws from the three
streams of the ``i``-th seed sequence spawned from the run seed, wherever it runs). Tasks
are submitted with unique keys and ``pure=False``: dask's pure keys would compute
identical arguments once. The results come back as the engine's chunks (episode tables); a
setting is handed to ``on_done`` as soon as its last chunk is in (the caller writes the
result store, so workers need no shared disk). A worker that dies mid-task has its tasks
rerun by dask elsewhere, with the same result. Every chunk also returns the code
fingerprints of the worker, and a worker running other code than this process stops the
run (its numbers would not be this code's).
"""

from __future__ import annotations

import hashlib
import math
import pickle
import threading
import time
import uuid
from collections import OrderedDict
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import attrs

from .chunk_runner import (
    CHUNKS_PER_WORKER,
    ChunkedRun,
    _adopt,
    _Job,
    _run_chunk,
    _Runner,
    _split,
    _state_for,
)
from .components import Solver, Task
from .progress import Progress
from .scheduler import SchedulerError, cluster_slots
from .values import EpisodeStart, EpisodeTable
from .versions import code_versions

__all__ = ["ClusterRun", "chunks_per_setting", "run_on_cluster", "MANY_SETTINGS_PER_SLOT"]

#: A batch with at least this many settings per worker thread sends each setting whole:
#: with so many tasks the load balances without cutting them.
MANY_SETTINGS_PER_SLOT = 8


@attrs.frozen
class ClusterRun:
    """One setting of a batch, its arguments checked by the engine."""

    task: Task
    solver: Solver
    episodes: int
    seed: int
    max_steps: int
    record: bool
    #: The code fingerprints of this process (the simulation spec's ``versions``).
    versions: Mapping[str, Any]
    #: The run's first episode (a batch of a longer run; 0: from the start).
    start: int = 0
    #: Where every episode begins (None: a drawn initial state).
    begin: EpisodeStart | None = None


def chunks_per_setting(settings: int, episodes: int, slots: int) -> int:
    """The chunks one setting of ``episodes`` is cut into, in a batch of ``settings`` on
    ``slots`` worker threads: enough tasks in all for every thread to take
    ``CHUNKS_PER_WORKER``, and at least ``slots`` per setting (so the costliest setting
    is spread too) unless the batch has :data:`MANY_SETTINGS_PER_SLOT` settings per
    thread; never more than its episodes."""
    per = math.ceil(CHUNKS_PER_WORKER * slots / max(1, settings))
    if settings < MANY_SETTINGS_PER_SLOT * slots:
        per = max(per, slots)
    return max(1, min(per, episodes))


#: Tasks unpickled on this worker, by the sha256 of their pickle: the settings of a sweep
#: share one task object (and what it caches, e.g. its tabular export), as they do locally.
_TASKS: OrderedDict[str, Task] = OrderedDict()
_TASKS_KEEP = 8
_TASKS_LOCK = threading.Lock()


def _task_from(blob: bytes) -> Task:
    digest = hashlib.sha256(blob).hexdigest()
    with _TASKS_LOCK:
        task = _TASKS.get(digest)
        if task is None:
            task = pickle.loads(blob)
            _TASKS[digest] = task
            while len(_TASKS) > _TASKS_KEEP:
                _TASKS.popitem(last=False)
        return task


def _cluster_chunk(job: _Job, lo: int, hi: int, task_blob: bytes, solver_blob: bytes
                   ) -> tuple[tuple[int, EpisodeTable, str], Mapping[str, Any]]:
    """A chunk on a dask worker: its episode table and the worker's code fingerprints."""
    try:
        task, solver = _task_from(task_blob), pickle.loads(solver_blob)
    except (ImportError, AttributeError) as exc:
        # The class of the task or solver is not installed on this worker.
        raise SchedulerError(f"a dask worker cannot load the task or solver ({exc}); "
                             "install the same famsec and plugins on every worker") from None
    _adopt(job, task, solver)
    state = _state_for(job)
    result = _run_chunk(job, lo, hi)
    return result, code_versions(task=state.task, solver=state.solver)


def _killed_worker() -> type[BaseException]:
    try:
        from distributed.scheduler import KilledWorker
    except ImportError:  # pragma: no cover - moved in another dask release
        return type("_NeverRaised", (Exception,), {})
    return KilledWorker


def run_on_cluster(client: Any, runs: Sequence[ClusterRun], *, bar: Progress,
                   on_done: Callable[[int, ChunkedRun, float], Any]) -> None:
    """Simulate every setting of ``runs`` on ``client``'s cluster.

    ``on_done(i, run, seconds)`` receives setting ``i``'s run (its table in episode order) as
    soon as its last chunk arrives, with the seconds since the batch was submitted;
    ``bar`` advances by each chunk's episodes as it arrives.
    """
    from distributed import as_completed

    if not runs:
        return
    slots = cluster_slots(client)
    address = getattr(client.scheduler, "address", None) or "the dask scheduler"
    t0 = time.perf_counter()
    owners: dict[Any, tuple[int, _Runner]] = {}
    blobs: dict[int, bytes] = {}
    pending: dict[int, int] = {}
    for i, run in enumerate(runs):
        job = _Job(uuid.uuid4().hex, run.seed, run.max_steps, run.record, begin=run.begin)
        task_blob = blobs.get(id(run.task))
        if task_blob is None:
            task_blob = blobs[id(run.task)] = pickle.dumps(run.task)
        solver_blob = pickle.dumps(run.solver)
        runner = _Runner(run.task, run.solver, job, run.episodes, bar, run.start)
        runner.method, runner.workers_used = "dask", slots
        ranges = _split(run.start, run.start + run.episodes,
                        chunks_per_setting(len(runs), run.episodes, slots))
        pending[i] = len(ranges)
        for lo, hi in ranges:
            fut = client.submit(_cluster_chunk, job, lo, hi, task_blob, solver_blob,
                                pure=False, key=f"famsec-chunk-{job.run_id}-{lo}")
            owners[fut] = (i, runner)
    killed = _killed_worker()
    try:
        for fut in as_completed(list(owners)):
            i, runner = owners.pop(fut)
            try:
                result, versions = fut.result()
            except killed as exc:
                raise SchedulerError(f"a chunk of {runs[i].solver.label()} on "
                                     f"{runs[i].task.label()} killed every dask worker that "
                                     f"ran it ({address}): {exc}") from None
            if dict(versions) != dict(runs[i].versions):
                raise SchedulerError(_versions_message(address, runs[i].versions, versions))
            runner._take_packed(result)
            pending[i] -= 1
            if pending[i] == 0:
                on_done(i, runner.finish(), time.perf_counter() - t0)
    except BaseException:
        if owners:
            client.cancel(list(owners))
        raise


def _versions_message(address: str, here: Mapping[str, Any], there: Mapping[str, Any]
                      ) -> str:
    differ = sorted(k for k in {*here, *there} if here.get(k) != there.get(k))
    detail = "; ".join(f"{k}: {here.get(k)!r} here, {there.get(k)!r} on the worker"
                       for k in differ[:3])
    return (f"a dask worker of {address} runs other code than this process ({detail}); "
            "install the same famsec and plugins on every worker")

