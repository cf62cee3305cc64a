"""Where a simulation's episodes run: chunks in this process, on forked workers, or on an
executor, and the pilot that chooses.

Contiguous chunks of episodes run on local worker processes (``fork``ed, so they inherit
the parent's warm state; see ``docs/engine.md`` for the rule and its reasons), or on any
``concurrent.futures.Executor``. With ``workers=None`` a short pilot decides whether a
pool is worth its start-up; small runs stay in-process. Each chunk goes first to
``solver.run_episodes`` (the batch path) and, when that returns None, to
:func:`~famsec_core.episode_runner.run_python_episodes` (the Python path). Each chunk
gives an :class:`~famsec_core.values.EpisodeTable`; tables travel between processes as
arrays and are concatenated in episode order. :func:`run_chunks` is
what :func:`famsec_core.engine.simulate` calls.
"""

from __future__ import annotations

import contextlib
import gc
import math
import multiprocessing
import os
import pickle
import shutil
import signal
import sys
import tempfile
import threading
import time
import uuid
import warnings
from collections.abc import Iterator, Mapping, Sequence
from concurrent.futures import (
    Executor,
    Future,
    InvalidStateError,
    ProcessPoolExecutor,
)
from concurrent.futures.process import BrokenProcessPool
from typing import Any

import attrs

from . import contracts
from .components import Policy, Solver, Task
from .episode_runner import run_python_episodes
from .errors import EvidenceError, FamsecError, ParameterError, WorkerLostError
from .parent_death import die_with_parent
from .pool_start import completed, pool_thread_errors, start_pool, start_refused
from .progress import Progress
from .seeding import EpisodeSeeds
from .values import EpisodeRecord, EpisodeStart, EpisodeTable

__all__ = [
    "ChunkedRun",
    "run_chunks",
    "default_workers",
    "start_method",
    "MAX_AUTO_WORKERS",
    "IN_PROCESS_BELOW_S",
    "CHUNKS_PER_WORKER",
    "START_METHOD_ENV",
    "POOL_RESTARTS",
    "MAX_CHUNK_EPISODES",
    "WorkerWarning",
]

#: Upper bound on the workers ``workers=None`` picks (also bounded by the CPUs).
MAX_AUTO_WORKERS = 16
#: With ``workers=None``, a run whose projected remaining time after the pilot is below
#: this many seconds finishes in-process (a forked pool of two costs about 10-20 ms).
IN_PROCESS_BELOW_S = 0.1
#: Chunks per worker process: balances load and gives the progress bar its steps.
CHUNKS_PER_WORKER = 4
#: The most episodes one chunk holds: the memory a chunk needs while it runs (its seeds'
#: random-stream states, the compiled code's buffers: about 270 bytes per episode, on
#: top of the 56 bytes per episode its table keeps) is bounded by the chunk, not the run.
MAX_CHUNK_EPISODES = 250_000
#: Overrides the start method of local worker processes (fork, forkserver or spawn).
START_METHOD_ENV = "FAMSEC_START_METHOD"


#: How many times a run's local pool is replaced after a worker died, before the run stops.
POOL_RESTARTS = 1


class WorkerWarning(UserWarning):
    """A local worker process died and its chunks were run again (the result unchanged)."""


class _PoolRefused(Exception):
    """The system refused to start the pool's process or thread ``cause``."""

    def __init__(self, cause: BaseException) -> None:
        super().__init__(cause)
        self.cause = cause


class _PoolBroke(Exception):
    """A worker of the pool died; ``how`` says how, in words."""

    def __init__(self, how: str) -> None:
        super().__init__(how)
        self.how = how


#: The name of a local pool's folder of chunk tables starts so, then the owner's pid.
_SPILL_PREFIX = "famsec-chunks-"


def _spill_folder() -> str:
    """A new folder for a pool's chunk tables in the temporary folder (``TMPDIR``); the
    folders a killed famsec left there (their pid is no longer running) are removed."""
    root = tempfile.gettempdir()
    with contextlib.suppress(OSError):
        for entry in os.scandir(root):
            owner = entry.name[len(_SPILL_PREFIX):].split("-", 1)[0]
            if entry.name.startswith(_SPILL_PREFIX) and owner.isdigit() \
                    and not _running(int(owner)):
                shutil.rmtree(entry.path, ignore_errors=True)
    return tempfile.mkdtemp(prefix=f"{_SPILL_PREFIX}{os.getpid()}-", dir=root)


def _running(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # another user's process
        return True
    return True


def _death(processes: Sequence[Any], thread_errors: Sequence[BaseException] = ()) -> str:
    """How the first dead worker of a broken pool ended, in words (or the error that
    ended the pool's manager thread)."""
    for proc in processes:
        code = getattr(proc, "exitcode", None)
        if code is not None and code != 0:
            pid = getattr(proc, "pid", "?")
            if code < 0:
                try:
                    name = signal.Signals(-code).name
                except ValueError:
                    name = f"signal {-code}"
                return f"(pid {pid}) was killed by {name}"
            return f"(pid {pid}) exited with status {code}"
    for exc in thread_errors:
        return f"was lost: the pool's manager thread failed ({type(exc).__name__}: {exc})"
    return "died"


def _tolerate_cancel(future: Future[Any]) -> None:
    """Let a future this process may cancel ignore the error a broken pool sets on it.

    Python 3.11's pool, when a worker dies, sets a ``BrokenProcessPool`` on every pending
    future, and one this process cancelled (a chunk it took back to run itself) raises
    ``InvalidStateError`` there: the pool's manager thread dies with a traceback on
    stderr, the futures after it never finish (a run waiting on them would wait for
    ever) and the thread left behind makes every later pool fall back from ``fork``.
    The guard goes on at submission, before this process can cancel the future, so no
    moment is left between a cancel and the guard; it ignores the error only for a
    cancelled future. Python 3.12 ignores that error itself."""
    if sys.version_info >= (3, 12):
        return
    set_exception = future.set_exception

    def guarded(exception: BaseException | None) -> None:
        try:
            set_exception(exception)
        except InvalidStateError:
            if not future.cancelled():
                raise

    setattr(future, "set_exception", guarded)  # noqa: B010 - an instance attribute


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
    #: Where every episode begins (None: a drawn initial state); runs the Python path.
    begin: EpisodeStart | None = None
    #: A folder for the chunks' tables (local pools): see :func:`_run_chunk`.
    spill: str | None = None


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
                    ) -> tuple[EpisodeTable, str]:
    """Episodes ``lo .. hi - 1``: the solver's batch path if it has one (not for episodes
    from a given start, which its signature cannot name), else Python."""
    seeds = EpisodeSeeds(job.seed, lo, hi)
    if job.begin is not None:
        return run_python_episodes(state.task, state.get_policy(), seeds, lo, job.max_steps,
                                   job.record, solver=state.solver, begin=job.begin), "python"
    with contracts.calling(state.solver, "run_episodes()"):
        batch = state.solver.run_episodes(state.task, seeds, job.max_steps, job.record)
        if batch is not None and not isinstance(batch, EpisodeTable):
            batch = list(batch)
    if batch is not None:
        return _batch_table(state.solver, batch, lo, hi), "batch"
    policy = state.get_policy()
    return run_python_episodes(state.task, policy, seeds, lo, job.max_steps, job.record,
                               solver=state.solver), "python"


def _batch_table(solver: Solver, batch: EpisodeTable | list[Any], lo: int, hi: int
                 ) -> EpisodeTable:
    """What ``run_episodes`` returned, checked, as the table of episodes ``lo .. hi - 1``."""
    if len(batch) != hi - lo:
        what = "episodes" if isinstance(batch, EpisodeTable) else "records"
        raise contracts.broken(solver, f"run_episodes() returned {len(batch)} "
                               f"{what} for {hi - lo} seeds")
    if isinstance(batch, EpisodeTable):
        return batch.with_index(lo)
    for rec in batch:
        if type(rec) is not EpisodeRecord and not isinstance(rec, EpisodeRecord):
            raise contracts.broken(solver, f"run_episodes() returned a "
                                   f"{type(rec).__name__}; expected EpisodeRecord or an "
                                   "EpisodeTable")
    try:
        with _gc_paused():
            table = EpisodeTable.from_records(batch)
    except EvidenceError as exc:
        raise contracts.broken(solver, f"run_episodes() returned inconsistent records: "
                               f"{exc}") from None
    return table.with_index(lo)


@contextlib.contextmanager
def _gc_paused() -> Iterator[None]:
    """Pause the cyclic garbage collector while handling many acyclic objects (its
    repeated passes over the growing heap otherwise cost as much as the work)."""
    was = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was:
            gc.enable()


def _worker_init(parent_pid: int | None) -> None:
    """Local workers leave Ctrl-C to the parent, which stops them (no traceback each),
    end at once on SIGTERM (the parent's way of stopping them; the command's own SIGTERM
    handler, inherited by a fork, is undone) and die with the parent (no orphan keeps
    computing after a ``kill -9`` of famsec)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    die_with_parent(os.getppid() if parent_pid is None else parent_pid)


def _run_chunk(job: _Job, lo: int, hi: int) -> tuple[int, EpisodeTable, str]:
    """Entry point of a chunk in a worker (process or thread); the table travels back as
    its arrays (pickling numpy arrays costs little, unlike one object per episode)."""
    table, path = _simulate_range(_state_for(job), job, lo, hi)
    return lo, table, path


def _run_spilled_chunk(job: _Job, lo: int, hi: int) -> tuple[int, str, str]:
    """A chunk in a local pool's worker: its table is written to a file in ``job.spill``
    and only the file's name travels. A message that small is written to the pool's pipe
    in one atomic write, so a worker killed at any moment never leaves half a message,
    on which the pool's reader thread would wait forever (its pipe stays open here)."""
    assert job.spill is not None
    table, path = _simulate_range(_state_for(job), job, lo, hi)
    name = os.path.join(job.spill, f"{lo}.pickle")
    with open(name, "wb") as fh:
        pickle.dump(table, fh, protocol=pickle.HIGHEST_PROTOCOL)
    return lo, name, path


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
    """``[lo, hi)`` cut into ``parts`` contiguous ranges of near-equal size, in order
    (more when a range would exceed :data:`MAX_CHUNK_EPISODES`)."""
    n = hi - lo
    parts = max(1, min(max(parts, -(-n // MAX_CHUNK_EPISODES)), n))
    bounds = [lo + (n * k) // parts for k in range(parts + 1)]
    return [(bounds[k], bounds[k + 1]) for k in range(parts) if bounds[k] < bounds[k + 1]]


class _Runner:
    """Runs the chunks of one simulation and collects their tables in episode order."""

    def __init__(self, task: Task, solver: Solver, job: _Job, episodes: int,
                 bar: Progress, start: int = 0) -> None:
        self.local = _RunState(task, solver, job.seed)
        self.job, self.episodes, self.bar, self.start = job, episodes, bar, start
        self.tables: dict[int, EpisodeTable] = {}
        self.paths: set[str] = set()
        self.workers_used = 1
        self.method = "in-process"
        self.chunks = {"local": 0, "worker": 0}

    def _take(self, lo: int, table: EpisodeTable, path: str) -> None:
        self.tables[lo] = table
        self.paths.add(path)
        self.bar.update(table.n)

    def _take_packed(self, result: tuple[int, EpisodeTable | str, str]) -> None:
        lo, table, path = result
        if isinstance(table, str):  # the file a local worker wrote (_run_spilled_chunk)
            with open(table, "rb") as fh:
                loaded = pickle.load(fh)  # written by this run's own worker
            os.unlink(table)
            table = loaded
        assert isinstance(table, EpisodeTable)
        self.chunks["worker"] += 1
        self._take(lo, table, path)

    def table(self) -> EpisodeTable:
        """The chunks' tables concatenated in episode order."""
        return EpisodeTable.concatenate([self.tables[lo] for lo in sorted(self.tables)])

    def local_range(self, lo: int, hi: int) -> float:
        self.chunks["local"] += 1
        t0 = time.perf_counter()
        table, path = _simulate_range(self.local, self.job, lo, hi)
        self._take(lo, table, path)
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
        entry = _run_chunk if job.spill is None else _run_spilled_chunk
        futures: list[Future[Any]] = [executor.submit(entry, job, lo, hi)
                                      for lo, hi in ranges]
        if steal:
            for fut in futures:
                _tolerate_cancel(fut)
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
            for done in completed(list(remaining), executor):
                harvest(done)
        except BaseException:
            for fut in futures:
                fut.cancel()
            raise

    def pool(self, workers: int, ranges: Sequence[tuple[int, int]]) -> None:
        """``workers`` processes in all: this one and ``workers - 1`` forked children.

        A worker that dies (``kill -9``, the kernel's out-of-memory killer) breaks its
        pool; the chunks not yet returned then run again in a new pool, after one
        ``famsec: warning:`` line. Every chunk draws from its episodes' own seeds, so the
        run is the one an undisturbed pool gives. A pool that breaks again
        (:data:`POOL_RESTARTS` times) stops the run with a :class:`WorkerLostError`.
        """
        todo = list(ranges)
        for restart in range(POOL_RESTARTS + 1):
            try:
                self._pool_once(workers, todo)
                return
            except _PoolBroke as exc:
                how = exc.how
                todo = [(lo, hi) for lo, hi in todo if lo not in self.tables]
                lost = sum(hi - lo for lo, hi in todo)
                if restart == POOL_RESTARTS:
                    raise WorkerLostError(
                        f"a local worker process {how}, in {POOL_RESTARTS + 1} pools in a "
                        f"row; the run stopped with {lost} of {self.episodes} episodes not "
                        "simulated and nothing of it stored (runs finished before it are "
                        "in the result store: a rerun resumes there); ask for fewer "
                        "--workers or episodes if memory is short") from None
                warnings.warn(f"a local worker process {how}; running the {len(todo)} "
                              f"chunk(s) it left ({lost} episodes) again in a new pool (the "
                              "same seeds: the result is unchanged)", WorkerWarning,
                              stacklevel=2)

    def _pool_once(self, workers: int, ranges: Sequence[tuple[int, int]]) -> None:
        method = start_method()
        job = self.job
        if method == "fork":
            _INHERITED[job.run_id] = self.local
        else:
            job = attrs.evolve(job, components=pickle.dumps((self.local.task,
                                                             self.local.solver)))
        # A forkserver's children are the server's: they die with it, and it with famsec.
        parent = None if method == "forkserver" else os.getpid()
        spill = _spill_folder()
        job = attrs.evolve(job, spill=spill)
        pool = ProcessPoolExecutor(max_workers=workers - 1,
                                   mp_context=multiprocessing.get_context(method),
                                   initializer=_worker_init, initargs=(parent,))
        self.workers_used, self.method = workers, method
        # Objects alive now are left out of garbage collection while the children run:
        # a collector pass in a forked child would write to every page it inherited
        # (copy-on-write) and one in the parent would copy them back.
        gc.freeze()
        try:
            with pool_thread_errors(pool) as thread_errors:
                try:
                    start_pool(pool)
                except BrokenProcessPool:
                    raise
                except (OSError, RuntimeError) as exc:  # a fork or a thread refused
                    raise _PoolRefused(exc) from None
                self.submit_all(pool, job, ranges, steal=True)
        except BaseException as exc:
            processes = list((getattr(pool, "_processes", None) or {}).values())
            # Stop the other chunks now, and join the pool's threads, so this process
            # is single-threaded again (and can fork) when the error reaches the caller.
            for proc in processes:
                proc.terminate()
            pool.shutdown(wait=True, cancel_futures=True)
            refused = exc.cause if isinstance(exc, _PoolRefused) else next(
                (e for e in thread_errors if isinstance(e, OSError | RuntimeError)), None)
            if refused is not None and isinstance(exc, _PoolRefused | BrokenProcessPool):
                raise start_refused(workers, refused) from None
            if isinstance(exc, BrokenProcessPool):
                raise _PoolBroke(_death(processes, thread_errors)) from None
            raise
        finally:
            gc.unfreeze()
            _INHERITED.pop(job.run_id, None)
            shutil.rmtree(spill, ignore_errors=True)
        pool.shutdown(wait=True)

    def path(self) -> str:
        return next(iter(self.paths)) if len(self.paths) == 1 else "mixed"

    def finish(self) -> ChunkedRun:
        """The run, once every episode is in."""
        table = self.table()
        assert table.n == self.episodes
        return ChunkedRun(table, self.workers_used, self.method, self.path(), self.chunks)


def _run_local(runner: _Runner, episodes: int, workers: int | None) -> None:
    """In-process or on a local pool: a pilot in-process, then the rest by the rule."""
    want = default_workers() if workers is None else workers
    want = min(want, episodes)
    steps = _LOCAL_CHUNKS if runner.bar.visible else 1
    start = runner.start
    stop = start + episodes
    if want <= 1:
        runner.local_ranges(_split(start, stop, steps))
        return
    # Pilot: the first episode absorbs one-off costs (solving, compiling); the next few
    # are timed.
    runner.local_range(start, start + 1)
    pilot = min(episodes - 1, max(2, episodes // (16 * want)))
    done = start + 1
    elapsed = 0.0
    if workers is None and done < stop:
        elapsed = runner.local_range(done, done + pilot)
        done += pilot
    remaining = stop - done
    if remaining == 0:
        return
    projected = elapsed / pilot * remaining if workers is None else math.inf
    if projected < IN_PROCESS_BELOW_S:
        runner.local_ranges(_split(done, stop, steps))
        return
    runner.pool(min(want, remaining + 1), _split(done, stop, want * CHUNKS_PER_WORKER))


@attrs.frozen
class ChunkedRun:
    """The episodes of a run, in episode order, and how they were computed."""

    table: EpisodeTable = attrs.field(eq=False)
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
               bar: Progress, start: int = 0, begin: EpisodeStart | None = None
               ) -> ChunkedRun:
    """Simulate episodes ``start .. start + episodes - 1`` of a run with seed ``seed``, in
    chunks.

    The arguments are checked by the caller (:func:`famsec_core.engine.simulate`).
    ``executor`` runs every chunk on it, with the task and solver pickled into each;
    otherwise ``workers`` local processes (None: the pilot decides) run them.
    """
    job = _Job(uuid.uuid4().hex, seed, max_steps, record, begin=begin)
    runner = _Runner(task, solver, job, episodes, bar, start)
    if executor is not None:
        parallel = workers or getattr(executor, "_max_workers", None) or default_workers()
        job = attrs.evolve(job, components=pickle.dumps((task, solver)))
        runner.method = "executor"
        runner.workers_used = parallel
        runner.submit_all(executor, job, _split(start, start + episodes,
                                                parallel * CHUNKS_PER_WORKER))
    else:
        _run_local(runner, episodes, workers)
    return runner.finish()
