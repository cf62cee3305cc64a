"""What an assessment declares: the task, the candidates, the trusted reference, the
factors, the evidence for x_M, x_P and x_I, a sweep, episodes and seed.

Every class here is a frozen value; nothing is built or checked against the registry until
:meth:`Assessment.plan` (see :mod:`famsec_core.assessment.plan`). How the work runs
(workers, an executor) is an argument of running, never part of the declaration.
"""

from __future__ import annotations

import itertools
import os
from collections.abc import Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import attrs

from ..values import FACTOR_KINDS, FrozenMapping, RewardRange

__all__ = [
    "ComponentChoice", "Candidate", "SimulatedTrusted", "SurrogateTrusted", "Trusted",
    "FactorChoice", "ObservationsFile", "ObservedEpisodesFile", "SimulatedField",
    "HistoryFile", "Command",
    "EvidenceSource", "Sweep", "SweepPoint", "Assessment", "AXIS_TARGETS", "NEEDED_KEYS",
]

#: The factor kinds that need more than the candidates' runs: the key path that supplies
#: each one's evidence, and what its absence is called in notes and errors.
NEEDED_KEYS: Mapping[str, tuple[str, str]] = {
    "x_I": ("evidence.x_I", "no command"), "x_M": ("evidence.x_M", "no observations"),
    "x_Q": ("trusted", "no trusted reference"), "x_P": ("evidence.x_P", "no history")}

#: What a sweep axis may vary: ``task.NAME`` or ``solver.NAME``.
AXIS_TARGETS = ("task", "solver")


def _frozen(values: Mapping[str, Any] | None) -> FrozenMapping:
    return values if isinstance(values, FrozenMapping) else FrozenMapping(dict(values or {}))


def _path(value: str | os.PathLike[str]) -> Path:
    return Path(value)


@attrs.frozen
class ComponentChoice:
    """A component by registered name, with the parameters it is built with."""

    name: str
    params: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)


@attrs.frozen
class Candidate:
    """A solver whose self-confidence the assessment reports, under a label of its own."""

    label: str
    solver: str
    params: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)


@attrs.frozen
class SimulatedTrusted:
    """The trusted reference as a solver simulated on the same task, from the same seed.

    ``episodes``: its episodes per run (``None``: the assessment's ``episodes``).
    """

    solver: str
    params: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)
    label: str = "trusted"
    episodes: int | None = None


@attrs.frozen
class SurrogateTrusted:
    """The trusted reference predicted by a saved surrogate (a model file).

    ``solver_inputs``: values of the trusted solver's parameters that the surrogate takes
    as inputs (else each is taken from the candidate's parameter of the same name).
    """

    path: Path = attrs.field(converter=_path)
    solver_inputs: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)


#: The trusted reference of an assessment: a solver simulated on the task, or a surrogate's
#: prediction of it.
Trusted = SimulatedTrusted | SurrogateTrusted


@attrs.frozen
class FactorChoice:
    """Which implementation computes a factor kind (``None``: the kind's default)."""

    name: str | None = None
    params: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)


@attrs.frozen
class ObservationsFile:
    """x_M evidence: transitions observed in the world, read from a file."""

    kind = "observations-file"
    path: Path = attrs.field(converter=_path)


@attrs.frozen
class ObservedEpisodesFile:
    """x_M evidence of a partially observed task: observed episodes (actions, the
    observed part and sensor bits per step) read from a file
    (:mod:`famsec_core.observed_episodes`), scored against the task's sensor model."""

    kind = "observed-episodes-file"
    path: Path = attrs.field(converter=_path)


@attrs.frozen
class SimulatedField:
    """x_M evidence: ``steps`` transitions the candidate's policy makes in a simulated world,
    the declared task with ``world`` parameters changed (the model keeps the declared ones)."""

    kind = "simulated-field"
    world: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)
    steps: int = 2000


@attrs.frozen
class HistoryFile:
    """x_P evidence: a history of past runs; ``record`` appends this assessment's runs."""

    kind = "history-file"
    path: Path = attrs.field(converter=_path)
    record: bool = False


@attrs.frozen
class Command:
    """x_I evidence: the user's command and the interpreter that reads it
    (``None``: the one the task's plugin recommends, else the only one installed)."""

    kind = "command"
    text: str
    interpreter: str | None = None


#: Where a factor's evidence comes from: observed transitions (x_M), observed episodes of
#: a partially observed task (x_M), a simulated world (x_M), a history of past runs (x_P)
#: or an operator's command (x_I).
EvidenceSource = ObservationsFile | ObservedEpisodesFile | SimulatedField | HistoryFile | Command


@attrs.frozen
class SweepPoint:
    """One point of a sweep: task and solver parameters that replace the declared ones."""

    task: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)
    solver: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_frozen)

    def label(self) -> str:
        parts = [f"{k}={v}" for k, v in self.task.items()]
        parts += [f"{k}={v}" for k, v in self.solver.items()]
        return ", ".join(parts)


def _point_tables(points: Iterable[Mapping[str, Any]]) -> tuple[Mapping[str, Any], ...]:
    return tuple(_frozen(p) for p in points)


def _candidate_tuple(candidates: Iterable[Candidate]) -> tuple[Candidate, ...]:
    return tuple(candidates)


def _axes(values: Mapping[str, Any] | None) -> FrozenMapping:
    return _frozen({k: tuple(v) for k, v in dict(values or {}).items()})


@attrs.frozen
class Sweep:
    """A grid (every combination of the axes' values) or a list of points.

    Axis names are ``task.NAME`` or ``solver.NAME``. A solver axis applies to every
    candidate whose solver has that parameter; the trusted run is shared across the values
    of solver axes and made once per task point.
    """

    grid: Mapping[str, tuple[Any, ...]] = attrs.field(factory=FrozenMapping, converter=_axes)
    points: tuple[Mapping[str, Any], ...] = attrs.field(default=(), converter=_point_tables)

    def axis_names(self) -> tuple[str, ...]:
        names = dict.fromkeys(self.grid)
        for point in self.points:
            names.update(dict.fromkeys(point))
        return tuple(names)

    def expand(self) -> Iterator[SweepPoint]:
        """Every point, grid points first in row-major order, then the listed points."""
        if self.grid:
            names = list(self.grid)
            for combo in itertools.product(*(self.grid[n] for n in names)):
                yield _point(dict(zip(names, combo, strict=True)))
        for point in self.points:
            yield _point(point)


def _point(values: Mapping[str, Any]) -> SweepPoint:
    task = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("task.")}
    solver = {k.split(".", 1)[1]: v for k, v in values.items() if k.startswith("solver.")}
    return SweepPoint(task, solver)


def _factors(values: Mapping[str, FactorChoice] | None) -> FrozenMapping:
    return _frozen(values)


@attrs.frozen
class Assessment:
    """A whole factor pipeline, declared: run it with :meth:`run`, check it with :meth:`plan`.

    ``factors`` maps a factor kind (``x_Q``, ...) to the implementation that computes it
    (kinds left out use their default implementation); ``evidence`` maps ``x_M``, ``x_P``
    and ``x_I`` to their evidence source. x_Q needs ``trusted``; x_O needs nothing more
    than the candidates' runs. A factor without evidence is left out of the report, and a
    note says so. ``reward_range`` fixes x_Q's r_L and r_H instead of the rule (the
    runs' extremes, or the surrogate's stored range).
    """

    task: ComponentChoice
    candidates: tuple[Candidate, ...] = attrs.field(converter=_candidate_tuple)
    trusted: Trusted | None = None
    factors: Mapping[str, FactorChoice] = attrs.field(factory=FrozenMapping,
                                                      converter=_factors)
    evidence: Mapping[str, EvidenceSource] = attrs.field(factory=FrozenMapping,
                                                         converter=_frozen)
    sweep: Sweep | None = None
    episodes: int = 250
    seed: int = 0
    title: str | None = None
    reward_range: RewardRange | None = None

    def factor_kinds(self) -> tuple[str, ...]:
        """The kinds this assessment computes, in the report's order."""
        return tuple(FACTOR_KINDS)

    def missing_evidence(self, kind: str) -> tuple[str, str] | None:
        """``(key path, what is missing)`` that leaves the factor ``kind`` out of the
        report, known before anything runs (:data:`NEEDED_KEYS`); None: it is assessed."""
        needed = NEEDED_KEYS.get(kind)
        if needed is None:
            return None
        key = needed[0]
        declared = self.trusted is not None if key == "trusted" \
            else key.split(".", 1)[1] in self.evidence
        return None if declared else needed

    def plan(self, *, registry: Any = None, source: str = "assessment") -> Any:
        """Check every input and build every component; no episode is simulated.

        Errors name ``source`` (the file it came from) and the key path at fault.
        """
        from .plan import build_plan

        return build_plan(self, registry=registry, source=source)

    def run(self, **how: Any) -> Any:
        """Plan, then simulate and assess; see :func:`famsec_core.assessment.run`."""
        from .run import run_assessment

        return run_assessment(self, **how)

    def to_toml(self) -> str:
        """The same pipeline as a TOML file (:func:`famsec_core.assessment.loads` reads it)."""
        from .toml_writer import dumps

        return dumps(self)
