"""famsec_core.datasets: inputs, simulation through the engine, NPZ files."""

from __future__ import annotations

import json
import zipfile

import numpy as np
import pytest

import famsec_core as fc
from famsec_core.components import Policy, Solver
from famsec_core.datasets import Dataset, build_dataset, point_seed
from famsec_core.errors import ParameterError, StoreError
from famsec_core.input_errors import InputStoreError
from famsec_core.params import Param, ParamSpec
from famsec_core.registry import Registry
from famsec_core.store import ResultStore
from famsec_core.surrogates import SurrogateInputs
from famsec_core.testing import CoinTask


class _Risky(Policy):
    def __init__(self, risk):
        self.risk = risk

    def act(self, state, rng):
        return 0 if rng.random() < self.risk else 1


class RiskSolver(Solver):
    """Gambles with probability ``risk``."""

    name = "risk-test"
    summary = "gambles with probability risk"
    params = ParamSpec((Param("risk", float, 1.0, "probability of gambling", low=0.0,
                              high=1.0),
                        Param("rounds", int, 1, "unused integer", low=1)))

    def solve(self, task, seed):
        return _Risky(self.options["risk"])


@pytest.fixture
def registry():
    reg = Registry()
    reg.add(CoinTask)
    reg.add(RiskSolver)
    return reg


def coin_dataset(registry, **kw):
    args = dict(points=8, episodes=40, seed=3, method="sobol", workers=1, registry=registry)
    args.update(kw)
    return build_dataset("toy-coin", "risk-test", ["p=0.1:0.9"], **args)


# --------------------------------------------------------------------------- point seeds


def test_point_seeds_differ_and_are_stable():
    seeds = [point_seed(7, i) for i in range(50)]
    assert len(set(seeds)) == 50 and seeds == [point_seed(7, i) for i in range(50)]


# --------------------------------------------------------------------------- building


def test_build_dataset_on_a_tiny_task(registry):
    ds = coin_dataset(registry)
    assert ds.feature_names == ("p", "stake") and ds.X.shape == (8, 2)
    assert ds.samples.shape == (8, 40)
    np.testing.assert_array_equal(ds.X[:, 0], ds.design[:, 0])
    assert ds.reward_range.low == -10.0 and ds.reward_range.high == 10.0
    # The mean tracks 20 p - 10 within Monte-Carlo error (4 sd of a 40-episode mean).
    assert np.all(np.abs(ds.mean - (20 * ds.design[:, 0] - 10)) < 4 * 20 / np.sqrt(40))
    np.testing.assert_allclose(ds.std, ds.samples.std(axis=1, ddof=1))
    assert ds.outcome_labels[:3] == ("won", "lost", "safe")
    assert ds.outcome_counts.sum(axis=1).tolist() == [40] * 8
    assert ds.solver["params"]["risk"] == 1.0
    assert ds.task["params"]["p"] == {"varied": [0.1, 0.9], "log": False}
    assert ds.provenance["seed"] == 3 and "numpy" in ds.provenance["versions"]


def test_same_seed_same_dataset_and_store_reuse(registry, tmp_path):
    store = ResultStore(tmp_path / "store")
    a = coin_dataset(registry, store=store)
    assert all(k is not None for k in a.provenance["store_keys"])
    n_entries = len(store.keys("distributions"))
    b = coin_dataset(registry, store=store)
    assert np.array_equal(a.samples, b.samples)
    assert len(store.keys("distributions")) == n_entries == 8
    c = coin_dataset(registry, seed=4)
    assert not np.array_equal(a.samples, c.samples)


def test_solver_axis_becomes_a_prefixed_input(registry):
    ds = build_dataset("toy-coin", "risk-test", ["p=0.2:0.8", "solver.risk=0:1"], points=3,
                       episodes=30, method="grid", workers=1, registry=registry,
                       task_params={"stake": 5.0})
    assert ds.feature_names == ("p", "stake", "solver.risk") and ds.n == 9
    np.testing.assert_array_equal(ds.X[:, 2], ds.design[:, 1])
    assert ds.inputs == SurrogateInputs(("p", "stake"), (), ("risk",))
    assert ds.reward_range.high == 5.0


def test_varied_parameter_missing_from_features_is_prefixed(registry):
    class Bare(CoinTask):
        name = "bare-test"

        def features(self):
            raise NotImplementedError

    registry.add(Bare)
    ds = build_dataset("bare-test", "risk-test", ["p=0.2:0.8"], points=4, episodes=10,
                       workers=1, registry=registry)
    assert ds.feature_names == ("task.p",)
    t = Bare(p=0.3)
    assert ds.inputs.features(t, {}).as_dict() == {"task.p": 0.3}


@pytest.mark.parametrize(("kwargs", "message"), [
    ({"axes": ["q=0:1"]}, "has no parameter 'q'"),
    ({"axes": ["stak=0:1"]}, r"has no parameter 'stak' to vary \(parameters: p, stake\); "
                             r"did you mean 'stake'\?$"),
    ({"axes": ["p=0:2"]}, "parameter 'p': got 2.0"),
    ({"axes": ["p=0:1", "p=0:1"]}, "given twice"),
    ({"axes": ["p=0:1"], "task_params": {"p": 0.5}}, "both varied and fixed"),
    ({"axes": []}, "at least one varied parameter"),
    ({"axes": ["p=0:1"], "episodes": 1}, "episodes 1 must be an integer >= 2"),
    ({"axes": ["p=0:1"], "solver_params": {"risk": 3.0}}, "parameter 'risk': got 3.0"),
    ({"axes": ["p=0:1"], "seed": -1}, "seed -1"),
])
def test_bad_builds_fail_before_simulating(registry, kwargs, message, monkeypatch):
    import famsec_core.engine as engine

    monkeypatch.setattr(engine, "simulate", lambda *a, **k: pytest.fail("simulated"))
    args = dict(points=4, episodes=10, workers=1, registry=registry)
    axes = kwargs.pop("axes")
    args.update(kwargs)
    with pytest.raises(ParameterError, match=message):
        build_dataset("toy-coin", "risk-test", axes, **args)


# --------------------------------------------------------------------------- files


def test_save_load_round_trip_without_pickle(registry, tmp_path):
    ds = coin_dataset(registry)
    path = ds.save(tmp_path / "d.npz")
    with zipfile.ZipFile(path) as z:
        assert sorted(z.namelist()) == sorted(f"{k}.npy" for k in (
            "X", "samples", "mean", "std", "design", "seeds", "outcome_counts", "metadata"))
    back = Dataset.load(path)
    for name in ("X", "samples", "design", "seeds", "outcome_counts", "mean", "std"):
        assert np.array_equal(getattr(back, name), getattr(ds, name)), name
    assert back.feature_names == ds.feature_names and back.axes == ds.axes
    assert back.inputs == ds.inputs and back.reward_range == ds.reward_range
    assert back.metadata_json() == json.loads(json.dumps(ds.metadata_json()))


def test_bad_dataset_files_are_refused(tmp_path):
    with pytest.raises(StoreError, match="does not exist"):
        Dataset.load(tmp_path / "none.npz")
    (tmp_path / "x.npz").write_text("hello")
    np.savez(tmp_path / "y.npz", X=np.zeros(3))
    np.save(tmp_path / "a.npy", np.zeros(3))
    np.savez(tmp_path / "z.npz", metadata=np.array('{"format": "other"}'))
    np.savez(tmp_path / "v.npz", metadata=np.array(
        '{"format": "famsec-dataset", "format_version": 99}'))
    for name, field in (("x.npz", None), ("y.npz", "metadata"), ("a.npy", None),
                        ("z.npz", "metadata.format"), ("v.npz", "metadata.format_version")):
        with pytest.raises(InputStoreError) as err:
            Dataset.load(tmp_path / name)
        assert (err.value.path, err.value.field) == (str(tmp_path / name), field)


def test_surrogate_fits_on_a_dataset_and_records_its_metadata(registry):
    if "gp" not in fc.get_registry().names("surrogate"):
        pytest.skip("gp surrogate not installed")
    # Seed 4: with the per-episode streams, seed 3 draws 1 win in 40 flips at p = 0.19
    # (a 0.2% event), which leaves the GP's sd of the predicted std at p = 0.5 above the
    # 5%-of-r domain threshold; seeds 4-8 give an in-domain fit, as seed 3 did before.
    ds = coin_dataset(registry, points=12, seed=4)
    gp = ds.fit(fc.create("surrogate", "gp", n_restarts=0), path="d.npz")
    meta = gp.metadata
    assert meta.reward_range == ds.reward_range
    assert meta.inputs == ds.inputs.to_json() and meta.dataset["path"] == "d.npz"
    assert meta.trusted_solver["name"] == "risk-test"
    p = gp.predict_features(ds.inputs.features(CoinTask(p=0.5), {}))
    assert abs(p.mean[0]) < 6.0 and p.in_domain[0]
    assert not gp.predict_features(ds.inputs.features(CoinTask(p=0.5, stake=20.0), {})
                                   ).in_domain[0]


def test_vip_escort_with_mcts_dataset():
    reg = fc.get_registry()
    if not {"mcts"} <= set(reg.names("solver")) or "vip-escort" not in reg.names("task"):
        pytest.skip("vip-escort and mcts plugins not installed")
    ds = build_dataset("vip-escort", "mcts", ["p_trans=0:1"], points=4, episodes=6, seed=1,
                       method="grid", workers=1,
                       task_params={"discount": 0.95, "rwd_sense": -100.0},
                       solver_params={"depth": 3, "iterations": 20, "exploration": 1000.0})
    assert ds.feature_names[0] == "p_trans" and ds.n == 4
    np.testing.assert_allclose(ds.X[:, 0], [0, 1 / 3, 2 / 3, 1])
    assert set(ds.outcome_labels) >= {"exit", "caught", "timeout"}
    assert ds.reward_range.low >= -2000.0 - 100 * 100 and ds.reward_range.high <= 2000.0
