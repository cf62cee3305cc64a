"""numba kernels that step PCG64 states from :mod:`famsec_core.seeding` inside compiled code.

Import this module only from compiled code paths (it imports numba, which famsec_core
itself does not require). A state is one row of ``EpisodeSeeds.pcg64_states()`` (four
``uint64`` words, stepped in place); :func:`next_double` returns exactly what
``numpy.random.Generator.random()`` returns for the generator that state came from::

    states = seeds.pcg64_states()          # one row per episode
    u = next_double(states[i])             # == default_rng(seeds[i]).random()

A compiled episode runner that draws each environment step's uniform this way matches
the engine's Python path draw for draw, without building a numpy Generator per episode
(about 30 us each, plus about 20 us to pass one into a jitted function).
"""

from __future__ import annotations

import numba
import numpy as np

__all__ = ["next_uint64", "next_double"]

_M_HI = np.uint64(0x2360ED051FC65DA4)
_M_LO = np.uint64(0x4385DF649FCCF645)
_LOW32 = np.uint64(0xFFFFFFFF)
_S32 = np.uint64(32)
_ONE = np.uint64(1)
_ZERO = np.uint64(0)
_S58 = np.uint64(58)
_S11 = np.uint64(11)
_S64 = np.uint64(64)
_M63 = np.uint64(63)
_TO_DOUBLE = 1.0 / 9007199254740992.0


@numba.njit(cache=True, inline="always")
def _mulhi64(a: np.uint64, b: np.uint64) -> np.uint64:
    a_lo, a_hi = a & _LOW32, a >> _S32
    b_lo, b_hi = b & _LOW32, b >> _S32
    p0, p1, p2, p3 = a_lo * b_lo, a_lo * b_hi, a_hi * b_lo, a_hi * b_hi
    mid = (p0 >> _S32) + (p1 & _LOW32) + (p2 & _LOW32)
    return p3 + (p1 >> _S32) + (p2 >> _S32) + (mid >> _S32)


@numba.njit(cache=True)
def next_uint64(state: np.ndarray) -> np.uint64:
    """Advance ``state`` (uint64[4]) one step and return PCG64's 64-bit XSL-RR output."""
    hi, lo = state[0], state[1]
    new_lo = lo * _M_LO
    new_hi = _mulhi64(lo, _M_LO) + hi * _M_LO + lo * _M_HI
    out_lo = new_lo + state[3]
    carry = _ONE if out_lo < new_lo else _ZERO
    out_hi = new_hi + state[2] + carry
    state[0] = out_hi
    state[1] = out_lo
    x = out_hi ^ out_lo
    rot = out_hi >> _S58
    return (x >> rot) | (x << ((_S64 - rot) & _M63))


@numba.njit(cache=True)
def next_double(state: np.ndarray) -> float:
    """A uniform double in [0, 1): the next ``Generator.random()`` of this stream."""
    return np.float64(next_uint64(state) >> _S11) * _TO_DOUBLE
