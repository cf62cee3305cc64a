"""The non-Gaussian flag: x_Q's Gaussian and empirical forms disagree.

The paper's x_Q summarises each reward distribution by its mean and std, as if both were
Gaussian. When both solvers' samples are at hand, the x_Q factors here also compute the
other form (the Gaussian one's H2 next to the empirical one's, or the other way round) and
flag the result, code ``non-gaussian``, when the two x_Q values differ by more than
``non_gaussian_gap`` (0.1 by default): the reward distributions are far enough from
Gaussian that the choice of form changes the answer. The flag's message shows both values.
"""

from __future__ import annotations

from typing import Any

from famsec_core import Flag, Param

__all__ = ["NON_GAUSSIAN", "NON_GAUSSIAN_GAP", "NON_GAUSSIAN_PARAMS", "non_gaussian_check"]

#: Flag code: the Gaussian and the empirical x_Q differ by more than the gap.
NON_GAUSSIAN = "non-gaussian"
#: The default gap between the two forms' x_Q above which the flag is raised.
NON_GAUSSIAN_GAP = 0.1

NON_GAUSSIAN_PARAMS = (
    Param("non_gaussian_gap", float, NON_GAUSSIAN_GAP,
          "flag 'non-gaussian' when the Gaussian and the empirical x_Q differ by more than "
          "this (both solvers' samples needed)", low=0, high=2),
)


def non_gaussian_check(x_q_gaussian: float, x_q_empirical: float, gap: float
                       ) -> tuple[dict[str, Any], tuple[Flag, ...]]:
    """The drill-down entry comparing the two forms, and the flag when they differ by more
    than ``gap``."""
    diff = abs(float(x_q_gaussian) - float(x_q_empirical))
    flagged = diff > gap
    inputs = {"x_Q_gaussian": float(x_q_gaussian), "x_Q_empirical": float(x_q_empirical),
              "difference": diff, "gap": float(gap), "flagged": flagged}
    if not flagged:
        return inputs, ()
    return inputs, (Flag(NON_GAUSSIAN,
                         f"the rewards are not Gaussian enough for x_Q's Gaussian form: it "
                         f"gives {x_q_gaussian:.3f}, the empirical form "
                         f"{x_q_empirical:.3f} (they differ by {diff:.3f} > {gap:g})"),)
