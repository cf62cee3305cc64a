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
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from ..errors import ParameterError
from ..params import Param
from ..progress import Progress
from ..values import Interval

__all__ = [
    "CHUNK_ELEMENTS",
    "PROGRESS_ELEMENTS",
    "BOOTSTRAP_PARAMS",
    "bootstrap",
    "bootstrap_rngs",
    "percentile_interval",
    "row_counts",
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


def bootstrap(statistic: Callable[..., np.ndarray], sizes: Sequence[int], resamples: int,
              seed: int, *, extra_streams: int = 0,
              extra: Callable[[int, list[np.random.Generator]], Sequence[np.ndarray]]
              | None = None) -> np.ndarray:
    """Evaluate ``statistic`` on ``resamples`` bootstrap resamples of each sample set.

    ``sizes[i]`` is the number of episodes in sample set ``i``; ``statistic(*idx)``
    gets one ``(rows, sizes[i])`` index array per set and returns ``rows`` values.
    ``extra(rows, rngs)``, if given, draws further per-row inputs (for a parametric
    part such as a surrogate's predictive uncertainty) from ``extra_streams`` further
    generators; its arrays are passed to ``statistic`` after the index arrays.
    """
    if resamples < 1:
        raise ParameterError(f"bootstrap resamples = {resamples!r}; expected >= 1")
    if not sizes or min(sizes) < 1:
        raise ParameterError(f"bootstrap sample sizes {list(sizes)!r} must all be >= 1")
    rngs = bootstrap_rngs(seed, len(sizes) + extra_streams)
    index_rngs, extra_rngs = rngs[:len(sizes)], rngs[len(sizes):]
    chunk = max(1, CHUNK_ELEMENTS // max(sizes))
    out = np.empty(resamples, dtype=float)
    shown = None if resamples * sum(sizes) > PROGRESS_ELEMENTS else False
    with Progress(resamples, shown, desc="bootstrap", unit="resample") as bar:
        for start in range(0, resamples, chunk):
            rows = min(chunk, resamples - start)
            idx = [rng.integers(0, n, size=(rows, n)) for rng, n in zip(index_rngs, sizes,
                                                                         strict=True)]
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
