"""What an assessment costs besides its simulations, and what `famsec run --check` costs.

    .venv/bin/python benchmarks/assessment_overhead.py [--repeats 3]

Runs examples/assessments/mcts-vs-value-iteration.toml (four MCTS candidates, value
iteration trusted, 250 episodes each, x_Q with 1000 bootstrap resamples) and times each
phase: reading the file, planning (building and checking every component), the engine's
simulations, the factors (with their bootstraps), and the report (table, JSON, HTML).
Then times `famsec run --check` in a fresh process on every shipped assessment file
(median of --repeats). Prints one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE = ROOT / "examples" / "assessments" / "mcts-vs-value-iteration.toml"


def _phases() -> dict[str, float]:
    import famsec_core.engine as engine
    from famsec_core.assessment import load
    from famsec_core.assessment.plan import build_plan
    from famsec_core.assessment.run import run_assessment
    from famsec_core.reports import assessment_page

    spent = {"simulate": 0.0, "factors": 0.0}
    real_simulate = engine.simulate

    def timed_simulate(*args: Any, **kwargs: Any) -> Any:
        t = time.perf_counter()
        try:
            return real_simulate(*args, **kwargs)
        finally:
            spent["simulate"] += time.perf_counter() - t

    engine.simulate = timed_simulate  # type: ignore[assignment]
    t0 = time.perf_counter()
    assessment = load(EXAMPLE)
    t1 = time.perf_counter()
    plan = build_plan(assessment, source=str(EXAMPLE))
    t2 = time.perf_counter()
    for factor in plan.factors.values():
        real_assess = factor.assess

        def timed(evidence: Any, real: Any = real_assess) -> Any:
            t = time.perf_counter()
            try:
                return real(evidence)
            finally:
                spent["factors"] += time.perf_counter() - t

        object.__setattr__(factor, "assess", timed)
    with tempfile.TemporaryDirectory() as store:
        result = run_assessment(plan, store=store, progress=False)
    t3 = time.perf_counter()
    result.table()
    result.dumps()
    assessment_page(result)
    t4 = time.perf_counter()
    engine.simulate = real_simulate  # type: ignore[assignment]
    other = (t3 - t2) - spent["simulate"] - spent["factors"]
    return {"read_s": t1 - t0, "plan_s": t2 - t1, "simulate_s": spent["simulate"],
            "factors_s": spent["factors"], "run_other_s": other, "report_s": t4 - t3,
            "outside_simulations_s": (t4 - t0) - spent["simulate"]}


def _check_times(repeats: int) -> dict[str, float]:
    files = [EXAMPLE, ROOT / "examples" / "assessments" / "five-factors.toml",
             *sorted((ROOT / "plugins" / "paper" / "famsec_paper" / "assessments").glob("*.toml"))]
    famsec = Path(sys.executable).with_name("famsec")
    out = {}
    for f in files:
        times = []
        for _ in range(repeats):
            t = time.perf_counter()
            subprocess.run([str(famsec), "run", str(f), "--check"], check=True,
                           capture_output=True, env={**os.environ})
            times.append(time.perf_counter() - t)
        out[str(f.relative_to(ROOT))] = statistics.median(times)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    print(json.dumps({"benchmark": "assessment overhead", "load": os.getloadavg()[0],
                      "phases": _phases(), "check_s": _check_times(args.repeats)}, indent=1))


if __name__ == "__main__":
    main()
