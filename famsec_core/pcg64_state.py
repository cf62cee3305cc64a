"""Moving a numpy PCG64 generator's state in and out of compiled code.

Compiled kernels draw with :func:`famsec_core.pcg64_numba.next_double_from_words` from a
``uint64[4]`` state ``(state_hi, state_lo, inc_hi, inc_lo)``, which equals ``Generator.random()`` on
the generator that state came from. A policy's ``act(state, rng)`` receives a numpy
``Generator``: its PCG64 state is copied out, stepped by the search, and written back,
so the generator continues exactly as if the search had called ``rng.random()``.
"""

from __future__ import annotations

import numpy as np

__all__ = ["pcg64_words", "store_pcg64_words"]

_LO64 = (1 << 64) - 1


def pcg64_words(rng: np.random.Generator) -> np.ndarray | None:
    """The generator's PCG64 state as ``uint64[4]``, or None for another bit generator."""
    bg = rng.bit_generator
    if type(bg) is not np.random.PCG64:
        return None
    st = bg.state["state"]
    s, inc = int(st["state"]), int(st["inc"])
    return np.array([s >> 64, s & _LO64, inc >> 64, inc & _LO64], dtype=np.uint64)


def store_pcg64_words(rng: np.random.Generator, words: np.ndarray) -> None:
    """Write a stepped ``uint64[4]`` state back into the generator."""
    bg = rng.bit_generator
    full = dict(bg.state)
    hi, lo, inc_hi, inc_lo = (int(w) for w in words)
    full["state"] = {"state": (hi << 64) | lo, "inc": (inc_hi << 64) | inc_lo}
    bg.state = full
