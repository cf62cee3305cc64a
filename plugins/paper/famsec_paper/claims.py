"""The paper's claims (its section 5) and how our results are judged against them.

A claim names settings and the x_Q band the paper puts them in (the x_Q verbal
scale). Each is judged with the factor's interval, not only its point value:

- ``agrees``: our point value lies in the paper's band;
- ``within noise``: it does not, but our interval reaches into the band, so the data
  cannot tell the two apart;
- ``disagrees``: our whole interval lies outside the band.

A claim over several settings takes the worst verdict of its parts. A setting the preset
did not simulate is listed as such; a claim none of whose settings was simulated is
``not tested``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import attrs

from famsec_core.values import FactorResult

__all__ = ["BANDS", "Band", "Check", "ClaimVerdict", "judge", "VERDICT_ORDER"]

VERDICT_ORDER = ("agrees", "within noise", "disagrees", "not tested")


@attrs.frozen
class Band:
    """An interval of x_Q values with the words the paper uses for it."""

    words: str
    low: float
    high: float

    def contains(self, x: float) -> bool:
        return self.low <= x <= self.high

    def overlaps(self, lo: float, hi: float) -> bool:
        return lo <= self.high and hi >= self.low

    def text(self) -> str:
        return f"{self.words} ({self.low:g} <= x_Q <= {self.high:g})"


#: The x_Q verbal scale (solver-quality page) as bands (closed at both ends, for judging).
BANDS = {
    "much less": Band("much less capable", 0.0, 0.25),
    "moderately less": Band("moderately less capable", 0.25, 0.6),
    "slightly less": Band("slightly less capable", 0.6, 0.95),
    "about": Band("about as capable", 0.95, 1.05),
    "slightly more": Band("slightly more capable", 1.05, 1.4),
    "moderately more": Band("moderately more capable", 1.4, 1.75),
    "much more": Band("much more capable", 1.75, 2.0),
}


def range_for_band(result: FactorResult, band: Band) -> str:
    """What reward range ``r`` would put this x_Q in ``band``, in words.

    q = sgn(dmu) (|dmu| / r)^alpha sqrt(H2) is proportional to r^(-alpha), so from the
    factor's drill-down the r that moves x_Q to the band's nearest edge is
    r (q / q*)^(1 / alpha).
    """
    inputs, params = result.inputs, result.params
    try:
        q, width = float(inputs["q"]), float(inputs["reward_range"]["width"])
        alpha, L, k = float(params["alpha"]), float(params["L"]), float(params["k"])
    except (KeyError, TypeError, ValueError):
        return ""
    x = result.value
    target = band.high if x > band.high else band.low
    target = min(max(target, 1e-9), L - 1e-9)
    q_star = -math.log(L / target - 1.0) / k
    if q == 0:
        return "; no reward range gives that band (the means are equal)"
    if q_star == 0 or (q > 0) != (q_star > 0):
        return "; no reward range gives that band (the means differ the other way)"
    needed = width * (q / q_star) ** (1.0 / alpha)
    return (f"; x_Q would reach the claimed band only with r of about {needed:.3g} "
            f"(ours: {width:.3g})")


@attrs.frozen
class Check:
    """One setting's x_Q against a band (``outside`` inverts it), or a value."""

    setting: str
    band: Band | None
    target: float | None = None
    outside: bool = False

    def verdict(self, result: FactorResult) -> tuple[str, str]:
        x = result.value
        lo, hi = (result.interval.low, result.interval.high) if result.interval else (x, x)
        ours = f"{self.setting}: x_Q = {x:.3f} [{lo:.3f}, {hi:.3f}] ({result.label})"
        if self.target is not None:
            tol = 0.05
            if abs(x - self.target) <= tol:
                return "agrees", ours + f", paper {self.target:g}"
            if lo <= self.target <= hi:
                return "within noise", ours + f", paper {self.target:g}"
            return "disagrees", ours + f", paper {self.target:g}"
        assert self.band is not None
        if self.outside:
            if not self.band.contains(x):
                return "agrees", ours
            if lo < self.band.low or hi > self.band.high:
                return "within noise", ours
            return "disagrees", ours
        if self.band.contains(x):
            return "agrees", ours
        needs = range_for_band(result, self.band)
        if self.band.overlaps(lo, hi):
            return "within noise", ours + needs
        return "disagrees", ours + needs


@attrs.frozen
class ClaimVerdict:
    """A claim, its verdict and the evidence lines behind it."""

    claim: str
    verdict: str
    details: tuple[str, ...]
    source: str = "paper"
    why: str = ""


def judge(claim: str, checks: Sequence[Check], results: dict[str, FactorResult],
          *, source: str = "paper", why: str = "") -> ClaimVerdict:
    """Judge ``claim`` by its checks against ``results`` (setting label -> x_Q result)."""
    verdicts, details = [], []
    for check in checks:
        if check.setting not in results:
            details.append(f"{check.setting}: not simulated in this preset")
            continue
        v, text = check.verdict(results[check.setting])
        verdicts.append(v)
        details.append(f"{text} -> {v}")
    worst = max(verdicts, key=VERDICT_ORDER.index) if verdicts else "not tested"
    return ClaimVerdict(claim, worst, tuple(details), source, why)
