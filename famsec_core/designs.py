"""Designs over varied parameters: axes and the point sets that sample them.

An :class:`Axis` is one varied task or solver parameter with its range, on a linear or a
log scale. :func:`design_points` places ``points`` points over the axes from a seeded
scrambled Sobol or Halton sequence, a Latin hypercube, plain uniform draws, or a grid
(``points`` per axis), rounding integer parameters.
"""

from __future__ import annotations

import math
import re
import warnings
from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

from .errors import ParameterError
from .params import suggest

__all__ = ["DESIGNS", "Axis", "design_unit", "design_points"]

#: Design methods: scrambled Sobol, scrambled Halton, Latin hypercube, uniform, grid.
DESIGNS = ("sobol", "halton", "lhs", "random", "grid")

_AXIS_RE = re.compile(r"^\s*(?:(task|solver)\.)?([A-Za-z_][A-Za-z0-9_]*)\s*=\s*([^:]+):([^:]+)"
                      r"(?::(lin|log))?\s*$")



@attrs.frozen
class Axis:
    """One varied parameter: ``target`` (task or solver), its name and its range.

    ``log`` spaces the design on a log scale (``low`` must then be > 0).
    """

    target: str
    name: str
    low: float = attrs.field(converter=float)
    high: float = attrs.field(converter=float)
    log: bool = False

    def __attrs_post_init__(self) -> None:
        if self.target not in ("task", "solver"):
            raise ParameterError(f"axis {self.name!r}: target {self.target!r} must be 'task' "
                                 "or 'solver'")
        if not (math.isfinite(self.low) and math.isfinite(self.high)) or self.low >= self.high:
            raise ParameterError(f"axis {self.label}: range {self.low!r}:{self.high!r} must be "
                                 "two finite numbers, low < high")
        if self.log and self.low <= 0:
            raise ParameterError(f"axis {self.label}: a log axis needs low > 0; got "
                                 f"{self.low!r}")

    @property
    def label(self) -> str:
        return f"{self.target}.{self.name}"

    @classmethod
    def parse(cls, text: str) -> Axis:
        """``[task.|solver.]NAME=LOW:HIGH[:lin|log]``; a bare name is a task parameter."""
        m = _AXIS_RE.match(text)
        if not m:
            raise ParameterError(f"cannot read axis {text!r}; expected "
                                 "[task.|solver.]NAME=LOW:HIGH[:log], e.g. p_trans=0:1 or "
                                 "solver.exploration=10:1000:log")
        target, name, lo, hi, scale = m.groups()
        try:
            low, high = float(lo), float(hi)
        except ValueError:
            raise ParameterError(f"axis {text!r}: {lo!r} and {hi!r} must be numbers") from None
        return cls(target or "task", name, low, high, scale == "log")

    def values(self, unit: np.ndarray) -> np.ndarray:
        """Map unit-interval coordinates to parameter values on this axis."""
        u = np.asarray(unit, dtype=float)
        if self.log:
            return np.exp(np.log(self.low) + u * (np.log(self.high) - np.log(self.low)))
        return self.low + u * (self.high - self.low)

    def to_json(self) -> dict[str, Any]:
        return attrs.asdict(self)

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> Axis:
        return cls(data["target"], data["name"], data["low"], data["high"],
                   bool(data.get("log", False)))


def design_unit(method: str, points: int, dims: int, seed: int) -> np.ndarray:
    """``points`` x ``dims`` coordinates in [0, 1] (grid: ``points`` per axis)."""
    from scipy.stats import qmc

    if method not in DESIGNS:
        raise ParameterError(f"design {method!r}{suggest(method, DESIGNS)} is not one of "
                             f"{', '.join(DESIGNS)}")
    if method == "grid":
        if points < 2:
            raise ParameterError(f"a grid needs at least 2 points per axis; got {points}")
        axes = np.meshgrid(*([np.linspace(0.0, 1.0, points)] * dims), indexing="ij")
        return np.column_stack([a.ravel() for a in axes])
    if points < 1:
        raise ParameterError(f"a design needs at least 1 point; got {points}")
    rng = np.random.default_rng(seed)
    if method == "random":
        return rng.random((points, dims))
    engine = {"sobol": qmc.Sobol, "halton": qmc.Halton, "lhs": qmc.LatinHypercube}[method]
    with warnings.catch_warnings():
        # Sobol's balance properties need a power of 2; other sizes are still space-filling.
        warnings.filterwarnings("ignore", "The balance properties", UserWarning)
        return engine(dims, rng=rng).random(points)


def design_points(axes: Sequence[Axis], method: str, points: int, seed: int,
                  integer: Sequence[bool] | None = None) -> np.ndarray:
    """The design in parameter units; integer axes are rounded."""
    unit = design_unit(method, points, len(axes), seed)
    cols = [ax.values(unit[:, j]) for j, ax in enumerate(axes)]
    if integer is not None:
        cols = [np.rint(c) if is_int else c for c, is_int in zip(cols, integer, strict=True)]
    return np.column_stack(cols) if cols else np.zeros((points, 0))

