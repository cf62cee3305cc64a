"""Episode bootstrap: resample episodes with replacement, vectorised with numpy, seeded.

Shared by every factor that reports an interval over finite samples (x_Q, x_O, x_P). A
factor's statistic is written once, vectorised over rows: it receives, for each
sample set, an integer array of shape ``(rows, n_i)`` of resampled episode indices and
returns one value per row. :func:`bootstrap` draws the indices in chunks (so memory
stays bounded for large sample sets; a long one shows a progress bar on a terminal)
and :func:`percentile_interval` turns the resampled values into an
:class:`~famsec_core.Interval`.

Determinism: sample set ``i`` draws from its own stream,
``default_rng(SeedSequence(seed).spawn(len(sizes))[i])``, and the chunk size depends
only on the sample sizes, so the same seed and sizes give the same interval.

Paired sample sets: two runs simulated with the same run seed and the same number of
episodes face the same environment and world draws in episode ``i`` (common random
numbers), so their episode ``i`` rewards are correlated. :func:`runs_are_paired` says
when the runs' provenance shows that; ``bootstrap(..., paired=True)`` then resamples
episode *indices* jointly (one index array, drawn from the first stream, for every set),
which keeps the correlation in each resample, where resampling the sets independently
would treat them as unrelated and overstate the spread of a comparison.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..errors import ParameterError
from ..params import Param
from ..progress import Progress
from ..values import Interval, RewardDistribution

__all__ = [
    "CHUNK_ELEMENTS",
    "PROGRESS_ELEMENTS",
    "BOOTSTRAP_PARAMS",
    "bootstrap",
    "bootstrap_rngs",
    "percentile_interval",
    "row_counts",
    "runs_are_paired",
    "sample_std",
]

#: Upper bound on resampled indices held in memory at once (per sample set).
CHUNK_ELEMENTS = 2_000_000
#: A bootstrap drawing more indices than this in all shows a progress bar on a terminal
#: (about a second of work on these machines; a 100 MB sample file is minutes).
PROGRESS_ELEMENTS = 50_000_000

#: The parameters of a factor's bootstrap interval: how many resamples (0: none), the
#: confidence level and the seed.
BOOTSTRAP_PARAMS = (
    Param("resamples", int, 1000,
          "bootstrap resamples of the episodes for the interval (0: no interval)",
          low=0, high=1_000_000),
    Param("level", float, 0.95, "confidence level of the bootstrap interval", low=0, high=1,
          low_open=True, high_open=True),
    Param("seed", int, 0, "seed of the bootstrap resampling", low=0),
)


def bootstrap_rngs(seed: int, streams: int) -> list[np.random.Generator]:
    """One independent generator per stream, spawned from ``SeedSequence(seed)``."""
    return [np.random.default_rng(s) for s in np.random.SeedSequence(seed).spawn(streams)]


def runs_are_paired(a: RewardDistribution, b: RewardDistribution) -> bool:
    """Whether two runs form a paired design: both keep their episode samples, and their
    provenance shows the same run seed, the same number of episodes and the same first
    episode (0 unless a batch of a longer run), so episode ``i`` of each faced the same
    environment and world draws."""
    if a.samples is None or b.samples is None or a.n != b.n:
        return False
    pa, pb = a.provenance, b.provenance
    keys = ("seed", "episodes")
    if not all(isinstance(p.get(k), int) and not isinstance(p.get(k), bool)
               for p in (pa, pb) for k in keys):
        return False
    return (all(pa[k] == pb[k] for k in keys) and pa["episodes"] == a.n
            and pa.get("first_episode", 0) == pb.get("first_episode", 0))


def bootstrap(statistic: Callable[..., np.ndarray], sizes: Sequence[int], resamples: int,
              seed: int, *, extra_streams: int = 0,
              extra: Callable[[int, list[np.random.Generator]], Sequence[np.ndarray]]
              | None = None, paired: bool = False) -> np.ndarray:
    """Evaluate ``statistic`` on ``resamples`` bootstrap resamples of each sample set.

    ``sizes[i]`` is the number of episodes in sample set ``i``; ``statistic(*idx)``
    gets one ``(rows, sizes[i])`` index array per set and returns ``rows`` values.
    ``paired`` (all sizes equal) passes one index array, drawn from the first stream, to
    every set: episode ``i`` of every set is resampled together.
    ``extra(rows, rngs)``, if given, draws further per-row inputs (for a parametric
    part such as a surrogate's predictive uncertainty) from ``extra_streams`` further
    generators; its arrays are passed to ``statistic`` after the index arrays.
    """
    if resamples < 1:
        raise ParameterError(f"bootstrap resamples = {resamples!r}; expected >= 1")
    if not sizes or min(sizes) < 1:
        raise ParameterError(f"bootstrap sample sizes {list(sizes)!r} must all be >= 1")
    if paired and len(set(sizes)) != 1:
        raise ParameterError(f"a paired bootstrap needs sample sets of one size; got "
                             f"{list(sizes)!r}")
    rngs = bootstrap_rngs(seed, len(sizes) + extra_streams)
    index_rngs, extra_rngs = rngs[:len(sizes)], rngs[len(sizes):]
    chunk = max(1, CHUNK_ELEMENTS // max(sizes))
    out = np.empty(resamples, dtype=float)
    shown = None if resamples * sum(sizes) > PROGRESS_ELEMENTS else False
    with Progress(resamples, shown, desc="bootstrap", unit="resample") as bar:
        for start in range(0, resamples, chunk):
            rows = min(chunk, resamples - start)
            if paired:
                joint = index_rngs[0].integers(0, sizes[0], size=(rows, sizes[0]))
                idx = [joint] * len(sizes)
            else:
                idx = [rng.integers(0, n, size=(rows, n))
                       for rng, n in zip(index_rngs, sizes, strict=True)]
            more = list(extra(rows, extra_rngs)) if extra is not None else []
            out[start:start + rows] = statistic(*idx, *more)
            bar.update(rows)
    return out


def percentile_interval(values: np.ndarray, level: float, method: str) -> Interval:
    """The percentile interval ``[q_(1-level)/2, q_(1+level)/2]`` of bootstrap ``values``."""
    lo, hi = np.quantile(np.asarray(values, dtype=float), [(1 - level) / 2, (1 + level) / 2])
    return Interval(float(lo), float(hi), level=float(level), method=method)


def sample_std(values: np.ndarray) -> np.ndarray:
    """Row-wise sample std with ``n - 1`` (0 for a single sample), as RewardDistribution."""
    n = values.shape[-1]
    if n < 2:
        return np.zeros(values.shape[:-1])
    return values.std(axis=-1, ddof=1)


def row_counts(idx: np.ndarray, m: int) -> np.ndarray:
    """Row-wise counts of category indices ``idx`` (shape ``(..., n)``, values in 0..m-1).

    Returns shape ``(..., m)``; one ``bincount`` over row-offset indices, no loop.
    """
    idx = np.asarray(idx)
    rows = int(np.prod(idx.shape[:-1], dtype=int))
    flat = idx.reshape(rows, idx.shape[-1]) + (np.arange(rows) * m)[:, None]
    counts = np.bincount(flat.ravel(), minlength=rows * m)
    return counts.reshape(*idx.shape[:-1], m)
