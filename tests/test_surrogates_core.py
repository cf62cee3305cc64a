"""famsec_core.surrogates: validation, scaling, domain, model file; and the contract every
installed surrogate plugin must meet (determinism, save/load, domain flag, bad input)."""

from __future__ import annotations

import json
import re
from collections.abc import Mapping
from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core.errors import EvidenceError, ParameterError, StoreError
from famsec_core.input_errors import InputStoreError
from famsec_core.surrogates import (
    COMMON_PARAMS,
    FORMAT_VERSION,
    FeatureDomain,
    Standardizer,
    SurrogateTemplate,
    ensemble_members,
    load_surrogate,
    read_model_file,
    validate_training_data,
)

NAMES = ("a", "b")


def smooth_mean(X: np.ndarray) -> np.ndarray:
    return 1000.0 * np.sin(np.pi * X[:, 0]) + 400.0 * X[:, 1]


def smooth_std(X: np.ndarray) -> np.ndarray:
    return 200.0 + 150.0 * X[:, 0] * X[:, 1]


def design(n: int, seed: int = 0) -> np.ndarray:
    from scipy.stats import qmc

    return qmc.Halton(2, seed=seed).random(n)


class LinearSurrogate(SurrogateTemplate):
    """A least-squares plane: exercises the template without any plugin."""

    name = "linear-test"
    min_tasks = 3
    params = COMMON_PARAMS

    def _fit_payload(self, Z, y_mean, y_std):
        A = np.column_stack([Z, np.ones(len(Z))])
        return {"mean": np.linalg.lstsq(A, y_mean, rcond=None)[0],
                "std": np.linalg.lstsq(A, y_std, rcond=None)[0]}

    def _build(self, payload: Mapping[str, Any]):
        return {k: np.array(payload[k]) for k in ("mean", "std")}

    def _predict_standardised(self, model, Z):
        A = np.column_stack([Z, np.ones(len(Z))])
        spread = 0.01 + 0.1 * np.abs(Z).sum(axis=1)
        return A @ model["mean"], spread, A @ model["std"], spread


def fitted_linear(**params: Any) -> LinearSurrogate:
    X = design(30)
    return LinearSurrogate(**params).fit(
        X, 3.0 * X[:, 0] - X[:, 1], 1.0 + X[:, 1], NAMES,
        metadata={"reward_range": (-10.0, 10.0), "trusted_solver": {"name": "t"}})


# --------------------------------------------------------------------------- validation


@pytest.mark.parametrize(("mutate", "message"), [
    (lambda X, m, s, n: (X[:, :1], m, s, n), "2 feature names"),
    (lambda X, m, s, n: (X, m, s, ("a",)), "1 feature names"),
    (lambda X, m, s, n: (X, m, s, ("a", "a")), "unique"),
    (lambda X, m, s, n: (X, m, s, ("a", "")), "non-empty"),
    (lambda X, m, s, n: (X[:2], m[:2], s[:2], n), "at least 3 training tasks; got 2"),
    (lambda X, m, s, n: (X, m[:-1], s, n), "one of each per task"),
    (lambda X, m, s, n: (np.where(np.arange(20)[:, None] == 4, np.nan, X), m, s, n),
     "feature 'a' of training task 4 is nan"),
    (lambda X, m, s, n: (X, np.where(np.arange(20) == 7, np.inf, m), s, n),
     "mean target of training task 7 is inf"),
    (lambda X, m, s, n: (X, m, np.where(np.arange(20) == 2, np.nan, s), n),
     "std target of training task 2 is nan"),
    (lambda X, m, s, n: (X, m, np.where(np.arange(20) == 3, -0.5, s), n),
     "std target of training task 3 is -0.5"),
    (lambda X, m, s, n: (X, np.full(20, 5.0), s, n), "all 20 mean targets equal 5.0"),
    (lambda X, m, s, n: (X, m, np.full(20, 0.0), n), "all 20 std targets equal 0.0"),
    (lambda X, m, s, n: (np.ones((20, 2)), m, s, n), "every feature"),
    (lambda X, m, s, n: (X[:, 0], m, s, n), "2-D array"),
])
def test_bad_training_data_is_named_before_fitting(mutate, message):
    X = design(20)
    args = mutate(X, smooth_mean(X), smooth_std(X), NAMES)
    with pytest.raises(EvidenceError, match=re.escape(message)):
        validate_training_data(*args, min_tasks=3)
    with pytest.raises(EvidenceError, match=re.escape(message)):
        LinearSurrogate().fit(*args)


def test_unknown_metadata_key_is_rejected():
    X = design(10)
    with pytest.raises(ParameterError, match="unknown metadata key.*colour"):
        LinearSurrogate().fit(X, smooth_mean(X), smooth_std(X), NAMES, metadata={"colour": 1})


def test_unfitted_surrogate_refuses_to_predict_or_save(tmp_path):
    with pytest.raises(EvidenceError, match="not fitted"):
        LinearSurrogate().predict(np.zeros((1, 2)))
    with pytest.raises(EvidenceError, match="not fitted"):
        LinearSurrogate().save(str(tmp_path / "m.json"))


def test_query_shape_and_values_are_checked():
    s = fitted_linear()
    with pytest.raises(EvidenceError, match="queries need 2 features"):
        s.predict(np.zeros((3, 3)))
    with pytest.raises(EvidenceError, match="feature 'b' of query 1 is nan"):
        s.predict([[0.1, 0.2], [0.3, np.nan]])
    assert s.predict([0.5, 0.5]).mean.shape == (1,)  # a single row may be 1-D


def test_predict_features_checks_names():
    s = fitted_linear()
    a = s.predict_features({"b": 0.2, "a": 0.4})
    b = s.predict([[0.4, 0.2]])
    assert np.array_equal(a.mean, b.mean)
    assert np.array_equal(s.predict_features(fc.Features(NAMES, [0.4, 0.2])).mean, b.mean)
    with pytest.raises(EvidenceError, match="missing b; unexpected c"):
        s.predict_features({"a": 0.1, "c": 0.2})


# --------------------------------------------------------------------------- scaling, domain


@settings(max_examples=30)
@given(st.lists(st.floats(-1e6, 1e6), min_size=2, max_size=30))
def test_standardizer_round_trips(values):
    arr = np.array(values)[:, None]
    sc = Standardizer.fit(arr)
    np.testing.assert_allclose(sc.inverse(sc.transform(arr)), arr, rtol=1e-9, atol=1e-6)
    assert Standardizer.from_json(json.loads(json.dumps(sc.to_json()))) == sc


def test_standardizer_constant_column_gets_unit_scale():
    sc = Standardizer.fit(np.array([[3.0, 1.0], [3.0, 2.0]]))
    assert sc.scale[0] == 1.0 and np.all(sc.transform([[3.0, 1.5]])[0] == [0.0, 0.0])


def test_feature_domain_tolerance_and_constant_features():
    dom = FeatureDomain(("p", "n"), [0.0, 13.0], [1.0, 13.0], 0.05)
    inside, reasons = dom.check(np.array([[1.04, 13.0], [-0.049, 13.5], [1.06, 13.0],
                                          [0.5, 14.0]]))
    assert inside.tolist() == [True, True, False, False]
    assert reasons[0] == [] and "p = 1.06 is outside" in reasons[2][0]
    assert "n = 14" in reasons[3][0]


def test_domain_flags_range_and_uncertainty():
    s = fitted_linear()
    p = s.predict([[0.5, 0.5], [1.3, 0.5]])
    assert p.in_domain.tolist() == [True, False]
    assert p.reasons[0] == "" and "a = 1.3 is outside" in p.reasons[1]
    # The linear model's sd grows with |z|; a tiny threshold flags even inside the range.
    tight = fitted_linear(uncertainty_threshold=1e-4)
    q = tight.predict([[0.5, 0.5]])
    assert not q.in_domain[0] and "exceeds 0.0001 x the reward range" in q.reasons[0]


def test_ensemble_members_are_seeded():
    a = ensemble_members(10, 4, 3, True)
    b = ensemble_members(10, 4, 3, True)
    assert all(np.array_equal(x[0], y[0]) and x[1] == y[1] for x, y in zip(a, b, strict=True))
    assert len({m[1] for m in a}) == 4
    assert all(np.array_equal(r, np.arange(10)) for r, _ in ensemble_members(10, 3, 0, False))


# --------------------------------------------------------------------------- model file


def test_save_load_round_trip_and_metadata(tmp_path):
    s = fitted_linear(seed=3)
    path = tmp_path / "m.json"
    s.save(str(path))
    r = LinearSurrogate.load(str(path), expect_features=NAMES)
    X = design(7, seed=5)
    assert r.predict(X) == s.predict(X)
    assert r.options == s.options
    meta = r.metadata
    assert meta.reward_range.low == -10.0 and meta.reward_range.high == 10.0
    assert meta.trusted_solver == {"name": "t"} and meta.n_train == 30
    assert "numpy" in meta.versions and "python" in meta.versions
    doc = json.loads(path.read_text())
    assert doc["format"] == "famsec-surrogate" and doc["format_version"] == FORMAT_VERSION
    assert len(doc["sha256"]) == 64


def _rewrite(path, edit):
    doc = json.loads(path.read_text())
    edit(doc)
    path.write_text(json.dumps(doc))


def test_tampered_file_is_refused(tmp_path):
    path = tmp_path / "m.json"
    fitted_linear().save(str(path))

    def bump(doc):
        doc["content"]["payload"]["mean"][0] += 1e-9
    _rewrite(path, bump)
    with pytest.raises(InputStoreError) as err:
        LinearSurrogate.load(str(path))
    assert (err.value.path, err.value.field) == (str(path), "sha256")


def test_other_format_version_is_refused(tmp_path):
    path = tmp_path / "m.json"
    fitted_linear().save(str(path))
    _rewrite(path, lambda d: d.update(format_version=FORMAT_VERSION + 1))
    with pytest.raises(InputStoreError) as err:
        read_model_file(path)
    assert (err.value.path, err.value.field) == (str(path), "format_version")


def test_other_feature_names_are_refused(tmp_path):
    path = tmp_path / "m.json"
    fitted_linear().save(str(path))
    with pytest.raises(EvidenceError, match="missing c; unexpected b"):
        LinearSurrogate.load(str(path), expect_features=("a", "c"))


def test_foreign_and_missing_files_are_refused(tmp_path):
    with pytest.raises(StoreError, match="does not exist"):
        read_model_file(tmp_path / "nope.json")
    for name, content, line, field in (("x.json", b'{"hello": 1}', None, "format"),
                                       ("y.json", b"\x80\x04pickle", None, None),
                                       ("z.json", b'{"format":\n', 2, None),
                                       ("w.json", b"[1]", None, None)):
        (tmp_path / name).write_bytes(content)
        with pytest.raises(InputStoreError) as err:
            read_model_file(tmp_path / name)
        assert (err.value.path, err.value.line, err.value.field) == (
            str(tmp_path / name), line, field)


def test_file_of_another_surrogate_or_version_is_refused(tmp_path, monkeypatch):
    path = tmp_path / "m.json"
    fitted_linear().save(str(path))

    class Other(LinearSurrogate):
        name = "other-test"
    with pytest.raises(StoreError, match="holds a 'linear-test' surrogate"):
        Other.load(str(path))
    monkeypatch.setattr(LinearSurrogate, "version", "2")
    with pytest.raises(StoreError, match="version 1; this one is version 2"):
        LinearSurrogate.load(str(path))


# --------------------------------------------------------------------------- every plugin

#: Small, fast settings for the contract tests (defaults are tested in each plugin).
FAST = {"gp": {"n_restarts": 0}, "xgboost": {"n_members": 3, "n_estimators": 60},
        "mlp": {"n_members": 2, "max_iter": 150, "hidden": "8,8,8"}}


@pytest.fixture(scope="module")
def training():
    X = design(40, seed=1)
    rng = np.random.default_rng(0)
    return X, smooth_mean(X) + rng.normal(0, 10, 40), smooth_std(X) + rng.normal(0, 3, 40)


@pytest.fixture(scope="module", params=sorted(FAST))
def plugin_fit(request, training):
    registry = fc.get_registry()
    if request.param not in registry.names("surrogate"):
        pytest.skip(f"surrogate plugin {request.param!r} is not installed")
    X, m, s = training
    meta = {"reward_range": (-1500.0, 2500.0)}

    def make():
        return fc.create("surrogate", request.param, seed=11, **FAST[request.param])
    return make, make().fit(X, m, s, NAMES, metadata=meta), make().fit(X, m, s, NAMES,
                                                                        metadata=meta)


def test_plugin_is_deterministic_for_a_seed(plugin_fit):
    _, a, b = plugin_fit
    X = design(25, seed=9)
    assert a.predict(X) == b.predict(X)


def test_plugin_save_load_identical(plugin_fit, tmp_path):
    _, a, _ = plugin_fit
    path = tmp_path / f"{a.name}.json"
    a.save(str(path))
    r = load_surrogate(path, expect_features=NAMES)
    assert type(r) is type(a)
    X = np.vstack([design(25, seed=9), [[2.0, -1.0]]])
    assert r.predict(X) == a.predict(X)
    assert "pickle" not in path.read_text()[:200]


def test_plugin_domain_flag(plugin_fit):
    _, a, _ = plugin_fit
    inside = a.predict(0.1 + 0.8 * design(20, seed=4))
    assert inside.in_domain.all(), inside.reasons
    outside = a.predict([[1.5, 0.5], [0.5, -0.4], [-2.0, 3.0]])
    assert not outside.in_domain.any()
    assert all("outside the training range" in r for r in outside.reasons)


def test_plugin_prediction_fields(plugin_fit):
    _, a, _ = plugin_fit
    p = a.predict(design(10, seed=2))
    for arr in (p.mean, p.std, p.mean_sd, p.std_sd):
        assert arr.shape == (10,) and np.all(np.isfinite(arr))
    assert np.all(p.std >= 0) and np.all(p.mean_sd >= 0) and np.all(p.std_sd >= 0)


def test_plugin_rejects_bad_input_before_fitting(plugin_fit, training):
    make, _, _ = plugin_fit
    X, m, s = training
    with pytest.raises(EvidenceError, match="std target of training task 0 is -1.0"):
        make().fit(X, m, np.concatenate([[-1.0], s[1:]]), NAMES)
    with pytest.raises(EvidenceError, match="training tasks; got 2"):
        make().fit(X[:2], m[:2], s[:2], NAMES)


def test_plugin_passes_the_conformance_checker(plugin_fit):
    from famsec_core.testing import check_surrogate

    _, a, _ = plugin_fit
    check_surrogate(type(a), params=FAST[a.name], metadata={"reward_range": (-100.0, 200.0)})


def test_docs_parameter_tables_match_the_declarations():
    from pathlib import Path

    docs = (Path(__file__).resolve().parents[1] / "docs" / "surrogates.md").read_text()
    registry = fc.get_registry()
    for name in sorted(FAST):
        if name in registry.names("surrogate"):
            table = registry.get("surrogate", name).params.markdown()
            assert table in docs, f"docs/surrogates.md lacks the current {name} table"
