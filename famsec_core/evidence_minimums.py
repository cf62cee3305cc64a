"""What a factor does with too little evidence: the rules :meth:`Factor.assess` applies
to every factor, whoever implements it.

- x_Q refuses a solver with fewer than :data:`MIN_SAMPLES` (2) episodes: its formula uses
  each solver's sample standard deviation, which one sample does not have (a surrogate's
  predicted summary, without samples, is not counted). The refusal is one
  :class:`~famsec_core.errors.EvidenceError` line (``famsec`` exits with status 2).
- x_Q with a reward range that excludes every reward of a solver is reported with the
  :data:`RANGE_EXCLUDES_REWARDS` flag: ``f = |dmu| / r`` then compares means outside the
  range, and x_Q's value says nothing about capability.
- x_Q or x_O from samples without spread (:data:`MIN_SAMPLES` or more, all equal: a
  solver's rewards for x_Q, the outcomes for x_O) is reported with the :data:`NO_SPREAD`
  flag: their std is 0, so x_Q rests on the sigma floor put in its place rather than on
  the data, and a bootstrap of equal samples gives a zero-width interval, a certainty a
  few equal episodes cannot give.
- x_O from fewer than :data:`MIN_SAMPLES` episodes is reported (one sample has a defined
  value: the sign of its reward, as Aitken's reference values have it) with the
  ``too-little-evidence`` flag and without an interval (a bootstrap of one sample has zero
  width, claiming a certainty one episode cannot give).

Flags travel with the result: the report's table, its HTML page, its JSON and ``famsec
factor``'s line all show them.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import attrs

from .errors import EvidenceError
from .evidence import Evidence, OutcomeEvidence, SolverQualityEvidence
from .values import TOO_LITTLE_EVIDENCE, Flag, RewardDistribution, RewardRange

if TYPE_CHECKING:
    from .values import FactorResult

__all__ = ["MIN_SAMPLES", "RANGE_EXCLUDES_REWARDS", "NO_SPREAD", "no_spread",
           "refuse_too_little", "minimum_flags", "apply_minimums"]

#: The fewest samples a sampled distribution may have for x_Q (and for x_O's interval).
MIN_SAMPLES = 2
#: Flag code: x_Q's reward range contains none of a solver's rewards.
RANGE_EXCLUDES_REWARDS = "range-excludes-rewards"
#: Flag code: a factor's samples (at least :data:`MIN_SAMPLES`) are all equal.
NO_SPREAD = "no-spread"


def _where(d: RewardDistribution) -> str:
    source = d.provenance.get("file") if d.provenance else None
    return f" (from {source})" if isinstance(source, str) else ""


def _solvers(ev: SolverQualityEvidence) -> tuple[tuple[str, RewardDistribution], ...]:
    return (("trusted solver", ev.trusted), ("candidate", ev.candidate))


def refuse_too_little(evidence: Evidence) -> None:
    """EvidenceError if ``evidence`` is below a refusing minimum (x_Q: a sampled
    distribution with fewer than :data:`MIN_SAMPLES` samples)."""
    if isinstance(evidence, SolverQualityEvidence):
        for who, d in _solvers(evidence):
            if d.samples is not None and d.n < MIN_SAMPLES:
                raise EvidenceError(
                    f"x_Q needs at least {MIN_SAMPLES} episodes of the {who}, which has "
                    f"{d.n}{_where(d)}: a sample standard deviation needs two or more; "
                    "simulate more episodes")


def _excluded(d: RewardDistribution, rr: RewardRange) -> bool:
    if d.samples is None or d.n == 0:
        return False
    return not bool(((d.samples >= rr.low) & (d.samples <= rr.high)).any())


def no_spread(d: RewardDistribution) -> bool:
    """True when ``d`` has :data:`MIN_SAMPLES` or more samples, all equal (the
    :data:`NO_SPREAD` rule)."""
    return d.samples is not None and d.n >= MIN_SAMPLES and bool(
        d.samples.min() == d.samples.max())


def _no_spread_flag(what: str, d: RewardDistribution, consequence: str) -> Flag:
    assert d.samples is not None
    return Flag(NO_SPREAD, (
        f"the {d.n} {what}{_where(d)} are all {float(d.samples[0]):g}: with no spread "
        f"(std 0) {consequence}; simulate more episodes or check the rewards"))


def minimum_flags(evidence: Evidence) -> tuple[Flag, ...]:
    """The flags of evidence that is thin but still reported."""
    flags: list[Flag] = []
    if isinstance(evidence, SolverQualityEvidence):
        rr = evidence.reward_range
        for who, d in _solvers(evidence):
            if _excluded(d, rr):
                assert d.samples is not None
                flags.append(Flag(RANGE_EXCLUDES_REWARDS, (
                    f"the reward range [{rr.low:g}, {rr.high:g}] ({rr.source}) excludes every "
                    f"{who} reward ([{float(d.samples.min()):g}, {float(d.samples.max()):g}]"
                    f"{_where(d)}): x_Q says nothing about capability; give a range that "
                    "covers the rewards")))
        for who, d in _solvers(evidence):
            if no_spread(d):
                flags.append(_no_spread_flag(
                    f"{who} rewards", d, "x_Q rests on the sigma floor put in place of "
                    "their std, not on the data, and resampling them adds no width to its "
                    "interval (zero width when both solvers' rewards are constant)"))
    if isinstance(evidence, OutcomeEvidence):
        d = evidence.outcomes
        if d.n < MIN_SAMPLES:
            flags.append(Flag(TOO_LITTLE_EVIDENCE, (
                f"x_O from {d.n} episode{_where(d)}: the value describes that episode alone, "
                f"and there is no interval (it needs {MIN_SAMPLES} or more)")))
        elif no_spread(d):
            flags.append(_no_spread_flag(
                "outcome samples", d, "x_O describes that one value alone, and its "
                "bootstrap interval has zero width, a certainty a few equal episodes cannot "
                "give"))
    return tuple(flags)


def apply_minimums(evidence: Evidence, result: FactorResult) -> FactorResult:
    """``result`` with :func:`minimum_flags` added; without its interval when the
    evidence is too little for one."""
    flags = minimum_flags(evidence)
    if not flags:
        return result
    known = {(f.code, f.message) for f in result.flags}
    added = tuple(f for f in flags if (f.code, f.message) not in known)
    thin = any(f.code == TOO_LITTLE_EVIDENCE for f in flags)
    return attrs.evolve(result, flags=result.flags + added,
                        interval=None if thin else result.interval)
