"""A fitted phrase classifier as plain arrays: what predicts, without the fitted objects.

The features are the classifier's two TF-IDF vectorisers (character 2-5-grams within word
boundaries, and word uni- and bigrams): for each, a text's n-gram counts ``n`` give
``(1 + ln n) * idf`` over the vocabulary, normalised to unit length; the two blocks are
concatenated. The logits are ``features @ coef.T + intercept`` (multinomial logistic
regression). The n-grams come from scikit-learn's own analysers with the same settings, so
the logits equal the fitted pipeline's (to rounding).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import attrs
import numpy as np

__all__ = ["ANALYZERS", "FittedWeights"]

#: The two vectorisers' analyser settings, in feature order.
ANALYZERS = (("char_wb", (2, 5)), ("word", (1, 2)))


def _arrays(values: Sequence[Any]) -> tuple[np.ndarray, ...]:
    return tuple(np.asarray(v, dtype=float) for v in values)


def _terms(values: Sequence[Sequence[str]]) -> tuple[tuple[str, ...], ...]:
    return tuple(tuple(str(t) for t in v) for v in values)


@attrs.frozen(eq=False)
class FittedWeights:
    """Vocabularies (terms in feature order) and idf weights of both vectorisers, the
    logistic regression's ``coef`` and ``intercept`` over ``profiles``, the temperature
    and the calibration record."""

    vocabularies: tuple[tuple[str, ...], ...] = attrs.field(converter=_terms)
    idfs: tuple[np.ndarray, ...] = attrs.field(converter=_arrays)
    coef: np.ndarray = attrs.field(converter=lambda v: np.asarray(v, dtype=float))
    intercept: np.ndarray = attrs.field(converter=lambda v: np.asarray(v, dtype=float))
    profiles: tuple[str, ...] = attrs.field(converter=lambda v: tuple(map(str, v)))
    temperature: float
    calibration: Mapping[str, Any]

    @classmethod
    def from_pipeline(cls, pipeline: Any, temperature: float,
                      calibration: Mapping[str, Any]) -> FittedWeights:
        union, model = pipeline.steps[0][1], pipeline.steps[1][1]
        vocabularies, idfs = [], []
        for _, vectoriser in union.transformer_list:
            vocab = vectoriser.vocabulary_
            vocabularies.append(sorted(vocab, key=vocab.__getitem__))
            idfs.append(vectoriser.idf_)
        return cls(vocabularies, idfs, model.coef_, model.intercept_, model.classes_,
                   float(temperature), dict(calibration))

    def features(self, texts: Sequence[str]) -> np.ndarray:
        """The TF-IDF feature rows of ``texts`` (both blocks, each of unit length)."""
        from sklearn.feature_extraction.text import TfidfVectorizer

        blocks = []
        for (analyzer, ngrams), vocab, idf in zip(ANALYZERS, self.vocabularies, self.idfs,
                                                  strict=True):
            analyse = TfidfVectorizer(analyzer=analyzer, ngram_range=ngrams).build_analyzer()
            index = {term: i for i, term in enumerate(vocab)}
            block = np.zeros((len(texts), len(vocab)))
            for row, text in enumerate(texts):
                for term in analyse(text):
                    j = index.get(term)
                    if j is not None:
                        block[row, j] += 1.0
            nonzero = block > 0
            block[nonzero] = 1.0 + np.log(block[nonzero])
            block *= idf
            norms = np.linalg.norm(block, axis=1, keepdims=True)
            blocks.append(np.divide(block, norms, out=np.zeros_like(block), where=norms > 0))
        return np.hstack(blocks)

    def logits(self, texts: Sequence[str]) -> np.ndarray:
        """One row of the model's logits per text."""
        return self.features(texts) @ self.coef.T + self.intercept
