"""The ``--rerun FILE`` recording of a reproduction: networks, episodes, histograms, sweeps.

The recorder is the registry's ``rerun`` (:data:`RECORDER`); this module only says what to
record, through the core's :class:`~famsec_core.Recorder` interface.

For every direct sweep (experiments 1, 2 and classes, and the pomdp experiment's solver
comparison) it records the road network, a few sample episodes of the trusted solver and
of the weakest candidate (re-simulated with per-step records: positions over the ``step``
timeline, rewards and, for MCTS, each decision's root Q values and visit counts), every
setting's reward histogram and the x_Q sweep (for pomdp one series over depth per POMCP
iteration budget, and QMDP's x_O over tp, in percent, from the sensor sweep). Surrogate
experiments add their candidates' histograms.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import famsec_core as fc
from famsec_core import Recorder
from famsec_core.engine import simulate
from famsec_core.store import ResultStore

from .pomdp import QMDP, PomdpResult
from .surrogate_experiments import SurrogateResult
from .sweeps import SweepResult

__all__ = ["write_traces", "SAMPLE_EPISODES", "RECORDER", "APPLICATION_ID"]

#: The recorder (a registry name) that writes ``--rerun FILE``.
RECORDER = "rerun"
#: The application id the recording carries.
APPLICATION_ID = "famsec-reproduce"

#: Episodes re-simulated with per-step records, per traced solver.
SAMPLE_EPISODES = 3


def _slug(label: str) -> str:
    """``label`` as one entity-path part: spaces become '-', other characters outside
    letters, digits, '_', '-' and '.' are dropped (``POMCP depth 2, 100 its`` ->
    ``POMCP-depth-2-100-its``)."""
    return "-".join("".join(c for c in word if c.isalnum() or c in "_-.")
                    for word in label.split())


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
    task = fc.create("task", result.config.task_name, **result.config.task)
    net = f"experiment-{key}/network"
    _network(rec, net, task)
    worst = min(result.settings, key=lambda s: s.x_q.value)
    traced = [result.trusted] + ([worst] if worst.label != result.trusted.label else [])
    for setting in traced:
        solver = fc.create("solver", setting.solver, **setting.solver_params)
        dist = simulate(task, solver, episodes=SAMPLE_EPISODES, seed=seed, record=True,
                        workers=1, progress=False, store=store)
        slug = _slug(setting.label)
        for ep in dist.episodes or ():
            rec.log_episode(f"experiment-{key}/episodes/{slug}/episode-{ep.index}", ep,
                            task.positions, _agents, graph=net)
    for s in result.settings:
        rec.log_histogram(f"experiment-{key}/histograms/{_slug(s.label)}",
                          s.distribution, bins=30)
    numeric = [s for s in result.settings if s.solver_params.get("depth") is not None]
    budgets = sorted({s.solver_params["iterations"] for s in numeric
                      if s.solver == "pomcp"})
    for its in budgets:
        row = sorted((s for s in numeric if s.solver_params.get("iterations") == its),
                     key=lambda s: s.solver_params["depth"])
        rec.log_sweep(f"experiment-{key}/x_q/{its}-its",
                      [int(s.solver_params["depth"]) for s in row],
                      [s.x_q.value for s in row],
                      f"x_Q against {result.config.trusted}, POMCP with {its} iterations")
    if numeric and not budgets:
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


def _trace_pomdp(rec: Recorder, result: PomdpResult, seed: int, store: ResultStore) -> None:
    _trace_sweep(rec, result.comparison, seed, store)
    key = result.config.key
    qmdp = result.sensors.of(QMDP)
    rec.log_sweep(f"experiment-{key}/sensors/x_o", [round(100 * s.tp) for s in qmdp],
                  [s.x_o.value for s in qmdp], "QMDP's x_O as the sensors improve",
                  timeline="tp_percent")
    for s in result.sensors.settings:
        rec.log_histogram(f"experiment-{key}/sensors/histograms/tp-{round(100 * s.tp)}/"
                          f"{_slug(s.label.split(' ')[0])}", s.distribution, bins=30)


def write_traces(path: Path, results: Mapping[str, SweepResult | SurrogateResult], *,
                 seed: int, store: ResultStore) -> Path:
    """Write the recording for ``results`` to ``path`` (atomically, with :data:`RECORDER`)."""
    with fc.create("recorder", RECORDER, path=path, application_id=APPLICATION_ID) as rec:
        for result in results.values():
            if isinstance(result, PomdpResult):
                _trace_pomdp(rec, result, seed, store)
            elif isinstance(result, SweepResult):
                _trace_sweep(rec, result, seed, store)
            else:
                _trace_surrogate(rec, result)
    return path
