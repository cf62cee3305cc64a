"""The ``--rerun FILE`` recording of a reproduction: networks, episodes, histograms, sweeps.

The recorder is the registry's ``rerun`` (:data:`RECORDER`); this module only says what to
record, through the core's :class:`~famsec_core.Recorder` interface.

For every direct sweep (experiments 1, 2 and classes) it records the road network, a few
sample episodes of the trusted solver and of the weakest candidate (re-simulated with
per-step records: positions over the ``step`` timeline, rewards and, for MCTS, each
decision's root Q values and visit counts), every setting's reward histogram and the
x_Q sweep. Surrogate experiments add their candidates' histograms.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import famsec_core as fc
from famsec_core import Recorder
from famsec_core.engine import simulate
from famsec_core.store import ResultStore

from .surrogate_experiments import SurrogateResult
from .sweeps import SweepResult

__all__ = ["write_traces", "SAMPLE_EPISODES", "RECORDER", "APPLICATION_ID"]

#: The recorder (a registry name) that writes ``--rerun FILE``.
RECORDER = "rerun"
#: The application id the recording carries.
APPLICATION_ID = "famsec-reproduce"

#: Episodes re-simulated with per-step records, per traced solver.
SAMPLE_EPISODES = 3


def _agents(state: Any) -> dict[str, Any]:
    return {"ugv": state[0], "pursuer": state[1]}


def _network(rec: Recorder, entity: str, task: Any) -> None:
    g = task.graph
    colors = {task.start: (230, 190, 20), task.pursuer_start: (214, 39, 40),
              task.exit: (44, 160, 44)}
    rec.log_graph(entity, sorted(g.nodes), sorted(g.edges), task.positions,
                  labels={n: str(n) for n in g.nodes}, colors=colors)


def _trace_sweep(rec: Recorder, result: SweepResult, seed: int, store: ResultStore) -> None:
    key = result.config.key
    task = fc.create("task", "vip-escort", **result.config.task)
    net = f"experiment-{key}/network"
    _network(rec, net, task)
    worst = min(result.settings, key=lambda s: s.x_q.value)
    traced = [result.trusted] + ([worst] if worst.label != result.trusted.label else [])
    for setting in traced:
        solver = fc.create("solver", setting.solver, **setting.solver_params)
        dist = simulate(task, solver, episodes=SAMPLE_EPISODES, seed=seed, record=True,
                        workers=1, progress=False, store=store)
        slug = setting.label.replace(" ", "-")
        for ep in dist.episodes or ():
            rec.log_episode(f"experiment-{key}/episodes/{slug}/episode-{ep.index}", ep,
                            task.positions, _agents, graph=net)
    for s in result.settings:
        rec.log_histogram(f"experiment-{key}/histograms/{s.label.replace(' ', '-')}",
                          s.distribution, bins=30)
    numeric = [s for s in result.settings if s.solver_params.get("depth") is not None]
    if numeric:
        rec.log_sweep(f"experiment-{key}/x_q", [int(s.solver_params["depth"]) for s in numeric],
                      [s.x_q.value for s in numeric],
                      f"x_Q against {result.config.trusted} (experiment {key})")
    rec.log_text(f"experiment-{key}/notes",
                 f"{result.config.title}; trusted {result.config.trusted}; reward range "
                 f"[{result.reward_range.low:g}, {result.reward_range.high:g}]")


def _trace_surrogate(rec: Recorder, result: SurrogateResult) -> None:
    key = result.config.key
    for point in result.points:
        for label, dist in point.candidates.items():
            rec.log_histogram(f"experiment-{key}/histograms/{point.label}/{label}"
                              .replace(" ", "-").replace("=", ""), dist, bins=30)
    rec.log_text(f"experiment-{key}/notes", result.config.title)


def write_traces(path: Path, results: Mapping[str, SweepResult | SurrogateResult], *,
                 seed: int, store: ResultStore) -> Path:
    """Write the recording for ``results`` to ``path`` (atomically, with :data:`RECORDER`)."""
    with fc.create("recorder", RECORDER, path=path, application_id=APPLICATION_ID) as rec:
        for result in results.values():
            if isinstance(result, SweepResult):
                _trace_sweep(rec, result, seed, store)
            else:
                _trace_surrogate(rec, result)
    return path
