"""The x_M factors pass the core's conformance checker; the docs tables match."""

from __future__ import annotations

from pathlib import Path

import numpy as np
from famsec_model_validity import (
    GaussianSurpriseFactor,
    ObservationSurpriseFactor,
    SurpriseIndexFactor,
)

import famsec_core as fc
from famsec_core import (
    GaussianPredictionEvidence,
    TabularTransitionModel,
    Transition,
    TransitionEvidence,
)
from famsec_core.testing import check_factor

DOCS = Path(__file__).resolve().parents[3] / "docs" / "model-validity.md"


def test_conformance() -> None:
    check_factor(SurpriseIndexFactor(resamples=50))
    check_factor(GaussianSurpriseFactor(resamples=50))
    task = fc.create("task", "vip-escort", p_trans=0.8)
    rng = np.random.default_rng(5)
    s, obs = task.initial_state(), []
    while len(obs) < 60:
        a = int(rng.integers(task.n_actions))
        s2, _, term = task.step(s, a, rng)
        obs.append(Transition(s, a, s2))
        s = task.initial_state() if term else s2
    model = TabularTransitionModel.from_task(task)
    check_factor(SurpriseIndexFactor(resamples=50),
                 [TransitionEvidence(obs[:5], model), TransitionEvidence(obs, model)])
    x = rng.normal(size=40)
    check_factor(GaussianSurpriseFactor(), GaussianPredictionEvidence(x, x * 0, x * 0 + 1))


def test_docs_parameter_tables_match_the_declarations() -> None:
    docs = DOCS.read_text(encoding="utf-8")
    assert SurpriseIndexFactor.params.markdown() in docs
    assert GaussianSurpriseFactor.params.markdown() in docs
    assert ObservationSurpriseFactor.params.markdown() in docs
    # the Gaussian factor's parameters are the transition factor's first ones
    assert SurpriseIndexFactor.params.names[:len(GaussianSurpriseFactor.params)] == \
        GaussianSurpriseFactor.params.names
