"""Time each installed x_Q and x_O factor's assess() (point value plus a 1000-resample
bootstrap interval).

Prints one JSON object and one readable line per case. Median of ``--repeats`` runs.

    .venv/bin/python benchmarks/bench_factors.py [--repeats 7]
"""

from __future__ import annotations

import argparse
import json
import statistics
import time

import numpy as np

import famsec_core as fc
from famsec_core import OutcomeEvidence, RewardDistribution, RewardRange, SolverQualityEvidence


def evidence(n: int, kind: str):
    rng = np.random.default_rng(0)
    exits = rng.random(n) < 0.8
    t = np.where(exits, 1400.0, -2000.0) - 200.0 * rng.poisson(1.5, n)
    c = np.where(rng.random(n) < 0.7, 1000.0, -2000.0) - 200.0 * rng.poisson(3.0, n)
    T, C = RewardDistribution.from_samples(t), RewardDistribution.from_samples(c)
    if kind == "x_Q":
        return SolverQualityEvidence(C, T, RewardRange.spanning(T, C))
    return OutcomeEvidence(C)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--sizes", type=int, nargs="+", default=[250, 10_000])
    args = ap.parse_args()
    reg = fc.get_registry()
    factors = [e.component for kind in ("x_Q", "x_O") for e in reg.factors_of(kind)]
    results = []
    for n in args.sizes:
        for cls in factors:
            ev = evidence(n, cls.factor_kind)
            for resamples in (0, 1000):
                factor = cls(resamples=resamples)
                factor.assess(ev)                                  # warm up
                times = []
                for _ in range(args.repeats):
                    t0 = time.perf_counter()
                    factor.assess(ev)
                    times.append(time.perf_counter() - t0)
                med = statistics.median(times)
                results.append({"factor": cls.name, "episodes": n, "resamples": resamples,
                                "median_ms": round(1e3 * med, 3), "repeats": args.repeats})
                print(f"{cls.name:26s} n={n:6d} resamples={resamples:5d}  "
                      f"{1e3 * med:9.2f} ms (median of {args.repeats})")
    print(json.dumps({"benchmark": "x_Q and x_O assess", "results": results}))


if __name__ == "__main__":
    main()
