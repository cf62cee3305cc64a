"""Write the synthetic VIP-escort-like reward files of the worked examples in the docs.

The examples are in docs/solver-quality.md (x_Q) and docs/outcome-assessment.md (x_O).

Not simulated by a solver: two hand-set models of episode outcomes (exit or caught after a
number of steps) with the paper's experiment-1 rewards (exit 2000, caught -2000, each move
-200), so the example does not depend on any solver plugin. Run from this folder:

    python make_example_rewards.py      # writes trusted.csv and candidate.csv
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

EXIT, CAUGHT, SENSE = 2000.0, -2000.0, -200.0


def episodes(rng: np.random.Generator, n: int, p_exit: float, exit_steps: tuple[int, float],
             caught_steps: tuple[int, float]) -> np.ndarray:
    """Total rewards of ``n`` episodes: exit with ``p_exit`` after min + Poisson(lam) steps."""
    exits = rng.random(n) < p_exit
    steps = np.where(exits, exit_steps[0] + rng.poisson(exit_steps[1], n),
                     caught_steps[0] + rng.poisson(caught_steps[1], n))
    return np.where(exits, EXIT, CAUGHT) + SENSE * (steps - 1)


def main(folder: Path = Path(__file__).parent) -> None:
    rng = np.random.default_rng(20180101)
    trusted = episodes(rng, 250, 0.88, (4, 1.0), (2, 2.0))      # plans far ahead
    candidate = episodes(rng, 250, 0.80, (6, 4.0), (2, 2.0))    # hesitates on the way out
    for name, values in (("trusted", trusted), ("candidate", candidate)):
        np.savetxt(folder / f"{name}.csv", values, fmt="%.0f", header="reward", comments="")


if __name__ == "__main__":
    main()
