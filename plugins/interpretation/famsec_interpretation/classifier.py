"""The phrase classifier: TF-IDF character and word n-grams, calibrated logistic regression.

Trained on a phrase set (a CSV file ``profile,phrase``) at first use and cached in memory
per (phrase set, settings); nothing is written to disk. Fitting and prediction run with
one BLAS thread. Calibration: scikit-learn's
``CalibratedClassifierCV`` with Platt (sigmoid) scaling over 5 stratified, shuffled
folds seeded by ``seed``, averaging the five calibrated models.
"""

from __future__ import annotations

import csv
import hashlib
import io
import threading
from importlib import resources
from collections.abc import Sequence
from typing import Any

import attrs
import numpy as np

from famsec_core import ParameterError

from .text import normalise, words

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
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None or [h.strip() for h in header] != ["profile", "phrase"]:
        raise ParameterError(f"phrase set {source}: the first line must be 'profile,phrase'")
    phrases, labels = [], []
    for lineno, row in enumerate(reader, start=2):
        if not row or not "".join(row).strip():
            continue
        if len(row) != 2 or not row[0].strip() or not normalise(row[1]):
            raise ParameterError(f"phrase set {source}:{lineno}: expected 'profile,phrase', "
                                 f"got {','.join(row)!r}")
        labels.append(row[0].strip())
        phrases.append(normalise(row[1]))
    counts = {lab: labels.count(lab) for lab in set(labels)}
    if len(counts) < 2 or min(counts.values()) < 5:
        raise ParameterError(f"phrase set {source}: needs at least 2 profiles with 5 phrases "
                             f"each; has {counts}")
    return PhraseSet(tuple(phrases), tuple(labels), source,
                     hashlib.sha256(text.encode()).hexdigest())


def load_phrases(path: str | None = None) -> PhraseSet:
    """The phrase set in ``path``, or the shipped one (``None``)."""
    if path is None:
        ref = resources.files("famsec_interpretation").joinpath(PHRASES_FILE)
        return _parse(ref.read_text(encoding="utf-8"), f"famsec_interpretation/{PHRASES_FILE}")
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
    except OSError as exc:
        raise ParameterError(f"cannot read phrase set {path!r}: {exc.strerror or exc}") from None
    return _parse(text, path)


class PhraseClassifier:
    """A fitted classifier: ``probabilities(text)`` over ``profiles`` (sorted names)."""

    def __init__(self, phrases: PhraseSet, *, c: float, seed: int) -> None:
        from sklearn.calibration import CalibratedClassifierCV
        from sklearn.feature_extraction.text import TfidfVectorizer
        from sklearn.linear_model import LogisticRegression
        from sklearn.model_selection import StratifiedKFold
        from sklearn.pipeline import make_pipeline, make_union

        features = make_union(
            TfidfVectorizer(analyzer="char_wb", ngram_range=(2, 5), sublinear_tf=True),
            TfidfVectorizer(analyzer="word", ngram_range=(1, 2), sublinear_tf=True))
        model = CalibratedClassifierCV(
            LogisticRegression(C=c, max_iter=5000),
            method="sigmoid", cv=StratifiedKFold(5, shuffle=True, random_state=seed))
        with _one_thread():
            self.pipeline = make_pipeline(features, model).fit(list(phrases.phrases),
                                                               list(phrases.labels))
        self.profiles: tuple[str, ...] = tuple(str(c) for c in self.pipeline.classes_)
        self.phrases = phrases
        self.vocabulary = phrases.vocabulary

    def probabilities(self, text: str) -> np.ndarray:
        """Calibrated probabilities of each profile for normalised ``text``."""
        return self.probabilities_many([text])[0]

    def probabilities_many(self, texts: Sequence[str]) -> np.ndarray:
        """One row of calibrated probabilities per normalised text."""
        with _one_thread():
            p = self.pipeline.predict_proba(list(texts))
        return p / p.sum(axis=1, keepdims=True)


def _one_thread() -> Any:
    # A problem this small gains nothing from BLAS threads, and on a busy machine
    # oversubscribed threads make the fit 30x slower.
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1)


_CACHE: dict[tuple[str, float, int], PhraseClassifier] = {}
_LOCK = threading.Lock()


def classifier_for(phrases: PhraseSet, *, c: float, seed: int) -> PhraseClassifier:
    """The classifier of ``phrases`` with these settings, trained once per process."""
    key = (phrases.digest, float(c), int(seed))
    with _LOCK:
        clf = _CACHE.get(key)
        if clf is None:
            clf = _CACHE[key] = PhraseClassifier(phrases, c=c, seed=seed)
    return clf
