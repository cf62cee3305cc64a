"""Node ids, positions and the mapping of a network's coordinates into rerun's graph view.

The graph view draws in screen units with y pointing down and fixed-size nodes, so drawing
coordinates (any scale, y up) are centred, scaled to a fixed extent and flipped. The same
positions always give the same frame, so a network and the agents drawn on it line up.
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Hashable, Iterable, Mapping

import attrs

from famsec_core.errors import ParameterError

__all__ = ["VIEW_EXTENT", "ViewFrame", "node_key", "check_positions", "check_color",
           "agent_offset"]

#: Width of the larger side of a network's bounding box in graph-view units.
VIEW_EXTENT = 1000.0


def node_key(node: Hashable) -> str:
    """The rerun node id of a node: integral numbers as plain integers, else ``str``."""
    if isinstance(node, numbers.Integral) and not isinstance(node, bool):
        return str(int(node))
    return str(node)


@attrs.frozen
class ViewFrame:
    """Centre and scale that map drawing coordinates into graph-view units (y down)."""

    cx: float
    cy: float
    scale: float

    @classmethod
    def fit(cls, points: Iterable[tuple[float, float]], extent: float = VIEW_EXTENT
            ) -> ViewFrame:
        pts = list(points)
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        span = max(max(xs) - min(xs), max(ys) - min(ys))
        scale = extent / span if span > 0 else 1.0
        return cls((max(xs) + min(xs)) / 2, (max(ys) + min(ys)) / 2, scale)

    def __call__(self, xy: tuple[float, float]) -> tuple[float, float]:
        return ((xy[0] - self.cx) * self.scale, -(xy[1] - self.cy) * self.scale)


def check_positions(positions: Mapping[Hashable, Iterable[float]],
                    required: Iterable[Hashable] = ()) -> dict[str, tuple[float, float]]:
    """Positions keyed by :func:`node_key`; each a finite ``(x, y)``; ``required`` all present."""
    if not isinstance(positions, Mapping) or not positions:
        raise ParameterError(
            f"positions must be a non-empty mapping of node id -> (x, y), got "
            f"{type(positions).__name__}")
    out: dict[str, tuple[float, float]] = {}
    for node, xy in positions.items():
        try:
            x, y = (float(v) for v in xy)
        except (TypeError, ValueError):
            raise ParameterError(
                f"position of node {node!r} is {xy!r}; expected two numbers (x, y)") from None
        if not (math.isfinite(x) and math.isfinite(y)):
            raise ParameterError(f"position of node {node!r} is ({x}, {y}); must be finite")
        out[node_key(node)] = (x, y)
    missing = [n for n in required if node_key(n) not in out]
    if missing:
        raise ParameterError(
            f"positions lack node(s) {', '.join(map(repr, missing[:5]))}"
            + (" ..." if len(missing) > 5 else "") + "; every node needs an (x, y)")
    return out


def check_color(what: str, color: object) -> tuple[int, ...]:
    """An RGB or RGBA colour as 3 or 4 integers in 0..255."""
    try:
        parts = tuple(color)  # type: ignore[call-overload]
    except TypeError:
        parts = ()
    if len(parts) not in (3, 4) or not all(
            isinstance(c, numbers.Integral) and not isinstance(c, bool) and 0 <= c <= 255
            for c in parts):
        raise ParameterError(
            f"colour of {what} is {color!r}; expected (r, g, b) or (r, g, b, a) integers 0..255")
    return tuple(int(c) for c in parts)


def agent_offset(index: int, distance: float) -> tuple[float, float]:
    """Where the ``index``-th agent sits relative to its node: around it, first up-left.

    Agents are drawn beside their node (not on it) so the node's label stays readable and
    two agents on the same node (a capture) stay visible side by side.
    """
    angle = math.radians(135.0 - 90.0 * index)
    return (distance * math.cos(angle), -distance * math.sin(angle))
