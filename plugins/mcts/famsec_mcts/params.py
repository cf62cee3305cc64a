"""The MCTS solver's declared parameters, including the leaf estimator's validation."""

from __future__ import annotations

import hashlib
from collections.abc import Callable
from typing import Any

import attrs
import numpy as np

from famsec_core import Param, ParamSpec
from famsec_core.params import suggest

__all__ = ["LEAF_NAMES", "LeafParam", "PARAMS"]

#: The named leaf estimators.
LEAF_NAMES = ("rollout", "zero", "value-iteration")

_LEAF_ALLOWED = ("one of 'rollout', 'zero', 'value-iteration'; from Python also an array "
                 "of V(s) per tabular state index or a callable state -> V(s)")


def _validate_leaf(value: Any) -> Any:
    if isinstance(value, str):
        name = value.strip()
        if name not in LEAF_NAMES:
            raise ValueError(f"got {value!r}; expected {_LEAF_ALLOWED}"
                             f"{suggest(name, LEAF_NAMES)}")
        return name
    if callable(value):
        return value
    try:
        arr = np.array(value, dtype=np.float64)
    except (TypeError, ValueError):
        arr = None
    if arr is None or arr.ndim == 0:
        raise ValueError(f"got {value!r} ({type(value).__name__}); expected {_LEAF_ALLOWED}")
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"got a value array of shape {arr.shape}; expected a non-empty "
                         "1-D array with one V(s) per tabular state index")
    bad = np.flatnonzero(~np.isfinite(arr))
    if bad.size:
        raise ValueError(f"value array entry {int(bad[0])} is {arr[bad[0]]!r}; values must "
                         "be finite")
    arr.setflags(write=False)
    return arr


def _encode_leaf(value: Any) -> Any:
    if isinstance(value, str):
        return value
    if isinstance(value, np.ndarray):
        digest = hashlib.sha256(np.ascontiguousarray(value, np.float64).tobytes()).hexdigest()
        return {"values": int(value.size), "sha256": digest}
    fn: Callable[..., Any] = value
    return {"function": f"{getattr(fn, '__module__', '?')}.{getattr(fn, '__qualname__', fn)!s}"}


@attrs.frozen
class LeafParam(Param):
    """The ``leaf`` parameter: a name or, from Python, a value array or function."""

    def allowed(self) -> str:
        return _LEAF_ALLOWED


#: The MCTS solver's declared parameters.
PARAMS = ParamSpec((
    Param("depth", int, 10, "search depth d_mcts: tree levels plus rollout steps per "
          "simulation", low=1, high=10_000),
    Param("iterations", int, 100, "simulations per decision its_mcts (the tree grows by up "
          "to one node each)", low=1, high=10_000_000),
    Param("exploration", float, 1.0, "UCB1 exploration constant e_mcts (0 = greedy in Q)",
          low=0.0),
    Param("reuse_tree", bool, False, "keep the tree across the decisions of an episode "
          "instead of rebuilding it at each decision"),
    LeafParam("leaf", object, "rollout", "value of a newly added state: a uniformly random "
              "rollout of the remaining depth, zero, or a value function (value "
              "iteration's, solved on the task)", validator=_validate_leaf,
              encode=_encode_leaf),
    Param("backend", str, "auto", "where the search runs: compiled for tasks with a tabular "
          "export, else Python ('auto'); results are identical, only speed differs",
          choices=("auto", "compiled", "python")),
))
