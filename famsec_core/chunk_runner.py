"""Where a simulation's episodes run: chunks in this process, on forked workers, or on an
executor, and the pilot that chooses.

Contiguous chunks of episodes run on local worker processes (``fork``ed, so they inherit
the parent's warm state; see ``docs/engine.md`` for the rule and its reasons), or on any
``concurrent.futures.Executor``. With ``workers=None`` a short pilot decides whether a
pool is worth its start-up; small runs stay in-process. Each chunk goes first to
``solver.run_episodes`` (the batch path) and, when that returns None, to
:func:`~famsec_core.episode_runner.run_episode` (the Python path). Records travel
between processes as columns and are put back in episode order. :func:`run_chunks` is
what :func:`famsec_core.engine.simulate` calls.
"""

from __future__ import annotations

import contextlib
import gc
import math
import multiprocessing
import os
import pickle
import signal
import threading
import time
import uuid
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import Executor, Future, ProcessPoolExecutor, as_completed
from typing import Any

import attrs

from . import contracts
from .components import Policy, Solver, Task
from .episode_runner import run_episode
from .errors import FamsecError, ParameterError
from .progress import Progress
from .seeding import EpisodeSeeds
from .values import EpisodeRecord

__all__ = [
    "ChunkedRun",
    "run_chunks",
    "default_workers",
    "start_method",
    "MAX_AUTO_WORKERS",
    "IN_PROCESS_BELOW_S",
    "CHUNKS_PER_WORKER",
    "START_METHOD_ENV",
]

#: Upper bound on the workers ``workers=None`` picks (also bounded by the CPUs).
MAX_AUTO_WORKERS = 16
#: With ``workers=None``, a run whose projected remaining time after the pilot is below
#: this many seconds finishes in-process (a forked pool of two costs about 10-20 ms).
IN_PROCESS_BELOW_S = 0.1
#: Chunks per worker process: balances load and gives the progress bar its steps.
CHUNKS_PER_WORKER = 4
#: Overrides the start method of local worker processes (fork, forkserver or spawn).
START_METHOD_ENV = "FAMSEC_START_METHOD"


# -- worker-side state ---------------------------------------------------------------------

@attrs.define
class _RunState:
    """The components of one run inside one process (or thread), with the solved policy."""

    task: Task
    solver: Solver
    seed: int
    pid: int = attrs.field(factory=os.getpid)
    policy: Policy | None = None

    def get_policy(self) -> Policy:
        if self.policy is None:
            self.policy = contracts.solve(self.solver, self.task, self.seed)
        return self.policy


@attrs.frozen
class _Job:
    """What every chunk of a run needs; ``components`` is the pickled (task, solver)."""

    run_id: str
    seed: int
    max_steps: int
    record: bool
    components: bytes | None = None


#: Run states a parent registers before forking its pool; children find them here.
_INHERITED: dict[str, _RunState] = {}
#: Per-thread run states unpickled from jobs (executor workers).
_LOCAL = threading.local()
_LOCAL_KEEP = 4
#: In-process runs are cut into this many chunks when a progress bar or callback shows.
_LOCAL_CHUNKS = 20


def _state_for(job: _Job) -> _RunState:
    inherited = _INHERITED.get(job.run_id)
    if inherited is not None and inherited.pid != os.getpid():
        return inherited  # a forked child: the parent's warm objects
    cache: dict[str, _RunState] = getattr(_LOCAL, "runs", None) or {}
    _LOCAL.runs = cache
    state = cache.get(job.run_id)
    if state is None:
        if job.components is None:
            raise FamsecError("engine worker received a chunk without its components "
                              "(a non-forked worker needs them pickled)")
        task, solver = pickle.loads(job.components)
        state = _RunState(task, solver, job.seed)
        while len(cache) >= _LOCAL_KEEP:
            cache.pop(next(iter(cache)))
        cache[job.run_id] = state
    return state


def _adopt(job: _Job, task: Task, solver: Solver) -> None:
    """Make ``task`` and ``solver`` the components of ``job`` in this thread (a worker that
    received them another way than pickled in the job)."""
    cache: dict[str, _RunState] = getattr(_LOCAL, "runs", None) or {}
    _LOCAL.runs = cache
    if job.run_id not in cache:
        while len(cache) >= _LOCAL_KEEP:
            cache.pop(next(iter(cache)))
        cache[job.run_id] = _RunState(task, solver, job.seed)


def _simulate_range(state: _RunState, job: _Job, lo: int, hi: int
                    ) -> tuple[list[EpisodeRecord], str]:
    """Episodes ``lo .. hi - 1``: the solver's batch path if it has one, else Python."""
    seeds = EpisodeSeeds(job.seed, lo, hi)
    with contracts.calling(state.solver, "run_episodes()"):
        batch = state.solver.run_episodes(state.task, seeds, job.max_steps, job.record)
        records = None if batch is None else list(batch)
    if records is not None:
        if len(records) != hi - lo:
            raise contracts.broken(state.solver, f"run_episodes() returned {len(records)} "
                                   f"records for {hi - lo} seeds")
        for i, rec in enumerate(records):
            if type(rec) is not EpisodeRecord and not isinstance(rec, EpisodeRecord):
                raise contracts.broken(state.solver, f"run_episodes() returned a "
                                       f"{type(rec).__name__}; expected EpisodeRecord")
            if rec.index != lo + i:
                # Records come back indexed by position in ``seeds``; these objects are
                # fresh and the engine's alone, so the offset is set in place (attrs.evolve
                # would cost more than a compiled episode).
                object.__setattr__(rec, "index", lo + i)
        return records, "batch"
    policy = state.get_policy()
    return [run_episode(state.task, policy, seeds[i], lo + i, job.max_steps, job.record,
                        solver=state.solver)
            for i in range(hi - lo)], "python"


#: A chunk's records in transit between processes: columns, not objects (pickling one
#: attrs object per episode costs more than simulating it).
_Packed = tuple[list[float], list[float], list[int], list[str], tuple[list[Any], ...] | None]
_TRACES = ("states", "actions", "rewards", "decisions")


def _pack(records: Sequence[EpisodeRecord]) -> _Packed:
    traces = None
    if any(r.states is not None or r.decisions is not None for r in records):
        traces = tuple([getattr(r, f) for r in records] for f in _TRACES)
    return ([r.reward for r in records], [r.discounted_return for r in records],
            [r.steps for r in records], [r.outcome for r in records], traces)


@contextlib.contextmanager
def _gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector while building many acyclic records (its
    repeated passes over the growing heap otherwise cost as much as the building)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _unpack(lo: int, packed: _Packed) -> list[EpisodeRecord]:
    with _gc_paused():
        return _build(lo, packed)


def _build(lo: int, packed: _Packed) -> list[EpisodeRecord]:
    rewards, discs, steps, outcomes, traces = packed
    if traces is None:
        return [EpisodeRecord(lo + i, rewards[i], discs[i], steps[i], outcomes[i])
                for i in range(len(rewards))]
    states, actions, step_rewards, decisions = traces
    return [EpisodeRecord(lo + i, rewards[i], discs[i], steps[i], outcomes[i], states[i],
                          actions[i], step_rewards[i], decisions[i])
            for i in range(len(rewards))]


def _worker_init() -> None:
    """Local workers leave Ctrl-C to the parent, which stops them (no traceback each)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _run_chunk(job: _Job, lo: int, hi: int) -> tuple[int, _Packed, str]:
    """Entry point of a chunk in a worker (process or thread)."""
    records, path = _simulate_range(_state_for(job), job, lo, hi)
    return lo, _pack(records), path


def default_workers() -> int:
    """Workers for ``workers=None``: the usable CPUs, at most :data:`MAX_AUTO_WORKERS`."""
    try:
        cpus = len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not on Linux
        cpus = os.cpu_count() or 1
    return max(1, min(cpus, MAX_AUTO_WORKERS))


def start_method() -> str:
    """The start method for local workers: ``$FAMSEC_START_METHOD``, else ``fork`` when
    available and this process runs no other thread, else ``forkserver`` or ``spawn``."""
    methods = multiprocessing.get_all_start_methods()
    env = os.environ.get(START_METHOD_ENV)
    if env:
        if env not in methods:
            raise ParameterError(f"{START_METHOD_ENV}={env!r} is not a start method here; "
                                 f"expected one of {', '.join(methods)}")
        return env
    if "fork" in methods and threading.active_count() == 1:
        return "fork"
    return "forkserver" if "forkserver" in methods else "spawn"


def _split(lo: int, hi: int, parts: int) -> list[tuple[int, int]]:
    """``[lo, hi)`` cut into ``parts`` contiguous ranges of near-equal size, in order."""
    n = hi - lo
    parts = max(1, min(parts, n))
    bounds = [lo + (n * k) // parts for k in range(parts + 1)]
    return [(bounds[k], bounds[k + 1]) for k in range(parts) if bounds[k] < bounds[k + 1]]


class _Runner:
    """Runs the chunks of one simulation and collects records in episode order."""

    def __init__(self, task: Task, solver: Solver, job: _Job, episodes: int,
                 bar: Progress) -> None:
        self.local = _RunState(task, solver, job.seed)
        self.job, self.episodes, self.bar = job, episodes, bar
        self.records: list[EpisodeRecord | None] = [None] * episodes
        self.paths: set[str] = set()
        self.workers_used = 1
        self.method = "in-process"
        self.chunks = {"local": 0, "worker": 0}

    def _take(self, lo: int, records: Sequence[EpisodeRecord], path: str) -> None:
        self.records[lo:lo + len(records)] = records
        self.paths.add(path)
        self.bar.update(len(records))

    def _take_packed(self, result: tuple[int, _Packed, str]) -> None:
        lo, packed, path = result
        self.chunks["worker"] += 1
        self._take(lo, _unpack(lo, packed), path)

    def local_range(self, lo: int, hi: int) -> float:
        self.chunks["local"] += 1
        t0 = time.perf_counter()
        records, path = _simulate_range(self.local, self.job, lo, hi)
        self._take(lo, records, path)
        return time.perf_counter() - t0

    def local_ranges(self, ranges: Sequence[tuple[int, int]]) -> None:
        for lo, hi in ranges:
            self.local_range(lo, hi)

    def submit_all(self, executor: Executor, job: _Job, ranges: Sequence[tuple[int, int]],
                   *, steal: bool = False) -> None:
        """Run ``ranges`` on ``executor``; with ``steal`` this process takes chunks too.

        Stealing works from the tail: a chunk whose future can still be cancelled (no
        worker has taken it) runs here instead, so the parent is one of the workers and
        the load balances itself.
        """
        futures: list[Future[Any]] = [executor.submit(_run_chunk, job, lo, hi)
                                      for lo, hi in ranges]
        remaining = set(futures)

        def harvest(done: Any) -> None:
            for fut in done:
                remaining.discard(fut)
                self._take_packed(fut.result())

        try:
            if steal:
                for (lo, hi), fut in zip(reversed(ranges), reversed(futures), strict=True):
                    harvest([f for f in remaining if f.done()])
                    if fut in remaining and fut.cancel():
                        remaining.discard(fut)
                        self.local_range(lo, hi)
            harvest(as_completed(remaining))
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise

    def pool(self, workers: int, ranges: Sequence[tuple[int, int]]) -> None:
        """``workers`` processes in all: this one and ``workers - 1`` forked children."""
        method = start_method()
        job = self.job
        if method == "fork":
            _INHERITED[job.run_id] = self.local
        else:
            job = attrs.evolve(job, components=pickle.dumps((self.local.task,
                                                             self.local.solver)))
        pool = ProcessPoolExecutor(max_workers=workers - 1,
                                   mp_context=multiprocessing.get_context(method),
                                   initializer=_worker_init)
        self.workers_used, self.method = workers, method
        # Objects alive now are left out of garbage collection while the children run:
        # a collector pass in a forked child would write to every page it inherited
        # (copy-on-write) and one in the parent would copy them back.
        gc.freeze()
        try:
            self.submit_all(pool, job, ranges, steal=True)
        except BaseException:
            # Stop the other chunks now, and join the pool's threads, so this process
            # is single-threaded again (and can fork) when the error reaches the caller.
            for proc in list((getattr(pool, "_processes", None) or {}).values()):
                proc.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            raise
        finally:
            gc.unfreeze()
            _INHERITED.pop(job.run_id, None)
        pool.shutdown(wait=True)

    def path(self) -> str:
        return next(iter(self.paths)) if len(self.paths) == 1 else "mixed"

    def finish(self) -> ChunkedRun:
        """The run, once every episode's records are in."""
        records = self.records
        assert all(r is not None for r in records)
        return ChunkedRun(records, self.workers_used, self.method,  # type: ignore[arg-type]
                          self.path(), self.chunks)


def _run_local(runner: _Runner, episodes: int, workers: int | None) -> None:
    """In-process or on a local pool: a pilot in-process, then the rest by the rule."""
    want = default_workers() if workers is None else workers
    want = min(want, episodes)
    steps = _LOCAL_CHUNKS if runner.bar.visible else 1
    if want <= 1:
        runner.local_ranges(_split(0, episodes, steps))
        return
    # Pilot: episode 0 absorbs one-off costs (solving, compiling); the next few are timed.
    runner.local_range(0, 1)
    pilot = min(episodes - 1, max(2, episodes // (16 * want)))
    done = 1
    elapsed = 0.0
    if workers is None and done < episodes:
        elapsed = runner.local_range(done, done + pilot)
        done += pilot
    remaining = episodes - done
    if remaining == 0:
        return
    projected = elapsed / pilot * remaining if workers is None else math.inf
    if projected < IN_PROCESS_BELOW_S:
        runner.local_ranges(_split(done, episodes, steps))
        return
    runner.pool(min(want, remaining + 1), _split(done, episodes, want * CHUNKS_PER_WORKER))


@attrs.frozen
class ChunkedRun:
    """The records of a run, in episode order, and how they were computed."""

    records: list[EpisodeRecord] = attrs.field(eq=False)
    #: Processes (or executor workers) that simulated.
    workers: int
    #: ``in-process``, ``fork``, ``forkserver``, ``spawn``, ``executor`` or ``dask``.
    start_method: str
    #: ``batch``, ``python`` or ``mixed``.
    path: str
    #: How many chunks ran in this process (``local``) and in workers (``worker``).
    chunks: Mapping[str, int]


def run_chunks(task: Task, solver: Solver, *, episodes: int, seed: int, max_steps: int,
               record: bool, workers: int | None, executor: Executor | None,
               bar: Progress) -> ChunkedRun:
    """Simulate episodes ``0 .. episodes - 1`` of a run with seed ``seed``, in chunks.

    The arguments are checked by the caller (:func:`famsec_core.engine.simulate`).
    ``executor`` runs every chunk on it, with the task and solver pickled into each;
    otherwise ``workers`` local processes (None: the pilot decides) run them.
    """
    job = _Job(uuid.uuid4().hex, seed, max_steps, record)
    runner = _Runner(task, solver, job, episodes, bar)
    if executor is not None:
        parallel = workers or getattr(executor, "_max_workers", None) or default_workers()
        job = attrs.evolve(job, components=pickle.dumps((task, solver)))
        runner.method = "executor"
        runner.workers_used = parallel
        runner.submit_all(executor, job, _split(0, episodes, parallel * CHUNKS_PER_WORKER))
    else:
        _run_local(runner, episodes, workers)
    return runner.finish()
