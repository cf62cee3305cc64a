"""Validation of a surrogate's training data and queries, before any fitting or predicting.

NaN/inf features or targets, a wrong feature count or bad names, too few training tasks,
constant targets, negative std targets: each is one clear
:class:`~famsec_core.errors.EvidenceError` naming the task and feature.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from ..errors import EvidenceError

__all__ = ["TrainingData", "validate_training_data", "validate_query", "check_feature_names"]


@attrs.frozen
class TrainingData:
    """Validated training inputs ``X`` (n x d) and per-task mean and std targets."""

    X: np.ndarray = attrs.field(eq=False)
    mean: np.ndarray = attrs.field(eq=False)
    std: np.ndarray = attrs.field(eq=False)
    feature_names: tuple[str, ...]

    @property
    def n(self) -> int:
        return int(self.X.shape[0])


def _check_names(feature_names: Sequence[str], d: int) -> tuple[str, ...]:
    names = tuple(feature_names)
    if len(names) != d:
        raise EvidenceError(f"{len(names)} feature names {list(names)} for {d} feature "
                            "columns; give one name per column")
    for name in names:
        if not isinstance(name, str) or not name.strip():
            raise EvidenceError(f"feature name {name!r} must be a non-empty string")
    dupes = sorted({n for n in names if names.count(n) > 1})
    if dupes:
        raise EvidenceError(f"feature names must be unique; repeated: {', '.join(dupes)}")
    return names


def _first_bad(arr: np.ndarray) -> int | None:
    bad = np.flatnonzero(~np.isfinite(arr))
    return int(bad[0]) if bad.size else None


def validate_training_data(X: Any, mean: Any, std: Any, feature_names: Sequence[str], *,
                           min_tasks: int, owner: str = "surrogate") -> TrainingData:
    """Check training data before fitting; raise :class:`EvidenceError` naming the problem."""
    try:
        Xa = np.array(X, dtype=float)
        ma = np.array(mean, dtype=float).ravel()
        sa = np.array(std, dtype=float).ravel()
    except (TypeError, ValueError) as exc:
        raise EvidenceError(f"{owner}: training data must be numeric arrays ({exc})") from None
    if Xa.ndim != 2:
        raise EvidenceError(f"{owner}: features must be a 2-D array (tasks x features); got "
                            f"shape {Xa.shape}")
    n, d = Xa.shape
    names = _check_names(feature_names, d)
    if ma.shape[0] != n or sa.shape[0] != n:
        raise EvidenceError(f"{owner}: {n} training tasks but {ma.shape[0]} mean and "
                            f"{sa.shape[0]} std targets; give one of each per task")
    if n < min_tasks:
        raise EvidenceError(f"{owner} needs at least {min_tasks} training tasks; got {n}")
    flat = _first_bad(Xa.ravel())
    if flat is not None:
        i, j = divmod(flat, d)
        raise EvidenceError(f"{owner}: feature {names[j]!r} of training task {i} is "
                            f"{float(Xa[i, j])!r}; features must be finite numbers")
    for label, arr in (("mean", ma), ("std", sa)):
        i = _first_bad(arr)
        if i is not None:
            raise EvidenceError(f"{owner}: the {label} target of training task {i} is "
                                f"{float(arr[i])!r}; targets must be finite numbers")
    neg = np.flatnonzero(sa < 0)
    if neg.size:
        raise EvidenceError(f"{owner}: the std target of training task {int(neg[0])} is "
                            f"{float(sa[neg[0]])!r}; a standard deviation must be >= 0")
    for label, arr in (("mean", ma), ("std", sa)):
        if np.all(arr == arr[0]):
            raise EvidenceError(f"{owner}: all {n} {label} targets equal {float(arr[0])!r}; a "
                                "surrogate cannot learn from constant targets")
    if np.all(Xa == Xa[0]):
        raise EvidenceError(f"{owner}: every feature ({', '.join(names)}) is constant across "
                            "the training tasks; vary at least one input")
    return TrainingData(Xa, ma, sa, names)


def validate_query(X: Any, names: tuple[str, ...], owner: str) -> np.ndarray:
    """Query features as a finite 2-D float array with one column per name (a single row
    may be given 1-D); raise :class:`EvidenceError` naming the problem otherwise."""
    try:
        Xa = np.array(X, dtype=float)
    except (TypeError, ValueError) as exc:
        raise EvidenceError(f"{owner}: query features must be numeric ({exc})") from None
    if Xa.ndim == 1:
        Xa = Xa[None, :]
    if Xa.ndim != 2 or Xa.shape[1] != len(names):
        raise EvidenceError(f"{owner}: queries need {len(names)} features "
                            f"({', '.join(names)}) per row; got shape {Xa.shape}")
    flat = _first_bad(Xa.ravel())
    if flat is not None:
        i, j = divmod(flat, len(names))
        raise EvidenceError(f"{owner}: feature {names[j]!r} of query {i} is {float(Xa[i, j])!r}; "
                            "features must be finite numbers")
    return Xa


def check_feature_names(expected: Sequence[str], got: Sequence[str], *, what: str) -> None:
    """Raise :class:`EvidenceError` unless ``got`` names the same features in order."""
    exp, have = tuple(expected), tuple(got)
    if exp == have:
        return
    missing = [n for n in exp if n not in have]
    extra = [n for n in have if n not in exp]
    detail = []
    if missing:
        detail.append("missing " + ", ".join(missing))
    if extra:
        detail.append("unexpected " + ", ".join(extra))
    if not detail:
        detail.append("same names in another order")
    raise EvidenceError(f"{what} has features ({', '.join(have)}) but ({', '.join(exp)}) are "
                        f"expected: {'; '.join(detail)}")
