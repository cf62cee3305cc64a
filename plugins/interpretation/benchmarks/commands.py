"""x_I on example commands, the calibration quality, and the interpreter's speed.

    .venv/bin/python plugins/interpretation/benchmarks/commands.py

Prints a Markdown table to stderr and one JSON object to stdout.
"""

from __future__ import annotations

import json
import statistics
import sys
import time

from famsec_interpretation import ProfileSharpnessFactor, VipEscortProfileInterpreter
from famsec_interpretation.classifier import _CACHE

import famsec_core as fc

COMMANDS = [
    "aggressively pursue the exit", "get me out of here fast", "hurry",
    "escort the VIP", "normal escort please", "take the vip to the airport",
    "be very cautious", "take your time, no rush", "take the safest route",
    "get the vip out, agresively",
    "go", "drive", "quickly and safely", "go fast but be careful",
    "make me a sandwich", "what is the weather", "banana purple monkey",
    "take the safest route home and buy milk",
]


def main() -> int:
    train = []
    for _ in range(3):
        _CACHE.clear()
        t = time.perf_counter()
        interp = VipEscortProfileInterpreter()
        _ = interp.classifier  # trains on first use
        train.append(time.perf_counter() - t)
    factors = {m: ProfileSharpnessFactor(measure=m) for m in ("max-probability", "entropy",
                                                               "margin")}
    rows = []
    t = time.perf_counter()
    for c in COMMANDS:
        it = interp.interpret(c)
        r = {m: f.assess(fc.InterpretationEvidence(it)) for m, f in factors.items()}
        rows.append({"command": c, "known": it.known,
                     "probabilities": dict(zip(it.profiles, [round(p, 3) for p in
                                                             it.probabilities.tolist()])),
                     "x_i": round(r["max-probability"].value, 3),
                     "label": r["max-probability"].label,
                     "x_i_entropy": round(r["entropy"].value, 3),
                     "x_i_margin": round(r["margin"].value, 3)})
    per_command = (time.perf_counter() - t) / len(COMMANDS)
    print("| command | aggressive | balanced | cautious | x_I | label | x_I (entropy) | "
          "x_I (margin) |\n|---|---|---|---|---|---|---|---|", file=sys.stderr)
    for r in rows:
        p = r["probabilities"]
        print(f"| {r['command']} | {p['aggressive']:.2f} | {p['balanced']:.2f} | "
              f"{p['cautious']:.2f} | {r['x_i']:+.2f} | {r['label']} | "
              f"{r['x_i_entropy']:+.2f} | {r['x_i_margin']:+.2f} |", file=sys.stderr)
    cal = interp.classifier.calibration
    print(f"training {statistics.median(train):.2f} s (median of 3), "
          f"{1000 * per_command:.1f} ms per command; calibration {cal}", file=sys.stderr)
    print(json.dumps({"benchmark": "interpretation_commands",
                      "train_s_median": round(statistics.median(train), 3),
                      "ms_per_command": round(1000 * per_command, 2), "calibration": cal,
                      "rows": rows}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
