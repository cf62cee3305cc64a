"""The simulation engine: run a solver on a task for E episodes -> RewardDistribution.

Seeding. Episode ``i`` of a run with seed ``S`` draws all its randomness (the policy's
decisions, then the environment's step, in that order each step) from
``numpy.random.default_rng(SeedSequence(S).spawn(E)[i])``; the solver prepares its
policy with ``solver.solve(task, S)``. Samples therefore do not depend on the number of
workers, on how episodes are chunked, or on which path ran them.

This module is the engine's public API: :func:`simulate`, :func:`episode_seeds`,
:func:`outcome_counts`, the :class:`RunSink` protocol, and, from the modules that hold
them, :func:`~famsec_core.episode_runner.run_episode` (the Python path) and the cache
keys (:mod:`famsec_core.simulation_keys`). Where the chunks of a run execute (in-process,
forked workers, an executor; the pilot) is :mod:`famsec_core.chunk_runner`.
"""

from __future__ import annotations

import os
import time
from concurrent.futures import Executor
from typing import Any, Protocol, runtime_checkable

import attrs
import numpy as np

from .chunk_runner import run_chunks
from .components import Solver, Task
from .episode_runner import run_episode
from .errors import ParameterError
from .integers import check_integer
from .keys import make_key
from .progress import Progress, ProgressSpec
from .resources import EPISODE_BYTES, check_fits, check_workers
from .simulation_keys import key_is_stable, simulation_key, simulation_spec
from .store import ResultStore
from .values import RewardDistribution

__all__ = [
    "RunSink",
    "episode_seeds",
    "run_episode",
    "simulate",
    "simulation_spec",
    "simulation_key",
    "outcome_counts",
    "MAX_EPISODES",
]

#: Upper bound on the episodes of one run (or seeds of :func:`episode_seeds`): a run keeps
#: every episode's columns in memory (some tens of bytes each), so far larger counts are
#: typing slips that would only end in a memory error.
MAX_EPISODES = 10**9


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


def simulate(task: Task, solver: Solver, *, episodes: int, seed: int,
             workers: int | None = None, executor: Executor | None = None,
             record: bool = False, progress: ProgressSpec = None,
             store: ResultStore | str | os.PathLike[str] | None = None,
             sink: RunSink | None = None) -> RewardDistribution:
    """Simulate ``episodes`` episodes of ``solver`` on ``task`` from run seed ``seed``.

    Returns a :class:`RewardDistribution` of the undiscounted episode rewards, in
    episode order, with the :class:`EpisodeTable` of the episodes (with trajectories
    and per-decision statistics when ``record``) and a provenance: task and solver
    configuration, seed, episodes, max_steps, record, code versions, wall time, workers.

    ``workers``: local worker processes (None: up to the CPU count, in-process for small
    runs; 1: in-process). ``executor``: any ``concurrent.futures.Executor`` to run the
    chunks on instead (``workers`` then sets how many ways to split the work).
    ``progress``: None (a bar on a terminal only), False, True or ``f(done, total)``.
    ``store``: a :class:`ResultStore` (or its folder) that serves a finished identical
    run and keeps this one. ``sink``: a :class:`RunSink` told about each computed run.
    """
    if not isinstance(task, Task):
        raise ParameterError(f"task {task!r} must be a famsec Task")
    if not isinstance(solver, Solver):
        raise ParameterError(f"solver {solver!r} must be a famsec Solver")
    episodes = check_integer(episodes, "episodes", 1, MAX_EPISODES)
    check_fits(episodes * EPISODE_BYTES, f"a run of episodes={episodes}")
    seed = check_integer(seed, "seed")
    if workers is not None:
        workers = check_workers(check_integer(workers, "workers", 1), "workers")
    if executor is not None and not isinstance(executor, Executor):
        raise ParameterError(f"executor {executor!r} must be a concurrent.futures.Executor")
    if not isinstance(record, bool):
        raise ParameterError(f"record {record!r} must be true or false")
    if progress is not None and not isinstance(progress, bool) and not callable(progress):
        raise ParameterError(f"progress {progress!r} must be None, true, false or a callable")
    if sink is not None and not callable(getattr(sink, "record_run", None)):
        raise ParameterError(f"sink {sink!r} has no record_run(task, solver, distribution)")
    max_steps = check_integer(task.max_steps, f"{task.label()} max_steps", 1)
    supports = getattr(solver, "supports", None)
    if callable(supports) and not supports(task):
        raise ParameterError(f"{solver.label()} cannot solve {task.label()}")
    result_store = _as_store(store)

    t0 = time.perf_counter()
    spec = simulation_spec(task, solver, seed=seed, episodes=episodes, record=record)
    key = None
    if result_store is not None and key_is_stable(spec):
        key = make_key(spec)
        cached = result_store.get_distribution(key)
        if cached is not None:
            return _provenance_store(cached, result_store, key, hit=True)

    with Progress(episodes, progress, desc=f"{solver.name} on {task.name}",
                  unit="episode") as bar:
        run = run_chunks(task, solver, episodes=episodes, seed=seed, max_steps=max_steps,
                         record=record, workers=workers, executor=executor, bar=bar)

    provenance = {
        **spec,
        "wall_time_s": round(time.perf_counter() - t0, 6),
        "workers": run.workers,
        "start_method": run.start_method,
        "path": run.path,
        "chunks": run.chunks,
    }
    dist = RewardDistribution.from_table(run.table, provenance=provenance)
    if result_store is not None and key is not None:
        result_store.put_distribution(key, dist)
        dist = _provenance_store(dist, result_store, key, hit=False)
    if sink is not None:
        sink.record_run(task, solver, dist)
    return dist
