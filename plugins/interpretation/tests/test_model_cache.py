"""The fitted classifier's disk cache: the same probabilities as the fitted pipeline,
and a damaged or foreign file ignored."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from famsec_interpretation import classifier as clf_module
from famsec_interpretation.classifier import _pipeline, load_phrases
from famsec_interpretation.model_cache import cache_path, read_weights, write_weights
from famsec_interpretation.weights import ANALYZERS, FittedWeights, char_ngrams, word_ngrams
from hypothesis import given
from hypothesis import strategies as st

TEXTS = ["get the vip out fast", "no risks at all", "balance speed and safety", "qwerty",
         "", "Get out!! NOW"]


@pytest.fixture()
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Path:
    monkeypatch.setenv("FAMSEC_STORE", str(tmp_path / "store"))
    monkeypatch.setattr(clf_module, "_CACHE", {})
    return tmp_path / "interpreters"


@given(st.text(max_size=40))
def test_the_n_grams_are_scikit_learns(text: str) -> None:
    from sklearn.feature_extraction.text import TfidfVectorizer

    for (analyzer, ngrams), ours in zip(ANALYZERS, (char_ngrams, word_ngrams), strict=True):
        theirs = TfidfVectorizer(analyzer=analyzer, ngram_range=ngrams).build_analyzer()
        assert ours(text) == theirs(text)


def test_the_weights_give_the_fitted_pipelines_logits() -> None:
    phrases = load_phrases()
    pipeline = _pipeline(10.0).fit(list(phrases.phrases), np.array(phrases.labels))
    weights = FittedWeights.from_pipeline(pipeline, 1.3, {"folds": 5})
    np.testing.assert_allclose(weights.logits(TEXTS), pipeline.decision_function(TEXTS),
                               rtol=0, atol=1e-10)


def test_a_second_process_reads_the_model_instead_of_training(cache: Path,
                                                              monkeypatch: pytest.MonkeyPatch
                                                              ) -> None:
    phrases = load_phrases()
    first = clf_module.classifier_for(phrases, c=10.0, seed=0)
    assert list(cache.glob("*.npz")) == [cache_path(phrases.digest, 10.0, 0)]
    monkeypatch.setattr(clf_module, "_CACHE", {})

    def no_training(*args: object, **kwargs: object) -> None:
        raise AssertionError("trained again although the cache holds the model")

    monkeypatch.setattr(clf_module, "_fit", no_training)
    again = clf_module.classifier_for(phrases, c=10.0, seed=0)
    np.testing.assert_array_equal(again.probabilities_many(TEXTS),
                                  first.probabilities_many(TEXTS))
    assert again.calibration == first.calibration and again.profiles == first.profiles


@pytest.mark.parametrize("damage", [b"", b"not an npz file", None])
def test_a_damaged_cache_file_is_ignored(cache: Path, damage: bytes | None) -> None:
    phrases = load_phrases()
    weights = clf_module.classifier_for(phrases, c=10.0, seed=0).weights
    path = cache_path(phrases.digest, 10.0, 0)
    if damage is None:  # a valid file with one number changed: the checksum fails
        tampered = FittedWeights(weights.vocabularies, weights.idfs, weights.coef * 2,
                                 weights.intercept, weights.profiles, weights.temperature,
                                 weights.calibration)
        write_weights(phrases.digest, 10.0, 0, tampered)
        data = dict(np.load(path, allow_pickle=False))
        data["coef"] = weights.coef  # the stored checksum is the tampered file's
        np.savez(path, **data)
    else:
        path.write_bytes(damage)
    assert read_weights(phrases.digest, 10.0, 0) is None


def test_other_settings_are_other_files(cache: Path) -> None:
    phrases = load_phrases()
    assert cache_path(phrases.digest, 10.0, 0) != cache_path(phrases.digest, 1.0, 0)
    assert cache_path(phrases.digest, 10.0, 0) != cache_path(phrases.digest, 10.0, 1)
