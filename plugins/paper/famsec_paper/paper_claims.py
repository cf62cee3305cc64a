"""What the paper reports for each experiment (its section 5), as judgeable claims."""

from __future__ import annotations

from famsec_core.values import FactorResult

from .claims import BANDS, Band, Check, ClaimVerdict, judge

__all__ = ["claims_for", "PAPER", "BY_CONSTRUCTION", "EXPECTED"]

PAPER = "paper"
#: x_Q of the trusted solver against its own samples is 1 whatever the data: a sanity check.
BY_CONSTRUCTION = "by construction (sanity check)"
EXPECTED = "expected (not in the paper)"


def _depths(lo: int, hi: int) -> list[str]:
    return [f"depth {d}" for d in range(lo, hi + 1)]


def claims_for(key: str, results: dict[str, FactorResult]) -> list[ClaimVerdict]:
    """The paper's claims for experiment ``key``, judged against x_Q ``results``.

    ``results`` maps setting labels (``"depth 3"``; ``"depth 3 @ p_trans = 0.25"`` for
    the surrogate experiments) to that setting's x_Q result.
    """
    b = BANDS
    if key == "1":
        return [
            judge("x_Q(S*, S*) = 1 for the trusted depth 9",
                  [Check("depth 9", None, target=1.0)], results, source=BY_CONSTRUCTION),
            judge("depths 6-10 are about as capable as the trusted solver",
                  [Check(s, b["about"]) for s in _depths(6, 10)], results),
            judge("depths 1-3 are much less capable",
                  [Check(s, b["much less"]) for s in _depths(1, 3)], results),
        ]
    if key == "2":
        others = [s for s in results if s not in ("depth 22", "depth 25", "depth 28")]
        return [
            judge("x_Q(S*, S*) = 1 for the trusted depth 25",
                  [Check("depth 25", None, target=1.0)], results, source=BY_CONSTRUCTION),
            judge("depths 22 and 28 are about as capable as depth 25",
                  [Check(s, b["about"]) for s in ("depth 22", "depth 28")],
                  results),
            judge("no other depth is about as capable as depth 25",
                  [Check(s, b["about"], outside=True) for s in others], results),
            judge("depth 1 has x_Q = 0.83", [Check("depth 1", None, target=0.83)], results,
                  why="the paper's explanation: depths 4-19 have enough foresight to "
                  "hesitate and accumulate step costs"),
            judge("depths 7 and 10 are very incapable against depth 25",
                  [Check(s, b["much less"]) for s in ("depth 7", "depth 10")],
                  results),
        ]
    if key == "3":
        return [
            judge("depth 3 is slightly more capable than depth 8 at p_trans = 0.25",
                  [Check("depth 3 @ p_trans = 0.25", b["slightly more"])], results),
            judge("depth 3 is slightly less capable at p_trans = 0.75",
                  [Check("depth 3 @ p_trans = 0.75", b["slightly less"])], results),
            judge("depth 1 is moderately less capable at p_trans = 0.25",
                  [Check("depth 1 @ p_trans = 0.25", b["moderately less"])], results),
            judge("depth 1 is much less capable at p_trans = 0.75",
                  [Check("depth 1 @ p_trans = 0.75", b["much less"])], results),
        ]
    if key == "4":
        return [
            judge("depth 3 is slightly less capable than depth 8 at A",
                  [Check("depth 3 @ A", b["slightly less"])], results),
            judge("depth 3 is about as capable at B", [Check("depth 3 @ B", b["about"])],
                  results),
            judge("depth 1 is slightly more capable at A",
                  [Check("depth 1 @ A", b["slightly more"])], results),
            judge("depth 1 is moderately less capable at B",
                  [Check("depth 1 @ B", b["moderately less"])], results),
        ]
    if key == "classes":
        return [
            judge("x_Q(value iteration, value iteration) = 1",
                  [Check("value iteration", None, target=1.0)], results,
                  source=BY_CONSTRUCTION),
            judge("deep MCTS (depth 15 and 30) is about as capable as value iteration",
                  [Check(s, b["about"]) for s in ("depth 15", "depth 30")],
                  results, source=EXPECTED,
                  why="value iteration is optimal for the discounted return, so deep search "
                  "should approach it; x_Q compares undiscounted rewards, so a slightly "
                  "higher x_Q is possible"),
            judge("depth 1 is less capable than value iteration",
                  [Check("depth 1", Band("less capable", 0.0, 0.95))], results,
                  source=EXPECTED),
        ]
    raise KeyError(key)
