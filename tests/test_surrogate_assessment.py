"""Assessments against a saved surrogate, predict_trusted, and the `famsec surrogate` /
`famsec assess` commands."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

import famsec_core as fc
import famsec_core.plugins as plugins_mod
from famsec_core.assessment import (
    Assessment,
    AssessmentFileError,
    Candidate,
    ComponentChoice,
    FactorChoice,
    SurrogateTrusted,
)
from famsec_core.cli import main
from famsec_core.datasets import build_dataset
from famsec_core.errors import ParameterError
from famsec_core.store import ResultStore
from famsec_core.testing import CoinTask
from famsec_core.trusted_prediction import predict_trusted
from famsec_core.values import OUT_OF_DOMAIN, SelfConfidenceReport

_spec = importlib.util.spec_from_file_location(
    "famsec_test_datasets_helpers", Path(__file__).with_name("test_datasets.py"))
_helpers = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(_helpers)
RiskSolver = _helpers.RiskSolver

pytestmark = pytest.mark.skipif(
    not {"gp", "xgboost", "mlp"} <= set(fc.get_registry().names("surrogate"))
    or "x_Q" not in {e.component.factor_kind for e in fc.get_registry().entries("factor")},
    reason="needs the surrogate and factor plugins")


@pytest.fixture(scope="module")
def registry():
    reg = plugins_mod.load_registry(warn=False)
    reg.add(CoinTask)
    reg.add(RiskSolver)
    return reg


@pytest.fixture(autouse=True)
def _use_registry(registry, monkeypatch):
    monkeypatch.setattr(plugins_mod, "_default", registry)


@pytest.fixture(scope="module")
def coin_gp(registry):
    # Seed 3: with the per-episode streams, seed 2's coin flips left the GP's sd of the
    # predicted std at p = 0.5 at 1.17, above the 5%-of-r domain threshold (1.0); seeds
    # 3-7 give an in-domain fit, as seed 2 did before.
    ds = build_dataset("toy-coin", "risk-test", ["p=0.1:0.9"], points=16, episodes=60,
                       seed=3, workers=1, registry=registry)
    return ds, ds.fit(fc.create("surrogate", "gp", n_restarts=0))


@pytest.fixture(scope="module")
def risk_gp(registry):
    ds = build_dataset("toy-coin", "risk-test", ["p=0.2:0.8", "solver.risk=0.2:1"],
                       points=5, method="grid", episodes=60, seed=2, workers=1,
                       registry=registry)
    return ds, ds.fit(fc.create("surrogate", "gp", n_restarts=0))


def saved(surrogate, folder: Path, name: str = "gp.json") -> Path:
    path = folder / name
    surrogate.save(str(path))
    return path


@pytest.fixture(scope="module")
def coin_gp_file(coin_gp, tmp_path_factory):
    return saved(coin_gp[1], tmp_path_factory.mktemp("surrogate"))


def assess(path, task=None, solver=None, *, episodes, seed, factors=None, inputs=None,
           task_name="toy-coin", solver_name="risk-test"):
    """The candidate's report of a one-candidate assessment against the surrogate file."""
    result = Assessment(
        task=ComponentChoice(task_name, task or {}),
        candidates=(Candidate("candidate", solver_name, solver or {}),),
        trusted=SurrogateTrusted(path, inputs or {}), factors=factors or {},
        episodes=episodes, seed=seed).run(workers=1, progress=False)
    return result.annotated_report()


def test_report_has_x_q_and_x_o_with_drilldown(coin_gp, coin_gp_file):
    ds, _ = coin_gp
    rep = assess(coin_gp_file, {"p": 0.5}, episodes=80, seed=1)
    assert {f.kind for f in rep.factors} == {"x_Q", "x_O"}
    xq = rep["x_Q"]
    s = xq.inputs["surrogate"]
    assert s["name"] == "gp" and s["in_domain"] and s["inputs"]["p"] == 0.5
    assert s["file"] == str(coin_gp_file)
    for key in ("predicted_mean", "predicted_std", "mean_sd", "std_sd"):
        assert np.isfinite(s[key])
    assert abs(s["predicted_mean"]) < 5.0 and 7.0 < s["predicted_std"] < 13.0
    assert xq.inputs["trusted"]["mean"] == s["predicted_mean"]
    assert xq.inputs["reward_range"]["low"] == ds.reward_range.low
    assert xq.inputs["candidate_run"]["n"] == 80
    assert xq.inputs["candidate_run"]["outcomes"]["won"] > 0
    assert xq.interval is not None and xq.interval.low <= xq.value <= xq.interval.high
    assert "surrogate's predictive uncertainty" in xq.interval.method
    assert not xq.flags
    # Candidate = the trusted solver: about as capable.
    assert 0.8 < xq.value < 1.2
    assert any(n.startswith("reward range for x_Q: r_L = -10") for n in rep.notes)
    again = SelfConfidenceReport.from_json(json.loads(rep.dumps()))
    assert again["x_Q"].value == xq.value


def test_interval_combines_surrogate_and_sampling_uncertainty(coin_gp_file):
    args = dict(episodes=80, seed=1)
    both = assess(coin_gp_file, {"p": 0.5}, {"risk": 0.6}, **args)["x_Q"]
    only_c = assess(coin_gp_file, {"p": 0.5}, {"risk": 0.6}, **args, factors={
        "x_Q": FactorChoice(params={"surrogate_uncertainty": False})})["x_Q"]
    assert both.value == only_c.value
    assert (both.interval.high - both.interval.low) > (only_c.interval.high - only_c.interval.low)


def test_out_of_domain_task_is_flagged(coin_gp_file):
    rep = assess(coin_gp_file, {"p": 0.5, "stake": 30.0}, episodes=20, seed=1)
    xq = rep["x_Q"]
    assert not xq.inputs["surrogate"]["in_domain"]
    domain = [f for f in xq.flags if f.code == OUT_OF_DOMAIN]
    assert len(domain) == 1  # the factor's own flag is replaced, not repeated
    assert domain[0].message.startswith("surrogate out of domain: ")
    assert "stake = 30" in domain[0].message
    assert [f.code for f in rep.flags] == [OUT_OF_DOMAIN]
    assert "outside the surrogate's training domain" in rep.flags[0].message
    assert "out of domain" in rep.table()
    assert f"warning: {rep.flags[0].message}" in rep.table().splitlines()
    assert SelfConfidenceReport.from_json(json.loads(rep.dumps())).flags == rep.flags


def test_solver_inputs_come_from_candidate_or_override(risk_gp):
    _, gp = risk_gp
    a = predict_trusted(gp, CoinTask(p=0.5), RiskSolver(risk=0.4))
    assert a.solver_inputs == {"risk": 0.4} and a.features.as_dict()["solver.risk"] == 0.4
    b = predict_trusted(gp, CoinTask(p=0.5), RiskSolver(risk=0.4), {"risk": 0.9})
    assert b.solver_inputs == {"risk": 0.9} and b.prediction.mean[0] != a.prediction.mean[0]
    with pytest.raises(ParameterError, match="not inputs of this surrogate"):
        predict_trusted(gp, CoinTask(p=0.5), RiskSolver(), {"depth": 3})
    with pytest.raises(ParameterError, match="give it"):
        predict_trusted(gp, CoinTask(p=0.5), None)


def test_bad_requests_fail_before_simulating(coin_gp_file, tmp_path, monkeypatch):
    import famsec_core.engine as engine

    monkeypatch.setattr(engine, "simulate", lambda *a, **k: pytest.fail("simulated"))
    with pytest.raises(AssessmentFileError, match="factors.x_Q.params.bogus: .* has no "
                                                  "parameter 'bogus'"):
        assess(coin_gp_file, episodes=5, seed=0, factors={"x_Q": FactorChoice(
            params={"bogus": 1})})
    with pytest.raises(AssessmentFileError, match="trusted.solver_inputs: solver input"):
        assess(coin_gp_file, episodes=5, seed=0, inputs={"depth": 3})
    bare = fc.create("surrogate", "gp", n_restarts=0).fit(
        np.linspace(0, 1, 8)[:, None], np.linspace(-5, 5, 8), np.full(8, 2.0) + np.arange(8),
        ["p"])
    with pytest.raises(AssessmentFileError, match="without a reward range"):
        assess(saved(bare, tmp_path), episodes=5, seed=0)


# --------------------------------------------------------------------------- CLI


def _run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def test_cli_dataset_fit_show_assess(tmp_path, capsys):
    d, m = tmp_path / "d.npz", tmp_path / "m.json"
    code, out, err = _run(capsys, "surrogate", "dataset", "--task", "toy-coin", "-t",
                          "stake=10", "--solver", "risk-test", "--vary", "p=0.1:0.9",
                          "--points", 12, "--episodes", 40, "--seed", 1, "--out", d,
                          "--store", tmp_path / "store")
    assert code == 0, err
    assert "12 tasks x 40 episodes" in out and d.exists()
    for name, extra in (("gp", ["-p", "n_restarts=0"]),
                        ("xgboost", ["-p", "n_members=3", "-p", "n_estimators=40"]),
                        ("mlp", ["-p", "n_members=2", "-p", "max_iter=100"])):
        code, out, err = _run(capsys, "surrogate", "fit", "--surrogate", name, "--dataset", d,
                              "--out", tmp_path / f"{name}.json", *extra, "--json")
        assert code == 0, err
        summary = json.loads(out)
        assert summary["n_train"] == 12 and summary["reward_range"]["low"] == -10.0
    (tmp_path / "gp.json").rename(m)
    code, out, _ = _run(capsys, "surrogate", "show", m)
    assert code == 0 and "reward range: r_L = -10, r_H = 10" in out and "risk-test" in out
    code, out, err = _run(capsys, "assess", "--surrogate", m, "--task", "toy-coin", "-t",
                          "p=0.4", "--solver", "risk-test", "--episodes", 30, "--seed", 2,
                          "--no-store")
    assert code == 0, err
    assert "x_Q" in out and "x_O" in out and "trusted (predicted)" in out
    code, out, err = _run(capsys, "assess", "--surrogate", m, "--task", "toy-coin", "-t",
                          "p=0.4", "--solver", "risk-test", "--episodes", 30, "--seed", 2,
                          "--no-store", "--json", "-F", "x_Q:resamples=200")
    assert code == 0, err
    doc = json.loads(out)
    xq = next(f for f in doc["factors"] if f["kind"] == "x_Q")
    assert xq["inputs"]["surrogate"]["in_domain"] is True and xq["params"]["resamples"] == 200
    code, out, err = _run(capsys, "assess", "--surrogate", m, "--task", "toy-coin", "-t",
                          "p=0.4", "--solver", "risk-test", "--episodes", 30, "--seed", 2,
                          "--factor", "solver-quality-empirical", "-F",
                          "solver-quality-empirical:bins=10", "--toml")
    assert code == 0, err
    from famsec_core.assessment import loads

    declared = loads(out)
    assert declared.trusted == SurrogateTrusted(m)
    assert declared.factors == {"x_Q": FactorChoice("solver-quality-empirical",
                                                    {"bins": 10})}
    assert (declared.episodes, declared.seed) == (30, 2)
    code, _, err = _run(capsys, "assess", "--surrogate", m, "--task", "toy-coin",
                        "--solver", "risk-test", "--episodes", 5, "--seed", 0, "--factor",
                        "x_M")
    assert code == 2 and "famsec assess computes x_Q and x_O" in err
    code, out, _ = _run(capsys, "surrogate", "describe", "mlp")
    assert code == 0 and "`hidden`" in out


@pytest.mark.parametrize(("argv", "message"), [
    (["surrogate", "fit", "--surrogate", "gpp", "--dataset", "{d}", "--out", "{o}"],
     "did you mean 'gp'"),
    (["surrogate", "fit", "--surrogate", "gp", "--dataset", "{d}", "--out", "{o}", "-p",
      "bogus=1"], "has no parameter 'bogus'"),
    (["surrogate", "fit", "--surrogate", "gp", "--dataset", "{o}", "--out", "{o}"],
     "name the same file"),  # the one check of every command's paths (cli.paths)
    (["surrogate", "dataset", "--task", "toy-coin", "--solver", "risk-test", "--vary",
      "p=0:2", "--points", "4", "--episodes", "5", "--out", "{o}"], "got 2.0"),
    (["surrogate", "dataset", "--task", "toy-coin", "--solver", "risk-test", "--vary",
      "p", "--points", "4", "--episodes", "5", "--out", "{o}"], "cannot read axis"),
    (["assess", "--surrogate", "{t}", "--task", "toy-coin", "--solver", "risk-test",
      "--episodes", "5", "--seed", "0"], "modified since it was written"),
    (["assess", "--surrogate", "{d}", "--task", "toy-coin", "--solver", "risk-test",
      "--episodes", "5", "--seed", "0"], "expected a famsec surrogate model file"),
    (["assess", "--surrogate", "{m}", "--task", "toy-coin", "--solver", "risk-test",
      "--episodes", "5", "--seed", "0", "-F", "x_Q:resamples=lots"], "cannot parse 'lots'"),
    (["assess", "--surrogate", "{m}", "--task", "toy-coin", "--solver", "risk-test",
      "--episodes", "5", "--seed", "0", "--solver-input", "risk=high"], "is not a number"),
])
def test_cli_errors_are_one_line(tmp_path, capsys, coin_gp, argv, message):
    ds, gp = coin_gp
    d, m, t, o = (tmp_path / n for n in ("d.npz", "m.json", "t.json", "o.json"))
    ds.save(d)
    gp.save(str(m))
    doc = json.loads(m.read_text())
    doc["content"]["metadata"]["reward_range"]["high"] = 99.0
    t.write_text(json.dumps(doc))
    code, _out, err = _run(capsys, *(a.format(d=d, m=m, t=t, o=o) for a in argv))
    assert code == 2
    assert err.startswith("famsec: error:") and message in err and err.count("\n") == 1


# --------------------------------------------------------------------------- experiment 3


@pytest.mark.slow
@pytest.mark.parametrize("surrogate", ["gp", "xgboost", "mlp"])
def test_experiment_3_x_q_at_quarter_and_three_quarters(surrogate, monkeypatch, tmp_path):
    """Paper scale: trusted MCTS depth 8 (1000 iterations, e = 1000), 250 episodes."""
    monkeypatch.setattr(plugins_mod, "_default", None)
    reg = fc.get_registry()
    if "vip-escort" not in reg.names("task") or "mcts" not in reg.names("solver"):
        pytest.skip("needs the vip-escort and mcts plugins")
    task = {"discount": 0.95, "rwd_exit": 2000.0, "rwd_caught": -2000.0, "rwd_sense": -100.0}
    mcts = {"iterations": 1000, "exploration": 1000.0}
    ds = build_dataset("vip-escort", "mcts", ["p_trans=0:1"], points=64, episodes=250,
                       seed=0, task_params=task, solver_params={"depth": 8, **mcts},
                       store=ResultStore())
    path = saved(ds.fit(fc.create("surrogate", surrogate)), tmp_path)
    for p in (0.25, 0.75):
        for depth in (3, 1):
            rep = assess(path, {"p_trans": p, **task}, {"depth": depth, **mcts},
                         episodes=250, seed=1, task_name="vip-escort", solver_name="mcts")
            xq = rep["x_Q"]
            assert xq.inputs["surrogate"]["in_domain"], xq.flags
            assert 0 < xq.value < 2 and xq.interval.low <= xq.value <= xq.interval.high


def test_adaptive_counts_against_a_surrogate_give_the_fixed_count_report(coin_gp_file):
    # The report reuses the last batch's x_Q and surrogate prediction: the same numbers,
    # drill-down and flags as a fixed-count run of the episodes the batches stopped at.
    import attrs

    from famsec_core.assessment import AdaptiveEpisodes
    from famsec_core.assessment.adaptive import EPISODE_CAP

    declared = Assessment(task=ComponentChoice("toy-coin", {"p": 0.5}),
                          candidates=(Candidate("candidate", "risk-test", {"risk": 0.6}),),
                          trusted=SurrogateTrusted(coin_gp_file), episodes=10, seed=1)
    adaptive = declared.run(workers=1, progress=False, store=None,
                            adaptive=AdaptiveEpisodes(1e-4, batch=20, cap=60))
    assert (adaptive.adaptive.episodes, adaptive.adaptive.stopped_by) == (60, "cap")
    fixed = attrs.evolve(declared, episodes=60).run(workers=1, progress=False, store=None)
    a, f = adaptive["candidate"]["x_Q"], fixed["candidate"]["x_Q"]
    assert (a.value, a.interval) == (f.value, f.interval)
    assert {k: v for k, v in a.inputs.items() if k != "adaptive"} == f.inputs
    assert [x for x in a.flags if x.code != EPISODE_CAP] == list(f.flags)
    assert [t.run for t in adaptive.trusted] == [t.run for t in fixed.trusted]
    assert adaptive.candidates[0].report.flags == fixed.candidates[0].report.flags
