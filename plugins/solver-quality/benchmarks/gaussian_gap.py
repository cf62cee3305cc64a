"""How far apart the Gaussian and the empirical x_Q come for Gaussian rewards: the largest
gap over random draws (the non-Gaussian flag's threshold is 0.1). Prints the worst draws
as they are found and the largest gap.

Each draw: trusted N(0, 1), candidate N(shift, sd^2) with shift uniform in [-3, 3] and
log sd uniform in [log 1/3, log 3], 100 to 1,000 episodes each, r spanning both samples.

    .venv/bin/python plugins/solver-quality/benchmarks/gaussian_gap.py [--draws 3000]
"""

from __future__ import annotations

import argparse

import numpy as np

import famsec_core as fc
from famsec_core import RewardDistribution, RewardRange, SolverQualityEvidence


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--draws", type=int, default=3000)
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args()
    factor = fc.create("factor", "x_Q", resamples=0)
    rng = np.random.default_rng(args.seed)
    worst = 0.0
    for draw in range(args.draws):
        n_t, n_c = (int(v) for v in rng.integers(100, 1001, size=2))
        shift = rng.uniform(-3, 3)
        sd = np.exp(rng.uniform(np.log(1 / 3), np.log(3)))
        t = RewardDistribution.from_samples(rng.normal(0, 1, n_t))
        c = RewardDistribution.from_samples(rng.normal(shift, sd, n_c))
        result = factor.assess(SolverQualityEvidence(c, t, RewardRange.spanning(t, c)))
        gap = result.inputs["non_gaussian"]["difference"]
        if gap > worst:
            worst = gap
            print(f"draw {draw}: n_t {n_t}, n_c {n_c}, shift {shift:.3f}, sd {sd:.3f}: "
                  f"gap {gap:.4f}")
    print(f"largest gap over {args.draws} draws: {worst:.4f}")


if __name__ == "__main__":
    main()
