"""A fitted phrase classifier as plain arrays: what predicts, without the fitted objects.

The features are the classifier's two TF-IDF vectorisers (character 2-5-grams within word
boundaries, and word uni- and bigrams): for each, a text's n-gram counts ``n`` give
``(1 + ln n) * idf`` over the vocabulary, normalised to unit length; the two blocks are
concatenated. The logits are ``features @ coef.T + intercept`` (multinomial logistic
regression). The n-grams are scikit-learn's, computed here without importing it (its
import costs seconds; a test checks that the logits equal the fitted pipeline's):

- characters (``char_wb``): the text lower-cased, runs of white space made one space,
  split on it; each word padded with one space on either side; every substring of length
  2 to 5 of the padded word in order (a padded word shorter than n gives itself once);
- words: the lower-cased text's tokens of two or more word characters
  (``\\b\\w\\w+\\b``), then each token and each pair of neighbouring tokens joined by
  a space.
"""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import attrs
import numpy as np

__all__ = ["ANALYZERS", "FittedWeights"]

#: The two vectorisers' analyser settings, in feature order.
ANALYZERS = (("char_wb", (2, 5)), ("word", (1, 2)))


_WHITE = re.compile(r"\s\s+")
_TOKEN = re.compile(r"(?u)\b\w\w+\b")


def char_ngrams(text: str, low: int = 2, high: int = 5) -> list[str]:
    """The character n-grams within word boundaries of ``text`` (``char_wb``)."""
    out: list[str] = []
    for word in _WHITE.sub(" ", text.lower()).split():
        padded = f" {word} "
        for n in range(low, high + 1):
            if len(padded) <= n:
                out.append(padded)
                break
            out += [padded[i:i + n] for i in range(len(padded) - n + 1)]
    return out


def word_ngrams(text: str, low: int = 1, high: int = 2) -> list[str]:
    """The word uni- and bigrams of ``text`` (tokens of two or more word characters)."""
    tokens = _TOKEN.findall(text.lower())
    out: list[str] = []
    for n in range(low, high + 1):
        out += [" ".join(tokens[i:i + n]) for i in range(len(tokens) - n + 1)]
    return out


_ANALYSERS: Mapping[str, Callable[[str], list[str]]] = {"char_wb": char_ngrams,
                                                         "word": word_ngrams}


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
        blocks = []
        for (analyzer, _), vocab, idf in zip(ANALYZERS, self.vocabularies, self.idfs,
                                             strict=True):
            analyse = _ANALYSERS[analyzer]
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
