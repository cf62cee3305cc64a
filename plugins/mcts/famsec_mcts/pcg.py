"""PCG64 stepped in registers inside compiled code, equal to ``Generator.random()``.

The search kernels draw in their innermost loops, so the 128-bit LCG state lives in two
local ``uint64`` values threaded through the calls: ``(hi, lo, u) = next_double(hi, lo,
inc_hi, inc_lo)``. This is :func:`famsec_core.pcg64_numba.advance` (one implementation of
the stream for the whole project), under the name the kernels use.

State words: ``(state_hi, state_lo, inc_hi, inc_lo)``, the layout of
:func:`famsec_core.seeding.pcg64_states`.
"""

from __future__ import annotations

from famsec_core.pcg64_numba import advance as next_double
from famsec_core.pcg64_numba import mul128

__all__ = ["mul128", "next_double"]
