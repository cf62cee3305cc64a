"""The paper's experiments (its Table 2) at three sizes: the presets.

Experiments 1, 2 and classes are the shipped assessment files (:mod:`.shipped`), at the
paper's scale; a preset changes only their episodes per setting and, for experiment 2, the
depths (a :class:`DirectExperiment`). Experiments 3 and 4 fit a surrogate of the trusted
solver first (a :class:`SurrogateConfig`). The partially observable experiment ``pomdp``
runs two shipped files (a :class:`PomdpExperiment`): its solver comparison and its sensor
sweep; the smoke preset shrinks the comparison's POMCP grid as well. ``paper`` uses the
paper's parameters and 250 episodes per setting. ``quick`` keeps every task and solver
parameter the same and shrinks the episode counts, experiment 2's depth grid and the
surrogate designs, so it shows the same shapes in one to two minutes. ``smoke`` is smaller
still, for the test suite.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import attrs

from famsec_core.assessment import Assessment
from famsec_core.errors import ParameterError
from famsec_core.params import suggest

from .shipped import ASSESSMENT_FILES, load_shipped

__all__ = ["EXPERIMENTS", "PRESETS", "DirectExperiment", "SurrogateConfig", "PomdpExperiment",
           "Preset", "preset"]

#: The experiments ``famsec reproduce`` runs: the paper's four, the solver classes and the
#: partially observable escort.
EXPERIMENTS = ("1", "2", "3", "4", "classes", "pomdp")


def _axes(values: Mapping[str, Any]) -> dict[str, tuple[Any, ...]]:
    return {k: tuple(v) for k, v in values.items()}


@attrs.frozen
class DirectExperiment:
    """A direct experiment at a preset's size: its shipped assessment file, the episodes
    per setting, and sweep axes whose values the preset replaces (``solver.depth``)."""

    key: str
    episodes: int
    axes: Mapping[str, tuple[Any, ...]] = attrs.field(factory=dict, converter=_axes)

    @property
    def file(self) -> str:
        return ASSESSMENT_FILES[self.key]

    def assessment(self, seed: int | None = None) -> Assessment:
        """The shipped file with this preset's episodes and axes (and ``seed``, if given)."""
        base = load_shipped(self.file)
        sweep = base.sweep
        if self.axes:
            unknown = [a for a in self.axes if sweep is None or a not in sweep.grid]
            if sweep is None or unknown:
                raise ParameterError(f"{self.file} has no sweep axis {unknown[0]!r} for the "
                                     "preset to change")
            sweep = attrs.evolve(sweep, grid={**sweep.grid, **self.axes})
        return attrs.evolve(base, episodes=self.episodes, sweep=sweep,
                            seed=base.seed if seed is None else seed)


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
class PomdpExperiment:
    """The partially observable escort at a preset's size: the solver comparison
    (``pomdp.toml``) and the sensor sweep (``pomdp-sensors.toml``), each a
    :class:`DirectExperiment` of its shipped file."""

    key: str
    solvers: DirectExperiment
    sensors: DirectExperiment

    @property
    def title(self) -> str:
        return "Partial observability: the escort with ground sensors"


@attrs.frozen
class Preset:
    name: str
    description: str
    experiments: Mapping[str, DirectExperiment | SurrogateConfig | PomdpExperiment]


_ORIGINAL_34 = {"network": "original", "p_trans": 0.7, "discount": 0.95, "rwd_exit": 2000.0,
                "rwd_caught": -2000.0, "rwd_sense": -100.0, "max_steps": 100}


def _pomdp(episodes: int, grid: Mapping[str, tuple[Any, ...]] | None = None
           ) -> PomdpExperiment:
    """The pomdp experiment with ``episodes`` per setting (``grid``: the comparison's
    POMCP axes replaced; None keeps the file's)."""
    return PomdpExperiment("pomdp", DirectExperiment("pomdp", episodes, grid or {}),
                           DirectExperiment("pomdp-sensors", episodes))


def _build(episodes: int, design_points_3: int, design_points_4: int,
           exp2_depths: tuple[int, ...] | None, surrogate: str,
           pomdp: PomdpExperiment | None = None) -> dict[str, Any]:
    """A preset's experiments; ``exp2_depths`` None keeps experiment 2's file grid;
    ``pomdp`` None: the pomdp files at ``episodes`` per setting."""
    trusted_34 = {"depth": 8, "iterations": 1000, "exploration": 1000.0}
    cands = (("depth 3", {"depth": 3, "iterations": 1000, "exploration": 1000.0}),
             ("depth 1", {"depth": 1, "iterations": 1000, "exploration": 1000.0}))
    return {
        "1": DirectExperiment("1", episodes),
        "2": DirectExperiment("2", episodes, {} if exp2_depths is None
                              else {"solver.depth": exp2_depths}),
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
        "classes": DirectExperiment("classes", episodes),
        "pomdp": pomdp or _pomdp(episodes),
    }


#: The smoke preset's POMCP grid in the pomdp comparison (the file's: depths 2, 5, 10, 20
#: by 100, 1000, 10000 iterations).
SMOKE_POMDP_GRID = {"solver.depth": (2, 10), "solver.iterations": (100, 1000)}

#: The presets by name: ``paper`` (250 episodes per setting), ``quick`` and ``smoke``.
PRESETS: dict[str, Preset] = {
    "paper": Preset("paper", "the paper's parameters, 250 episodes per setting",
                    _build(250, 41, 96, None, "gp")),
    "quick": Preset("quick", "the paper's parameters, 40 episodes per setting and small "
                    "surrogate designs", _build(40, 11, 24, (1, 7, 13, 19, 25, 28), "gp")),
    "smoke": Preset("smoke", "for tests: the paper's parameters, 8 episodes per setting, "
                    "tiny designs, three depths in experiment 2, four POMCP settings",
                    _build(8, 5, 8, (1, 13, 25), "gp", _pomdp(8, SMOKE_POMDP_GRID))),
}


def preset(name: str) -> Preset:
    """The preset called ``name`` (``quick``, ``paper`` or ``smoke``)."""
    if name not in PRESETS:
        raise ParameterError(f"unknown preset {name!r}{suggest(name, PRESETS)}; expected one "
                             f"of {', '.join(PRESETS)}")
    return PRESETS[name]
