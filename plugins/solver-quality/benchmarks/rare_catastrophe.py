"""How a rare catastrophe drives the spread, and so x_Q: the worked example of
docs/solver-quality.md. Prints readable lines and JSON.

Both solvers exit after 3, 4 or 5 moves (reward 2000 - 100 per move: 1700, 1600, 1500, in
proportions 1:2:1). The candidate is caught in a fraction p of its 400 episodes instead
(reward -2000 - 100 x 4 moves = -2400). No randomness: the samples are built exactly.

    .venv/bin/python plugins/solver-quality/benchmarks/rare_catastrophe.py
"""

from __future__ import annotations

import json

import numpy as np
from famsec_solver_quality.empirical import EmpiricalSolverQualityFactor
from famsec_solver_quality.solver_quality import SolverQualityFactor

from famsec_core import RewardDistribution, RewardRange, SolverQualityEvidence

N = 400
EXITS = (1700.0, 1600.0, 1600.0, 1500.0)  # 3, 4, 4, 5 moves
CAUGHT = -2400.0


def episodes(caught: int) -> np.ndarray:
    """``N`` episodes, ``caught`` of them caught, the rest exits in the 1:2:1 pattern."""
    exits = np.resize(np.array(EXITS), N - caught)
    return np.concatenate([exits, np.full(caught, CAUGHT)])


def main() -> None:
    trusted = RewardDistribution.from_samples(episodes(0))
    gauss, emp = SolverQualityFactor(resamples=0), EmpiricalSolverQualityFactor(resamples=0)
    rows = []
    for p in (0.0025, 0.01, 0.02, 0.05, 0.10, 0.20):
        cand = RewardDistribution.from_samples(episodes(round(p * N)))
        ev = SolverQualityEvidence(cand, trusted, RewardRange(CAUGHT, max(EXITS)))
        g, e = gauss.assess(ev), emp.assess(ev)
        rows.append({"p_caught": p, "caught": round(p * N), "mu_t": trusted.mean,
                     "s_t": trusted.std, "mu_c": cand.mean, "s_c": cand.std,
                     "r": ev.reward_range.width, "H2_gaussian": g.inputs["H2"],
                     "H2_empirical": e.inputs["H2"], "x_Q_gaussian": g.value,
                     "x_Q_empirical": e.value, "label_gaussian": g.label,
                     "label_empirical": e.label, "non_gaussian_flag": g.has_flag("non-gaussian")})
    for r in rows:
        print(f"p = {r['p_caught']:.4f} ({r['caught']:3d} of {N}): mu_c = {r['mu_c']:7.1f}, "
              f"s_c = {r['s_c']:6.1f}; H2 {r['H2_gaussian']:.4f} (Gaussian) "
              f"{r['H2_empirical']:.4f} (empirical); x_Q {r['x_Q_gaussian']:.3f} vs "
              f"{r['x_Q_empirical']:.3f}; flag: {r['non_gaussian_flag']}")
    print(f"trusted: mu_t = {trusted.mean:.1f}, s_t = {trusted.std:.2f}; "
          f"r = {rows[0]['r']:g}")
    print(json.dumps(rows))


if __name__ == "__main__":
    main()
