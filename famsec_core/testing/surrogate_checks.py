"""``check_surrogate``: fit, predict, save and load on synthetic data."""

from __future__ import annotations

import contextlib
import os
import pickle
import tempfile
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from ..components import Surrogate, SurrogatePrediction
from ..errors import FamsecError
from .component_checks import component_problems
from .problems import Problems

__all__ = ["check_surrogate"]


def _synthetic(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    rng = np.random.default_rng(seed)
    X = rng.uniform(0.0, 1.0, size=(n, 2))
    mean = 100.0 * X[:, 0] - 50.0 * X[:, 1] + 10.0
    std = 5.0 + 20.0 * X[:, 0] * X[:, 1]
    return X, mean, std


@contextlib.contextmanager
def _pickle_forbidden() -> Iterator[None]:
    def refuse(*args: Any, **kwargs: Any) -> Any:
        raise AssertionError("Surrogate.load used pickle")

    saved = {n: getattr(pickle, n) for n in ("load", "loads", "Unpickler")}
    try:
        for n in saved:
            setattr(pickle, n, refuse)
        yield
    finally:
        for n, fn in saved.items():
            setattr(pickle, n, fn)


def _looks_pickled(path: Path) -> bool:
    head = path.read_bytes()[:2]
    return len(head) == 2 and head[0] == 0x80 and 2 <= head[1] <= 5


def check_surrogate(surrogate_cls: type[Surrogate], *, params: Mapping[str, Any] | None = None,
                    n: int = 40, seed: int = 0, metadata: Mapping[str, Any] | None = None,
                    min_r2: float = 0.5) -> None:
    """Check a Surrogate class by fitting synthetic data; raise ConformanceError.

    The data: ``n`` tasks with two features ``a``, ``b`` uniform in [0, 1]; mean
    ``100 a - 50 b + 10`` and std ``5 + 20 a b``. The fitted mean must reach an R^2 of
    ``min_r2`` on the training points.
    """
    label = f"surrogate {getattr(surrogate_cls, 'name', surrogate_cls.__name__)!r}"
    p = Problems(label)
    if not p.expect(isinstance(surrogate_cls, type) and issubclass(surrogate_cls, Surrogate),
                    f"{surrogate_cls!r} is not a Surrogate subclass"):
        p.raise_if_any()
    kwargs = dict(params or {})
    X, mean, std = _synthetic(n, seed)
    names = ("a", "b")
    far = np.array([[10.0, -10.0]])
    with p.attempt("constructing"):
        model = surrogate_cls(**kwargs)
        component_problems(model, p)
    if p.items:
        p.raise_if_any()
    with p.attempt("predict() before fit()"):
        try:
            surrogate_cls(**kwargs).predict(X[:2])
        except FamsecError:
            pass
        else:
            p.add("predict() before fit() must raise a FamsecError")
    fitted: Surrogate | None = None
    with p.attempt("fit()"):
        fitted = model.fit(X, mean, std, names, metadata)
        if not p.expect(isinstance(fitted, Surrogate), f"fit() must return the fitted "
                        f"Surrogate; got {type(fitted).__name__}"):
            fitted = None
    if fitted is None:
        p.raise_if_any()
    assert fitted is not None
    query = np.vstack([X[:5], far])
    pred: SurrogatePrediction | None = None
    with p.attempt("predict()"):
        pred = fitted.predict(query)
        _check_prediction(pred, len(query), p)
        train = fitted.predict(X)
        ss = float(np.sum((mean - mean.mean()) ** 2))
        r2 = 1.0 - float(np.sum((np.asarray(train.mean) - mean) ** 2)) / ss
        p.expect(r2 >= min_r2, f"fitted mean reaches R^2 = {r2:.3f} on its own training data "
                 f"(a linear function); expected >= {min_r2}")
        inside = float(np.mean(train.in_domain))
        p.expect(inside >= 0.5, f"only {inside:.0%} of the training points count as in "
                 "domain; expected at least half")
        p.expect(not bool(pred.in_domain[-1]), f"the query {far.tolist()[0]} far outside the "
                 "training domain is not flagged (in_domain must be False there)")
    with tempfile.TemporaryDirectory(prefix="famsec-check-") as tmp:
        path = os.path.join(tmp, "surrogate.json")
        with p.attempt("save() and load()"):
            fitted.save(path)
            written = [f for f in Path(tmp).rglob("*") if f.is_file()]
            p.expect(bool(written), "save() wrote no file")
            for f in written:
                p.expect(not _looks_pickled(f), f"save() wrote a pickle ({f.name}); surrogates "
                         "must save without pickle")
            with _pickle_forbidden():
                loaded = surrogate_cls.load(path)
            p.expect(isinstance(loaded, surrogate_cls), f"load() returned "
                     f"{type(loaded).__name__}; expected {surrogate_cls.__name__}")
            if pred is not None:
                again = loaded.predict(query)
                for field in ("mean", "std", "mean_sd", "std_sd"):
                    a, b = getattr(pred, field), getattr(again, field)
                    p.expect(np.allclose(a, b, rtol=1e-9, atol=1e-12),
                             f"{field} after save/load differs: {b} vs {a}")
                p.expect(np.array_equal(pred.in_domain, again.in_domain),
                         "in_domain after save/load differs")
            _check_refusals(surrogate_cls, Path(path), written, p)
    p.raise_if_any()


def _check_prediction(pred: Any, n: int, p: Problems) -> None:
    if not p.expect(isinstance(pred, SurrogatePrediction), f"predict() must return a "
                    f"SurrogatePrediction; got {type(pred).__name__}"):
        return
    for field in ("mean", "std", "mean_sd", "std_sd", "in_domain"):
        arr = getattr(pred, field)
        p.expect(arr.shape == (n,), f"prediction {field} has shape {arr.shape}; expected ({n},)")
    for field in ("mean", "std", "mean_sd", "std_sd"):
        arr = getattr(pred, field)
        if not p.expect(bool(np.all(np.isfinite(arr))), f"prediction {field} is not finite"):
            continue
        if field != "mean":
            p.expect(bool(np.all(arr >= 0)), f"prediction {field} has negative entries")
    p.expect(pred.in_domain.dtype == np.bool_, "in_domain must be a bool array")


def _expect_refused(cls: type[Surrogate], bad: Path, what: str,
                    allowed: tuple[type[BaseException], ...], p: Problems,
                    accepted: str | None = None) -> None:
    try:
        cls.load(str(bad))
    except allowed:
        pass
    except Exception as exc:
        p.add(f"load() of {what} must raise a FamsecError; raised {type(exc).__name__}: "
              f"{exc}")
    else:
        p.add(accepted or f"load() of {what} did not refuse it")


def _check_refusals(cls: type[Surrogate], path: Path, written: list[Path], p: Problems) -> None:
    foreign = path.with_name("foreign.json")
    foreign.write_text('{"this is": "not a famsec surrogate"}\n')
    _expect_refused(cls, foreign, "a foreign file", (FamsecError,), p)
    _expect_refused(cls, path.with_name("missing.json"), "a missing file",
                    (FamsecError, OSError), p)
    if written == [path]:
        text = path.read_text(encoding="utf-8", errors="replace")
        digits = [i for i, ch in enumerate(text) if ch in "12345678"]
        if digits:
            i = digits[len(digits) // 2]
            tampered = path.with_name("tampered.json")
            tampered.write_text(text[:i] + str(int(text[i]) + 1) + text[i + 1:])
            _expect_refused(cls, tampered, "a tampered file", (FamsecError,), p,
                            "load() accepted a tampered file (one digit changed); check a "
                            "digest")
