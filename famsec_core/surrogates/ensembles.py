"""The members of an ensemble surrogate: seeded bootstrap resamples and member seeds."""

from __future__ import annotations

import numpy as np

__all__ = ["ensemble_members", "member_seed"]


def member_seed(seed: int, member: int) -> int:
    """A 31-bit seed for ensemble member ``member``, derived from ``seed``."""
    state = np.random.SeedSequence(seed, spawn_key=(member,)).generate_state(1, np.uint32)
    return int(state[0] >> 1)


def ensemble_members(n: int, n_members: int, seed: int, bootstrap: bool
                     ) -> list[tuple[np.ndarray, int]]:
    """Per member: the training rows it sees and its model seed.

    With ``bootstrap`` each member fits a resample (with replacement) of the ``n``
    tasks, so the members' spread estimates the surrogate's sampling uncertainty; without
    it every member sees all rows and differs only by its seed.
    """
    out = []
    for m in range(n_members):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(m, 1)))
        rows = np.sort(rng.integers(0, n, size=n)) if bootstrap else np.arange(n)
        out.append((rows, member_seed(seed, m)))
    return out
