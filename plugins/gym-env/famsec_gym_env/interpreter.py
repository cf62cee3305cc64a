"""``frozenlake-commands``: a tiny interpreter of commands about FrozenLake, for x_I.

It reads two things from a command: the map (4x4 or 8x8) and whether the ice is slippery.
Its profiles are the four combinations, each with the task settings that configure the
``gym-env`` task (``id`` and ``kwargs``). Each attribute is read from cue words: a map
cue (``8x8``, ``big``, ``large`` / ``4x4``, ``small``) or a slipperiness cue (``slippery``,
``icy``, ``slides`` / ``dry``, ``grippy``, ``solid``; a slipperiness cue right after
``not``, ``no``, ``non`` or ``without`` counts for the other side). An attribute whose cues
all point one way gets probability ``CUE_PROBABILITY`` (0.9, a cue taken to be right nine
times in ten) for that side; with no cue, or cues both ways, it stays 0.5. The profile
probabilities are the products (the attributes read independently). A command with no cue
at all is not understood (``known`` false).
"""

from __future__ import annotations

import re
from typing import Any

import numpy as np

from famsec_core import Interpretation, Interpreter

__all__ = ["FrozenLakeInterpreter", "CUE_PROBABILITY", "PROFILES", "settings"]

#: The probability an attribute's side gets when its cues all point to it.
CUE_PROBABILITY = 0.9

_MAPS = {"4x4": ("4x4", "4-by-4", "small", "little", "tiny"),
         "8x8": ("8x8", "8-by-8", "big", "large", "huge")}
_SLIP = {True: ("slippery", "icy", "slides", "sliding", "slips", "slip", "slick"),
         False: ("dry", "grippy", "solid", "nonslippery", "deterministic")}
_NEGATIONS = ("not", "no", "non", "without", "never")

#: The profiles: (name, map, slippery); each stands for gym-env settings (:func:`settings`).
PROFILES: tuple[tuple[str, str, bool], ...] = tuple(
    (f"{size} {'slippery' if slip else 'not slippery'}", size, slip)
    for size in ("4x4", "8x8") for slip in (True, False))


def settings(size: str, slip: bool) -> dict[str, Any]:
    """The gym-env parameters of a profile."""
    return {"id": "FrozenLake-v1" if size == "4x4" else "FrozenLake8x8-v1",
            "kwargs": {"is_slippery": slip}}


def _words(command: str) -> list[str]:
    text = re.sub(r"(\d)\s*(?:x|by)\s*(\d)", r"\1x\2", command.lower())
    return re.findall(r"[a-z0-9]+(?:x[0-9]+)?", text)


def _side(votes: list[tuple[Any, str]]) -> tuple[Any, list[str]]:
    """The side every cue points to (None when none or both), and the cues in order."""
    sides = {side for side, _cue in votes}
    return (sides.pop() if len(sides) == 1 else None), [cue for _side, cue in votes]


class FrozenLakeInterpreter(Interpreter):
    """Reads the map size and the slipperiness of FrozenLake from a command."""

    name = "frozenlake-commands"
    summary = ("FrozenLake commands: the map (4x4, 8x8) and the ice (slippery or not) from "
               "cue words")
    version = "1"

    def interpret(self, command: str) -> Interpretation:
        words = _words(command)
        maps: list[tuple[Any, str]] = []
        slips: list[tuple[Any, str]] = []
        for i, w in enumerate(words):
            maps += [(size, w) for size, cues in _MAPS.items() if w in cues]
            for side, cues in _SLIP.items():
                if w in cues:
                    negated = i > 0 and words[i - 1] in _NEGATIONS
                    slips.append((side != negated, f"{words[i - 1]} {w}" if negated else w))
        size, size_cues = _side(maps)
        slip, slip_cues = _side(slips)
        p_size = {"4x4": 0.5, "8x8": 0.5}
        if size is not None:
            p_size = {k: CUE_PROBABILITY if k == size else 1 - CUE_PROBABILITY for k in p_size}
        p_slip = {True: 0.5, False: 0.5}
        if slip is not None:
            p_slip = {k: CUE_PROBABILITY if k == slip else 1 - CUE_PROBABILITY for k in p_slip}
        p = np.array([p_size[m] * p_slip[sl] for _n, m, sl in PROFILES])
        _name, best_size, best_slip = PROFILES[int(np.argmax(p))]
        known = bool(size_cues or slip_cues)
        read = [_reading("map", size, size_cues),
                _reading("ice", None if slip is None else
                         ("slippery" if slip else "not slippery"), slip_cues)]
        message = ("read: " + "; ".join(read)) if known else \
            "no cue about the map or the ice: not understood"
        return Interpretation(command=command, profiles=tuple(n for n, _m, _s in PROFILES),
                              probabilities=p / p.sum(),
                              task_spec=settings(best_size, best_slip), message=message,
                              known=known)


def _reading(what: str, side: Any, cues: list[str]) -> str:
    if side is not None:
        return f"{what} {side} (from {', '.join(cues)})"
    return f"{what} unclear" + (f" (cues both ways: {', '.join(cues)})" if cues else "")
