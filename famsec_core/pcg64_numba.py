"""numba kernels that step PCG64 states from :mod:`famsec_core.seeding` inside compiled code.

Import this module only from compiled code paths (it imports numba, which famsec_core
itself does not require). Two forms of the same stream, both equal to what
``numpy.random.Generator.random()`` returns for the generator the state came from, bit
for bit:

- :func:`next_double_in_place` steps a state held in a ``uint64[4]`` array (one stream of
  one episode, e.g. a row of ``stream_states(seeds)[:, k]``) in place::

      states = stream_states(seeds)             # (episodes, streams, 4)
      u = next_double_in_place(states[i, 0])    # episode i's environment stream:
      # == episode_streams(seeds[i]).environment.random()

- :func:`next_double_from_words` threads the state through local values, ``(hi, lo, u) =
  next_double_from_words(hi, lo, inc_hi, inc_lo)``, for innermost loops (MCTS search)
  that keep it in registers.

State words: ``(state_hi, state_lo, inc_hi, inc_lo)``: PCG64's 128-bit LCG state and
increment. The 64 x 64 -> 128-bit product is one LLVM ``mul i128`` (:func:`mul128`).
A compiled episode runner that draws each stream this way matches the engine's Python
path draw for draw, without building numpy Generators per episode (about 30 us each,
plus about 20 us to pass one into a jitted function).
"""

from __future__ import annotations

import numba
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["mul128", "next_double_from_words", "next_uint64", "next_double_in_place"]

_M_HI = np.uint64(0x2360ED051FC65DA4)
_M_LO = np.uint64(0x4385DF649FCCF645)
_ONE = np.uint64(1)
_ZERO = np.uint64(0)
_S11 = np.uint64(11)
_S58 = np.uint64(58)
_S64 = np.uint64(64)
_M63 = np.uint64(63)
_TO_DOUBLE = 1.0 / 9007199254740992.0


@intrinsic
def mul128(typingctx, a, b):  # type: ignore[no-untyped-def]
    """``(hi, lo)`` words of the 128-bit product of two ``uint64``."""
    sig = types.UniTuple(types.uint64, 2)(types.uint64, types.uint64)

    def codegen(context, builder, signature, args):  # type: ignore[no-untyped-def]
        i128 = ir.IntType(128)
        prod = builder.mul(builder.zext(args[0], i128), builder.zext(args[1], i128))
        lo = builder.trunc(prod, ir.IntType(64))
        hi = builder.trunc(builder.lshr(prod, ir.Constant(i128, 64)), ir.IntType(64))
        return context.make_tuple(builder, signature.return_type, (hi, lo))

    return sig, codegen


@numba.njit(cache=True, inline="always")
def _step(hi, lo, inc_hi, inc_lo):  # type: ignore[no-untyped-def]
    """One LCG step and the XSL-RR output: ``(new_hi, new_lo, 64-bit word)``."""
    p_hi, p_lo = mul128(lo, _M_LO)
    p_hi = p_hi + hi * _M_LO + lo * _M_HI
    out_lo = p_lo + inc_lo
    carry = _ONE if out_lo < p_lo else _ZERO
    out_hi = p_hi + inc_hi + carry
    x = out_hi ^ out_lo
    rot = out_hi >> _S58
    return out_hi, out_lo, (x >> rot) | (x << ((_S64 - rot) & _M63))


@numba.njit(cache=True, inline="always")
def next_double_from_words(hi, lo, inc_hi, inc_lo):  # type: ignore[no-untyped-def]
    """The next uniform in [0, 1) of the state held in words: ``(new_hi, new_lo, u)``."""
    out_hi, out_lo, word = _step(hi, lo, inc_hi, inc_lo)
    return out_hi, out_lo, np.float64(word >> _S11) * _TO_DOUBLE


@numba.njit(cache=True)
def next_uint64(state: np.ndarray) -> np.uint64:
    """Advance ``state`` (uint64[4]) one step and return PCG64's 64-bit XSL-RR output."""
    hi, lo, word = _step(state[0], state[1], state[2], state[3])
    state[0] = hi
    state[1] = lo
    return word


@numba.njit(cache=True)
def next_double_in_place(state: np.ndarray) -> float:
    """A uniform double in [0, 1), the next ``Generator.random()`` of the stream held in
    ``state`` (uint64[4]), which is stepped in place."""
    return np.float64(next_uint64(state) >> _S11) * _TO_DOUBLE
