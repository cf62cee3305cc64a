"""When does the empirical H2 differ from the Gaussian form? Prints JSON and readable lines.

1. Finite-sample bias: both samples drawn from ONE distribution (Gaussian, or bimodal
   exit/caught), n episodes each; mean H2 over 200 draws (the true H2 is 0).
2. Gaussian samples with a known H2: the empirical estimate against the closed form.
3. The worked example of docs/solver-quality.md (plugins/solver-quality/examples/*.csv):
   H2 and x_Q for several bin counts against the Gaussian form, and the H2 of Gaussian
   KDEs (Silverman and Scott bandwidths), the alternative we did not choose.
4. Two bimodal distributions that differ only in the exit probability (50% vs 60%, fixed
   modes): the forms agree.

    .venv/bin/python plugins/solver-quality/benchmarks/empirical_h2_study.py
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from famsec_solver_quality.empirical import EmpiricalSolverQualityFactor, hellinger2_empirical
from famsec_solver_quality.solver_quality import SolverQualityFactor, hellinger2_gaussian
from scipy.stats import gaussian_kde

from famsec_core import RewardDistribution, RewardRange, SolverQualityEvidence

EXAMPLES = Path(__file__).resolve().parents[1] / "examples"


def bimodal(rng: np.random.Generator, n: int) -> np.ndarray:
    exits = rng.random(n) < 0.8
    return np.where(exits, 1400.0, -2000.0) - 200.0 * rng.poisson(1.5, n)


def main() -> None:
    out: dict = {"bias": [], "gaussian": [], "example": []}
    rng = np.random.default_rng(1)
    for n in (50, 250, 1000, 5000):
        for shape in ("gaussian", "bimodal"):
            h = []
            for _ in range(200):
                draw = ((lambda n=n: rng.normal(0, 1, n)) if shape == "gaussian" else (
                    lambda n=n: bimodal(rng, n)))
                a, b = draw(), draw()
                lo, hi = float(min(a.min(), b.min())), float(max(a.max(), b.max()))
                h.append(hellinger2_empirical(a, b, lo, hi))
            out["bias"].append({"n": n, "shape": shape, "mean_H2": float(np.mean(h))})
            print(f"bias   n={n:5d} {shape:8s} mean empirical H2 of identical "
                  f"distributions = {np.mean(h):.4f}")
    for dmu, s2 in ((0.5, 1.0), (1.0, 2.0), (2.0, 1.0)):
        a, b = rng.normal(0, 1, 250), rng.normal(dmu, s2, 250)
        lo, hi = float(min(a.min(), b.min())), float(max(a.max(), b.max()))
        row = {"dmu": dmu, "s_c": s2, "H2_closed_form": float(hellinger2_gaussian(0, 1, dmu, s2)),
               "H2_empirical_n250": hellinger2_empirical(a, b, lo, hi)}
        out["gaussian"].append(row)
        print(f"gauss  N(0,1) vs N({dmu},{s2}^2): closed form {row['H2_closed_form']:.4f}, "
              f"empirical (n=250) {row['H2_empirical_n250']:.4f}")
    t = RewardDistribution.from_samples(np.loadtxt(EXAMPLES / "trusted.csv", skiprows=1))
    c = RewardDistribution.from_samples(np.loadtxt(EXAMPLES / "candidate.csv", skiprows=1))
    ev = SolverQualityEvidence(c, t, RewardRange.spanning(t, c))
    g = SolverQualityFactor(resamples=0).assess(ev)
    out["example"].append({"form": "gaussian", "H2": g.inputs["H2"], "x_Q": g.value,
                           "label": g.label})
    print(f"example gaussian form        H2 {g.inputs['H2']:.4f}  x_Q {g.value:.4f}  {g.label}")
    for bins in (None, 6, 24, 48):
        e = EmpiricalSolverQualityFactor(resamples=0, bins=bins).assess(ev)
        nb = e.inputs["binning"]["bins"]
        out["example"].append({"form": "empirical", "bins": nb, "H2": e.inputs["H2"],
                               "x_Q": e.value, "label": e.label})
        print(f"example empirical bins={nb:3d}     H2 {e.inputs['H2']:.4f}  x_Q {e.value:.4f}  "
              f"{e.label}")
    grid = np.linspace(-6000.0, 4000.0, 20_001)
    for bw in ("silverman", "scott"):
        kt, kc = gaussian_kde(t.samples, bw), gaussian_kde(c.samples, bw)
        h2 = 1.0 - float(np.trapezoid(np.sqrt(kt(grid) * kc(grid)), grid))
        out["example"].append({"form": f"kde-{bw}", "H2": h2})
        print(f"example KDE {bw:9s} bandwidth {kt.factor * t.std:6.1f}  H2 {h2:.4f}")
    out["mixture_weight"] = []
    for n in (250, 100_000):
        a = np.where(rng.random(n) < 0.5, 1500.0, -1500.0) + rng.normal(0, 100, n)
        b = np.where(rng.random(n) < 0.6, 1500.0, -1500.0) + rng.normal(0, 100, n)
        ta, tb = RewardDistribution.from_samples(a), RewardDistribution.from_samples(b)
        e = EmpiricalSolverQualityFactor(resamples=0).assess(
            SolverQualityEvidence(tb, ta, RewardRange.spanning(ta, tb)))
        row = {"n": n, "H2_gaussian": e.inputs["H2_gaussian"], "H2_empirical": e.inputs["H2"]}
        out["mixture_weight"].append(row)
        print(f"weight 50% vs 60% exits, n={n:6d}: Gaussian H2 {row['H2_gaussian']:.4f}, "
              f"empirical H2 {row['H2_empirical']:.4f}")
    print(json.dumps(out))


if __name__ == "__main__":
    main()
