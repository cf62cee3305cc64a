"""The simulation engine: run a solver on a task for E episodes -> RewardDistribution.

Seeding. Episode ``i`` of a run with seed ``S`` owns ``SeedSequence(S).spawn(E)[i]``,
from which its three streams are spawned (:func:`famsec_core.seeding.episode_streams`):
the environment stream (every transition), the world stream (the initial state) and the
policy stream (the policy's decisions, planning included); the solver prepares its
policy with ``solver.solve(task, S)``. Samples therefore do not depend on the number of
workers, on how episodes are chunked, or on which path ran them, and two runs with the
same seed face the same environment draws (a paired design).

This module is the engine's public API: :func:`simulate`, :func:`simulate_many` (a batch,
e.g. a sweep's settings, on a dask cluster at once), :func:`episode_seeds`,
:func:`outcome_counts`, the :class:`RunSink` protocol, and, from the modules that hold
them, :func:`~famsec_core.episode_runner.run_episode` (one episode of the Python path,
whose chunks :func:`~famsec_core.episode_runner.run_python_episodes` fills) and the cache
keys (:mod:`famsec_core.simulation_keys`). Where the chunks of a run execute (in-process,
forked workers, an executor; the pilot) is :mod:`famsec_core.chunk_runner`; on a dask
cluster, :mod:`famsec_core.cluster_runs`.
"""

from __future__ import annotations

import contextlib
import os
import time
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import Executor
from typing import Any, Protocol, runtime_checkable

import attrs
import numpy as np

from .chunk_runner import ChunkedRun, run_chunks
from .cluster_runs import ClusterRun, run_on_cluster
from .components import Solver, Task, require_support
from .episode_runner import run_episode
from .errors import ParameterError
from .integers import MAX_EPISODES, check_integer
from .keys import make_key
from .progress import Progress, ProgressSpec
from .resources import (
    EPISODE_BYTES,
    RECORD_EPISODE_BYTES,
    batch_bytes,
    check_fits,
    check_workers,
)
from .scheduler import check_scheduler, connect
from .simulation_keys import expected_provenance, key_is_stable, simulation_key, simulation_spec
from .store import ResultStore
from .values import EpisodeStart, RewardDistribution

__all__ = [
    "RunSink",
    "SimulationRequest",
    "episode_seeds",
    "run_episode",
    "simulate",
    "simulate_many",
    "simulation_spec",
    "simulation_key",
    "outcome_counts",
    "MAX_EPISODES",
]

# MAX_EPISODES (re-exported): the bound on the episodes of one run, from famsec_core.integers.


@runtime_checkable
class RunSink(Protocol):
    """Receives every run the engine computes (e.g. the x_P history store).

    ``record_run`` is called once per finished ``simulate`` call that simulated (not
    for results served from the result store, which were reported when computed).
    """

    def record_run(self, task: Task, solver: Solver,
                   distribution: RewardDistribution) -> None: ...


def episode_seeds(seed: int, n: int) -> list[np.random.SeedSequence]:
    """``SeedSequence(seed).spawn(n)``: the seed sequence of each of ``n`` episodes."""
    seed = check_integer(seed, "seed")
    n = check_integer(n, "number of episodes", 0, MAX_EPISODES)
    return np.random.SeedSequence(seed).spawn(n)


def outcome_counts(distribution: RewardDistribution, task: Task | None = None
                   ) -> dict[str, int]:
    """Counts of episode outcomes, with a zero for each outcome ``task`` declares.

    A task declares its outcome labels with a class attribute ``outcomes`` (e.g.
    ``("exit", "caught", "timeout")``); ``"timeout"`` is always possible.
    """
    declared = tuple(task.outcomes) if task is not None else ()
    counts = dict.fromkeys((*declared, "timeout"), 0) if task is not None else {}
    for label, n in distribution.outcome_counts().items():
        counts[label] = counts.get(label, 0) + n
    return counts


def _as_store(store: Any) -> ResultStore | None:
    if store is None or store is False:
        return None
    if isinstance(store, ResultStore):
        return store
    if isinstance(store, (str, os.PathLike)):
        return ResultStore(store)
    raise ParameterError(f"store {store!r} must be a ResultStore, a folder path or None")


def _provenance_store(dist: RewardDistribution, store: ResultStore, key: str, hit: bool
                      ) -> RewardDistribution:
    prov = dict(dist.provenance)
    prov["store"] = {"root": str(store.root), "key": key, "hit": hit}
    return attrs.evolve(dist, provenance=prov)


@attrs.frozen
class SimulationRequest:
    """One simulation of a batch (:func:`simulate_many`): ``solver`` on ``task`` for
    ``episodes`` episodes from run seed ``seed``."""

    task: Task
    solver: Solver
    episodes: int
    seed: int
    record: bool = False
    #: Episodes ``first_episode ..`` of the run (a batch of a longer run; 0: from the start).
    first_episode: int = 0
    #: Where every episode begins (None: the task's drawn initial state).
    begin: EpisodeStart | None = None


def _check_run(task: Any, solver: Any, episodes: Any, seed: Any, record: Any
               ) -> tuple[int, int, int]:
    """The checks of one run's arguments; returns (episodes, seed, max_steps)."""
    if not isinstance(task, Task):
        raise ParameterError(f"task {task!r} must be a famsec Task")
    if not isinstance(solver, Solver):
        raise ParameterError(f"solver {solver!r} must be a famsec Solver")
    episodes = check_integer(episodes, "episodes", 1, MAX_EPISODES)
    if not isinstance(record, bool):
        raise ParameterError(f"record {record!r} must be true or false")
    check_fits(episodes * (RECORD_EPISODE_BYTES if record else EPISODE_BYTES),
               f"a run of episodes={episodes}" + (" with record" if record else ""))
    seed = check_integer(seed, "seed")
    max_steps = check_integer(task.max_steps, f"{task.label()} max_steps", 1)
    require_support(solver, task)
    return episodes, seed, max_steps


def _check_first(first_episode: Any, episodes: int) -> int:
    """The first episode of a run of ``episodes`` (0, or a later batch's start)."""
    return check_integer(first_episode, "first_episode", 0, MAX_EPISODES - episodes)


def _check_begin(begin: Any, task: Task, max_steps: int) -> EpisodeStart | None:
    """Where a run's episodes begin: None or an EpisodeStart that leaves a step, from a
    state the task can tell terminal or not."""
    if begin is None:
        return None
    if not isinstance(begin, EpisodeStart):
        raise ParameterError(f"begin {begin!r} must be a famsec EpisodeStart or None")
    if begin.steps >= max_steps:
        raise ParameterError(f"begin steps {begin.steps} leaves no step of max_steps "
                             f"{max_steps}; expected steps < max_steps")
    try:
        hash(begin.state)
        task.is_terminal(begin.state)
    except Exception as exc:
        raise ParameterError(f"begin state {begin.state!r} is not a state of "
                             f"{task.label()} ({type(exc).__name__}: {exc})") from None
    return begin


def _check_how(workers: Any, executor: Any, scheduler: Any, progress: Any, sink: Any
               ) -> tuple[int | None, Any]:
    """The checks of how runs execute; returns (workers, the checked scheduler)."""
    if workers is not None:
        workers = check_workers(check_integer(workers, "workers", 1), "workers")
    if executor is not None and not isinstance(executor, Executor):
        raise ParameterError(f"executor {executor!r} must be a concurrent.futures.Executor")
    checked = check_scheduler(scheduler)
    if checked is not None and (workers is not None or executor is not None):
        raise ParameterError("scheduler goes without workers or executor: the cluster's "
                             "workers run the simulations")
    if progress is not None and not isinstance(progress, bool) and not callable(progress):
        raise ParameterError(f"progress {progress!r} must be None, true, false or a callable")
    if sink is not None and not callable(getattr(sink, "record_run", None)):
        raise ParameterError(f"sink {sink!r} has no record_run(task, solver, distribution)")
    return workers, checked


def _finish(spec: dict[str, Any], run: ChunkedRun, seconds: float,
            result_store: ResultStore | None, key: str | None, sink: RunSink | None,
            task: Task, solver: Solver, extra: Mapping[str, Any] | None = None
            ) -> RewardDistribution:
    """The distribution of a computed run: provenance, stored, told to the sink."""
    provenance = {
        **spec,
        "wall_time_s": round(seconds, 6),
        "workers": run.workers,
        "start_method": run.start_method,
        "path": run.path,
        "chunks": run.chunks,
        **(extra or {}),
    }
    dist = RewardDistribution.from_table(run.table, provenance=provenance)
    if result_store is not None and key is not None:
        result_store.put_distribution(key, dist)
        dist = _provenance_store(dist, result_store, key, hit=False)
    if sink is not None:
        sink.record_run(task, solver, dist)
    return dist


def _lookup(result_store: ResultStore | None, spec: dict[str, Any]
            ) -> tuple[str | None, RewardDistribution | None]:
    """The store key of ``spec`` (None when unstored) and the stored run, if any."""
    if result_store is None or not key_is_stable(spec):
        return None, None
    key = make_key(spec)
    cached = result_store.get_distribution(key, expect=expected_provenance(spec))
    return key, (None if cached is None else _provenance_store(cached, result_store, key,
                                                               hit=True))


def simulate(task: Task, solver: Solver, *, episodes: int, seed: int,
             workers: int | None = None, executor: Executor | None = None,
             scheduler: Any = None, record: bool = False, progress: ProgressSpec = None,
             store: ResultStore | str | os.PathLike[str] | None = None,
             sink: RunSink | None = None, first_episode: int = 0,
             begin: EpisodeStart | None = None) -> RewardDistribution:
    """Simulate ``episodes`` episodes of ``solver`` on ``task`` from run seed ``seed``.

    Returns a :class:`RewardDistribution` of the undiscounted episode rewards, in
    episode order, with the :class:`EpisodeTable` of the episodes (with trajectories
    and per-decision statistics when ``record``) and a provenance: task and solver
    configuration, seed, episodes, max_steps, record, code versions, wall time, workers.

    ``workers``: local worker processes (None: up to the CPU count, in-process for small
    runs; 1: in-process). ``executor``: any ``concurrent.futures.Executor`` to run the
    chunks on instead (``workers`` then sets how many ways to split the work).
    ``scheduler``: a dask cluster to run the chunks on instead (a ``distributed.Client``,
    an address or ``local:N``; :mod:`famsec_core.scheduler`), without ``workers`` or
    ``executor``. None of these changes the samples.
    ``progress``: None (a bar on a terminal only), False, True or ``f(done, total)``.
    ``store``: a :class:`ResultStore` (or its folder) that serves a finished identical
    run and keeps this one. ``sink``: a :class:`RunSink` told about each computed run.
    ``begin``: an :class:`~famsec_core.values.EpisodeStart` (state, steps already taken,
    belief) every episode begins from instead of the task's drawn initial state (the
    Python path runs them: a solver's batch path has no way to be told the start); it is
    part of the store key.
    """
    episodes, seed, max_steps = _check_run(task, solver, episodes, seed, record)
    first_episode = _check_first(first_episode, episodes)
    begin = _check_begin(begin, task, max_steps)
    workers, checked = _check_how(workers, executor, scheduler, progress, sink)
    if checked is not None:
        request = SimulationRequest(task, solver, episodes, seed, record, first_episode, begin)
        return simulate_many([request], scheduler=checked, progress=progress, store=store,
                             sink=sink)[0]
    result_store = _as_store(store)

    t0 = time.perf_counter()
    spec = simulation_spec(task, solver, seed=seed, episodes=episodes, record=record,
                           first_episode=first_episode, begin=begin)
    key, cached = _lookup(result_store, spec)
    if cached is not None:
        return cached

    with Progress(episodes, progress, desc=f"{solver.name} on {task.name}",
                  unit="episode") as bar:
        run = run_chunks(task, solver, episodes=episodes, seed=seed, max_steps=max_steps,
                         record=record, workers=workers, executor=executor, bar=bar,
                         start=first_episode, begin=begin)
    return _finish(spec, run, time.perf_counter() - t0, result_store, key, sink, task, solver)


def simulate_many(requests: Sequence[SimulationRequest], *, workers: int | None = None,
                  executor: Executor | None = None, scheduler: Any = None,
                  progress: ProgressSpec = None,
                  store: ResultStore | str | os.PathLike[str] | None = None,
                  sink: RunSink | None = None,
                  on_result: Callable[[int, RewardDistribution], Any] | None = None,
                  desc: str = "simulations") -> list[RewardDistribution]:
    """Every simulation of ``requests``, in their order; the same numbers as one
    :func:`simulate` call each.

    Without ``scheduler`` they run one after the other, each as :func:`simulate` runs it
    (``workers``, ``executor``, ``progress`` per run). With ``scheduler`` (a
    ``distributed.Client``, an address or ``local:N``) every argument is checked and the
    store consulted first; the runs not stored go to the cluster together as tasks (each
    setting, and a large one in chunks of episodes: :mod:`famsec_core.cluster_runs`), two
    identical ones once; this process writes each to ``store`` as it completes, so an
    interrupted batch resumes where it stopped. ``progress`` then counts the episodes of
    the whole batch (``desc`` names its bar). ``on_result(i, distribution)`` is called
    as each request's result is ready (in completion order, stored runs first).
    """
    requests = list(requests)
    for r in requests:
        if not isinstance(r, SimulationRequest):
            raise ParameterError(f"request {r!r} must be a famsec SimulationRequest")
    checked_runs = [_check_run(r.task, r.solver, r.episodes, r.seed, r.record)
                    for r in requests]
    if len(requests) > 1:
        total = sum(episodes for episodes, _, _ in checked_runs)
        check_fits(batch_bytes([(e, r.record) for r, (e, _, _) in
                                zip(requests, checked_runs, strict=True)]),
                   f"a batch of {len(requests)} runs of {total} episodes in all (each run "
                   "kept until the batch ends)")
    firsts = [_check_first(r.first_episode, episodes)
              for r, (episodes, _, _) in zip(requests, checked_runs, strict=True)]
    begins = [_check_begin(r.begin, r.task, max_steps)
              for r, (_, _, max_steps) in zip(requests, checked_runs, strict=True)]
    workers, checked = _check_how(workers, executor, scheduler, progress, sink)
    if on_result is not None and not callable(on_result):
        raise ParameterError(f"on_result {on_result!r} must be a callable f(i, distribution)")
    out: list[RewardDistribution | None] = [None] * len(requests)
    if checked is None:
        for i, r in enumerate(requests):
            dist = simulate(r.task, r.solver, episodes=r.episodes, seed=r.seed,
                            workers=workers, executor=executor, record=r.record,
                            progress=progress, store=store, sink=sink,
                            first_episode=r.first_episode, begin=r.begin)
            out[i] = dist
            if on_result is not None:
                on_result(i, dist)
        return out  # type: ignore[return-value]
    result_store = _as_store(store)
    specs = [simulation_spec(r.task, r.solver, seed=seed, episodes=episodes, record=r.record,
                             first_episode=first, begin=begin)
             for r, (episodes, seed, _), first, begin in zip(requests, checked_runs, firsts,
                                                             begins, strict=True)]
    # Requests to compute, once per identical spec: the first index, then the copies.
    todo: list[int] = []
    copies: dict[int, list[int]] = {}
    first_of: dict[str, int] = {}
    keys: list[str | None] = []
    for i, spec in enumerate(specs):
        key, cached = _lookup(result_store, spec)
        keys.append(key)
        stable = key_is_stable(spec)
        ident = make_key(spec) if stable else None
        if cached is not None:
            out[i] = cached
            if on_result is not None:
                on_result(i, cached)
        elif ident is not None and ident in first_of:
            copies[first_of[ident]].append(i)
        else:
            if ident is not None:
                first_of[ident] = i
            todo.append(i)
            copies[i] = []
    if not todo:
        return out  # type: ignore[return-value]
    runs = [ClusterRun(requests[i].task, requests[i].solver, checked_runs[i][0],
                       checked_runs[i][1], checked_runs[i][2], requests[i].record,
                       specs[i]["versions"], firsts[i], begins[i]) for i in todo]

    with contextlib.ExitStack() as stack:
        client = stack.enter_context(connect(checked))
        extra = {"scheduler": str(getattr(client.scheduler, "address", "") or "")}

        def done(j: int, run: ChunkedRun, seconds: float) -> None:
            i = todo[j]
            r = requests[i]
            dist = _finish(specs[i], run, seconds, result_store, keys[i], sink, r.task,
                           r.solver, extra)
            for k in (i, *copies[i]):
                out[k] = dist
                if on_result is not None:
                    on_result(k, dist)

        total = sum(run.episodes for run in runs)
        label = desc if len(runs) != 1 else f"{runs[0].solver.name} on {runs[0].task.name}"
        bar = stack.enter_context(Progress(total, progress, desc=label, unit="episode"))
        run_on_cluster(client, runs, bar=bar, on_done=done)
    return out  # type: ignore[return-value]
