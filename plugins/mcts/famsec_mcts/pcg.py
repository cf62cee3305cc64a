"""PCG64 stepped in registers inside compiled code, equal to ``Generator.random()``.

:mod:`famsec_core.pcg64_numba` steps a state held in a ``uint64[4]`` array through a
32-bit-limb multiply. The search kernels draw in their innermost loops, so here the
128-bit LCG state lives in two local ``uint64`` values threaded through the calls, and
the 64 x 64 -> 128-bit product is one LLVM ``mul i128`` (:func:`mul128`). The stream is
the same: :func:`next_double` returns what numpy's ``PCG64`` generator returns from
``random()`` (``(next_uint64 >> 11) * 2**-53``, XSL-RR output), bit for bit.

State words: ``(state_hi, state_lo, inc_hi, inc_lo)``, the layout of
:func:`famsec_core.seeding.pcg64_states`.
"""

from __future__ import annotations

import numba as nb
import numpy as np
from llvmlite import ir
from numba import types
from numba.extending import intrinsic

__all__ = ["mul128", "next_double"]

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


@nb.njit(cache=True, inline="always")
def next_double(hi, lo, inc_hi, inc_lo):  # type: ignore[no-untyped-def]
    """Advance the state one step: ``(new_hi, new_lo, uniform in [0, 1))``."""
    p_hi, p_lo = mul128(lo, _M_LO)
    p_hi = p_hi + hi * _M_LO + lo * _M_HI
    out_lo = p_lo + inc_lo
    carry = _ONE if out_lo < p_lo else _ZERO
    out_hi = p_hi + inc_hi + carry
    x = out_hi ^ out_lo
    rot = out_hi >> _S58
    word = (x >> rot) | (x << ((_S64 - rot) & _M63))
    return out_hi, out_lo, np.float64(word >> _S11) * _TO_DOUBLE
