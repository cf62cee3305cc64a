"""The paper's experiments as data: SPEC section 7's Table 2, and the two presets.

``paper`` uses the paper's parameters and 250 episodes per setting. ``quick`` keeps every
task and solver parameter the same and shrinks the episode counts, experiment 2's depth
grid and the surrogate designs, so it shows the same shapes in about a minute. ``smoke`` is
smaller still, for the test suite.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from famsec_core.errors import ParameterError
from famsec_core.params import suggest

__all__ = ["EXPERIMENTS", "PRESETS", "SweepConfig", "SurrogateConfig", "Preset", "preset"]

EXPERIMENTS = ("1", "2", "3", "4", "classes")


@attrs.frozen
class SweepConfig:
    """A direct comparison: candidate solvers against a trusted one on one task.

    ``trusted`` is the label of the trusted setting; ``solvers`` maps labels to
    ``(solver name, solver params)``.
    """

    key: str
    title: str
    task: Mapping[str, Any]
    solvers: tuple[tuple[str, str, Mapping[str, Any]], ...]
    trusted: str
    episodes: int
    varies: str

    def labels(self) -> tuple[str, ...]:
        return tuple(label for label, _, _ in self.solvers)


@attrs.frozen
class SurrogateConfig:
    """An experiment with a surrogate of the trusted solver over varied parameters.

    ``design`` ranges are ``{name: (low, high)}`` over task parameters (``task.``) and
    trusted-solver parameters (``solver.``); the candidates are evaluated at ``points``.
    """

    key: str
    title: str
    task: Mapping[str, Any]
    trusted: Mapping[str, Any]
    candidates: tuple[tuple[str, Mapping[str, Any]], ...]
    design: Mapping[str, tuple[float, float]]
    design_points: int
    points: tuple[tuple[str, Mapping[str, float]], ...]
    episodes: int
    surrogate: str
    surrogate_params: Mapping[str, Any] = attrs.field(factory=dict)


@attrs.frozen
class Preset:
    name: str
    description: str
    experiments: Mapping[str, SweepConfig | SurrogateConfig]


_ORIGINAL_1 = {"network": "original", "p_trans": 0.7, "discount": 0.90, "rwd_exit": 2000.0,
               "rwd_caught": -2000.0, "rwd_sense": -200.0, "max_steps": 100}
_MEDIUM_2 = {"network": "medium", "p_trans": 0.7, "discount": 0.95, "rwd_exit": 2000.0,
             "rwd_caught": -2000.0, "rwd_sense": -200.0, "max_steps": 100}
_ORIGINAL_34 = {"network": "original", "p_trans": 0.7, "discount": 0.95, "rwd_exit": 2000.0,
                "rwd_caught": -2000.0, "rwd_sense": -100.0, "max_steps": 100}
_CLASSES = {"network": "original", "p_trans": 0.8, "discount": 0.95, "rwd_exit": 2000.0,
            "rwd_caught": -2000.0, "rwd_sense": -100.0, "max_steps": 100}


def _mcts(depth: int, iterations: int, exploration: float) -> tuple[str, str, dict[str, Any]]:
    return (f"depth {depth}", "mcts",
            {"depth": depth, "iterations": iterations, "exploration": exploration})


def _build(episodes: int, design_points_3: int, design_points_4: int,
           exp2_depths: tuple[int, ...], surrogate: str) -> dict[str, Any]:
    trusted_34 = {"depth": 8, "iterations": 1000, "exploration": 1000.0}
    cands = (("depth 3", {"depth": 3, "iterations": 1000, "exploration": 1000.0}),
             ("depth 1", {"depth": 1, "iterations": 1000, "exploration": 1000.0}))
    return {
        "1": SweepConfig(
            "1", "Experiment 1: MCTS depth on the original network", _ORIGINAL_1,
            tuple(_mcts(d, 100, 1000.0) for d in range(1, 11)), "depth 9", episodes,
            "depth"),
        "2": SweepConfig(
            "2", "Experiment 2: MCTS depth on the medium network", _MEDIUM_2,
            tuple(_mcts(d, 1000, 2000.0) for d in exp2_depths), "depth 25", episodes,
            "depth"),
        "3": SurrogateConfig(
            "3", "Experiment 3: varying p_trans, with a surrogate of the trusted solver",
            _ORIGINAL_34, trusted_34, cands, {"task.p_trans": (0.0, 1.0)}, design_points_3,
            (("p_trans = 0.25", {"task.p_trans": 0.25}),
             ("p_trans = 0.75", {"task.p_trans": 0.75})), episodes, surrogate),
        "4": SurrogateConfig(
            "4", "Experiment 4: varying p_trans and the trusted solver's exploration",
            _ORIGINAL_34, trusted_34, cands,
            {"task.p_trans": (0.0, 1.0), "solver.exploration": (10.0, 1000.0)},
            design_points_4,
            (("A", {"task.p_trans": 0.25, "solver.exploration": 50.0}),
             ("B", {"task.p_trans": 0.75, "solver.exploration": 800.0})), episodes,
            surrogate),
        "classes": SweepConfig(
            "classes", "Solver classes: MCTS depths against value iteration", _CLASSES,
            (("value iteration", "value-iteration", {}),
             *(_mcts(d, 2000, 2000.0) for d in (1, 3, 6, 10, 15, 30))),
            "value iteration", episodes, "solver"),
    }


PRESETS: dict[str, Preset] = {
    "paper": Preset("paper", "the paper's parameters, 250 episodes per setting",
                    _build(250, 41, 96, tuple(range(1, 29, 3)), "gp")),
    "quick": Preset("quick", "the paper's parameters, 40 episodes per setting and small "
                    "surrogate designs", _build(40, 11, 24, (1, 7, 13, 19, 25, 28), "gp")),
    "smoke": Preset("smoke", "for tests: the paper's parameters, 8 episodes per setting, "
                    "tiny designs, three depths in experiment 2",
                    _build(8, 5, 8, (1, 13, 25), "gp")),
}


def preset(name: str) -> Preset:
    """The preset called ``name`` (``quick``, ``paper`` or ``smoke``)."""
    if name not in PRESETS:
        raise ParameterError(f"unknown preset {name!r}{suggest(name, PRESETS)}; expected one "
                             f"of {', '.join(PRESETS)}")
    return PRESETS[name]
