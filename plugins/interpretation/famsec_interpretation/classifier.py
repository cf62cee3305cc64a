"""The phrase classifier: TF-IDF character and word n-grams, calibrated logistic regression.

Trained on a phrase set (a CSV file ``profile,phrase``) at first use, then kept in memory
per (phrase set, settings) and on disk (:mod:`famsec_interpretation.model_cache`: the
fitted weights as a checksummed NPZ file, no pickle), so a later process reads the model
in a fraction of a second instead of training it again. Calibration is temperature
scaling of out-of-fold logits (see :class:`PhraseClassifier`). Fitting and prediction run
with one BLAS thread.
"""

from __future__ import annotations

import csv
import hashlib
import io
import threading
from collections.abc import Sequence
from importlib import resources
from typing import Any

import attrs
import numpy as np

from famsec_core import ParameterError
from famsec_core.input_errors import InputParameterError

from .text import normalise, words
from .weights import FittedWeights

__all__ = ["PHRASES_FILE", "PhraseSet", "load_phrases", "PhraseClassifier", "classifier_for"]

#: The shipped VIP-escort phrase set (inside the package).
PHRASES_FILE = "data/vip_escort_phrases.csv"


@attrs.frozen
class PhraseSet:
    """Labelled phrases (normalised), their source and a digest of the text."""

    phrases: tuple[str, ...]
    labels: tuple[str, ...]
    source: str
    digest: str

    @property
    def vocabulary(self) -> frozenset[str]:
        return frozenset(w for p in self.phrases for w in words(p))


def _parse(text: str, source: str) -> PhraseSet:
    """The phrase set in ``text`` (file ``source``), checked whole; an error is an
    InputParameterError naming the file, the line and the field."""
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None or [h.strip() for h in header] != ["profile", "phrase"]:
        raise InputParameterError(source, f"got {','.join(header or [])!r}", line=1,
                                  expected="the header line 'profile,phrase'")
    phrases, labels = [], []
    for lineno, row in enumerate(reader, start=2):
        if not row or not "".join(row).strip():
            continue
        if len(row) != 2:
            raise InputParameterError(source, f"{len(row)} cells ({','.join(row)!r})",
                                      line=lineno, expected="2 cells: profile,phrase")
        for field, value in (("profile", row[0].strip()), ("phrase", normalise(row[1]))):
            if not value:
                raise InputParameterError(source, "empty", line=lineno, field=field,
                                          expected="a non-empty " + field)
        labels.append(row[0].strip())
        phrases.append(normalise(row[1]))
    counts = {lab: labels.count(lab) for lab in set(labels)}
    if len(counts) < 2 or min(counts.values()) < 5:
        raise InputParameterError(source, f"profiles with phrase counts {counts}",
                                  expected="at least 2 profiles with 5 phrases each")
    return PhraseSet(tuple(phrases), tuple(labels), source,
                     hashlib.sha256(text.encode()).hexdigest())


def load_phrases(path: str | None = None) -> PhraseSet:
    """The phrase set in ``path``, or the shipped one (``None``)."""
    if path is None:
        ref = resources.files("famsec_interpretation").joinpath(PHRASES_FILE)
        return _parse(ref.read_text(encoding="utf-8"), f"famsec_interpretation/{PHRASES_FILE}")
    try:
        with open(path, "rb") as fh:
            raw = fh.read()
    except OSError as exc:
        raise ParameterError(f"cannot read phrase set {path!r}: {exc.strerror or exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputParameterError(path, f"not UTF-8 text (byte {exc.start})",
                                  expected="a CSV file 'profile,phrase'") from None
    return _parse(text, path)


class PhraseClassifier:
    """A fitted classifier: ``probabilities(text)`` over ``profiles`` (sorted names).

    Features: TF-IDF of character n-grams (2-5, within word boundaries) and of word
    uni- and bigrams, both sublinear. Model: multinomial logistic regression with
    inverse regularisation ``c``. Calibration: temperature scaling (Guo et al. 2017): the
    probabilities are ``softmax(z / T)`` of the model's logits ``z``, with the one
    temperature ``T`` that minimises the log loss of out-of-fold logits over 5
    stratified folds shuffled with ``seed``. It rescales confidence without changing
    which profile ranks first.
    """

    def __init__(self, phrases: PhraseSet, *, c: float, seed: int,
                 fitted: FittedWeights | None = None) -> None:
        self.phrases = phrases
        self.vocabulary = phrases.vocabulary
        if fitted is None:
            fitted = _fit(phrases, c=c, seed=seed)
        self.weights = fitted
        self.profiles: tuple[str, ...] = fitted.profiles
        self.temperature = fitted.temperature
        #: Out-of-fold quality of the calibration: accuracy and log loss at T = 1 and T.
        self.calibration = dict(fitted.calibration)

    def probabilities(self, text: str) -> np.ndarray:
        """Calibrated probabilities of each profile for normalised ``text``."""
        return self.probabilities_many([text])[0]

    def probabilities_many(self, texts: Sequence[str]) -> np.ndarray:
        """One row of calibrated probabilities per normalised text."""
        z = self.weights.logits(list(texts))
        return _softmax(np.atleast_2d(z) / self.temperature)


def _fit(phrases: PhraseSet, *, c: float, seed: int) -> FittedWeights:
    """Out-of-fold logits for the temperature, then the model on every phrase."""
    from sklearn.model_selection import StratifiedKFold

    x, y = list(phrases.phrases), np.array(phrases.labels)
    with _one_thread():
        logits = np.zeros((len(x), len(set(y))))
        folds = StratifiedKFold(5, shuffle=True, random_state=seed)
        for train, held in folds.split(x, y):
            fold = _pipeline(c).fit([x[i] for i in train], y[train])
            logits[held] = fold.decision_function([x[i] for i in held])
        pipeline = _pipeline(c).fit(x, y)
    profiles = tuple(str(k) for k in pipeline.classes_)
    target = np.searchsorted(np.array(profiles), y)
    temperature = _fit_temperature(logits, target)
    rows = np.arange(target.size)
    before, after = _softmax(logits), _softmax(logits / temperature)
    calibration = {
        "folds": 5, "seed": seed, "temperature": temperature,
        "oof_accuracy": float(np.mean(logits.argmax(axis=1) == target)),
        "oof_log_loss_uncalibrated": float(-np.mean(np.log(before[rows, target]))),
        "oof_log_loss": float(-np.mean(np.log(after[rows, target]))),
    }
    return FittedWeights.from_pipeline(pipeline, temperature, calibration)


def _pipeline(c: float) -> Any:
    from sklearn.feature_extraction.text import TfidfVectorizer
    from sklearn.linear_model import LogisticRegression
    from sklearn.pipeline import make_pipeline, make_union

    features = make_union(
        TfidfVectorizer(analyzer="char_wb", ngram_range=(2, 5), sublinear_tf=True),
        TfidfVectorizer(analyzer="word", ngram_range=(1, 2), sublinear_tf=True))
    return make_pipeline(features, LogisticRegression(C=c, max_iter=5000))


def _softmax(z: np.ndarray) -> np.ndarray:
    e = np.exp(z - z.max(axis=1, keepdims=True))
    return e / e.sum(axis=1, keepdims=True)


def _fit_temperature(logits: np.ndarray, target: np.ndarray) -> float:
    """The temperature T in [0.05, 20] minimising the mean log loss of softmax(z / T)."""
    from scipy.optimize import minimize_scalar

    rows = np.arange(target.size)

    def loss(log_t: float) -> float:
        p = _softmax(logits / np.exp(log_t))
        return float(-np.mean(np.log(np.maximum(p[rows, target], 1e-300))))

    res = minimize_scalar(loss, bounds=(np.log(0.05), np.log(20.0)), method="bounded",
                          options={"xatol": 1e-6})
    return float(np.exp(res.x))


def _one_thread() -> Any:
    # A problem this small gains nothing from BLAS threads, and on a busy machine
    # oversubscribed threads make the fit 30x slower.
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1)


_CACHE: dict[tuple[str, float, int], PhraseClassifier] = {}
_LOCK = threading.Lock()


def classifier_for(phrases: PhraseSet, *, c: float, seed: int) -> PhraseClassifier:
    """The classifier of ``phrases`` with these settings: from memory, else from the disk
    cache, else trained (and then written to the disk cache)."""
    from .model_cache import read_weights, write_weights

    key = (phrases.digest, float(c), int(seed))
    with _LOCK:
        clf = _CACHE.get(key)
        if clf is None:
            fitted = read_weights(phrases.digest, c, seed)
            clf = PhraseClassifier(phrases, c=c, seed=seed, fitted=fitted)
            if fitted is None:
                write_weights(phrases.digest, c, seed, clf.weights)
            _CACHE[key] = clf
    return clf
