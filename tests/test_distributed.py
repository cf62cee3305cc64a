"""famsec on a dask cluster: a real LocalCluster (2 worker processes, no dashboard) gives
the samples, the factor values and the datasets of local runs; the store, the errors, the
commands, and a worker killed mid-sweep."""

from __future__ import annotations

import json
import os
import signal
import threading
import time

import attrs
import numpy as np
import pytest

import famsec_core as fc
from famsec_core import scheduler as sched
from famsec_core.assessment import load
from famsec_core.assessment.result import AssessmentResult
from famsec_core.assessment.run import run_assessment
from famsec_core.cli import main
from famsec_core.cluster_runs import ClusterRun, chunks_per_setting, run_on_cluster
from famsec_core.datasets import build_dataset
from famsec_core.engine import SimulationRequest, simulate, simulate_many
from famsec_core.errors import ParameterError
from famsec_core.extras import MissingExtraError
from famsec_core.progress import Progress
from famsec_core.store import ResultStore

pytestmark = pytest.mark.usefixtures("dask_client")

ORIGINAL = {"network": "original", "p_trans": 0.8, "discount": 0.95, "rwd_exit": 2000.0,
            "rwd_caught": -2000.0, "rwd_sense": -100.0, "max_steps": 100}
EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "examples", "assessments",
                       "mcts-vs-value-iteration.toml")


def _mcts(depth: int = 3, iterations: int = 100) -> fc.Solver:
    return fc.create("solver", "mcts", depth=depth, iterations=iterations, exploration=2000.0)


def _task(**kw: object) -> fc.Task:
    return fc.create("task", "vip-escort", **{**ORIGINAL, **kw})


def _same_runs(a: fc.RewardDistribution, b: fc.RewardDistribution) -> None:
    np.testing.assert_array_equal(a.samples, b.samples)
    assert [r.outcome for r in a.episodes] == [r.outcome for r in b.episodes]
    assert [r.steps for r in a.episodes] == [r.steps for r in b.episodes]


def test_simulation_matches_a_local_run(dask_client):
    task, solver = _task(), _mcts()
    local = simulate(task, solver, episodes=60, seed=7, workers=1, progress=False)
    remote = simulate(task, solver, episodes=60, seed=7, scheduler=dask_client,
                      progress=False)
    _same_runs(local, remote)
    prov = remote.provenance
    assert prov["start_method"] == "dask" and prov["workers"] == 2
    assert prov["chunks"]["worker"] == chunks_per_setting(1, 60, 2) == 8
    assert prov["scheduler"] == dask_client.scheduler.address


def test_seeds_travel_in_the_tasks_not_in_dask_keys(dask_client):
    """Identical arguments but the seed give different runs (each its local twin); two
    identical requests give one result (computed once, as the store would serve it)."""
    task, solver = _task(), _mcts(depth=2, iterations=50)
    reqs = [SimulationRequest(task, solver, 20, s) for s in (1, 2, 1)]
    seen: list[int] = []
    out = simulate_many(reqs, scheduler=dask_client, progress=False,
                        on_result=lambda i, _d: seen.append(i))
    assert sorted(seen) == [0, 1, 2]
    for r, dist in zip(reqs, out, strict=True):
        _same_runs(dist, simulate(task, solver, episodes=20, seed=r.seed, workers=1,
                                  progress=False))
    assert not np.array_equal(out[0].samples, out[1].samples)
    assert out[2] is out[0]


def _small_sweep() -> fc.Assessment:
    a = load(EXAMPLE)
    cands = attrs.evolve(a.candidates[0], params={"iterations": 150, "exploration": 2000.0})
    return attrs.evolve(a, episodes=30, candidates=(cands,),
                        sweep=attrs.evolve(a.sweep, grid={"solver.depth": [1, 3, 6]}))


def _factor_values(result: object) -> list[tuple[str, str, float]]:
    return [(c.label, f.kind, f.value) for c in result.candidates  # type: ignore[attr-defined]
            for f in c.report.factors]


def test_sweep_gives_the_factor_values_of_a_local_run(dask_client):
    a = _small_sweep()
    local = run_assessment(a, workers=1, progress=False)
    labels: list[str] = []
    remote = run_assessment(a, scheduler=dask_client, progress=False, on_run=labels.append)
    assert _factor_values(remote) == _factor_values(local)
    assert len(labels) == len(local.candidates) + len(local.trusted)
    for c_local, c_remote in zip(local.candidates, remote.candidates, strict=True):
        _same_runs(c_local.run, c_remote.run)
    assert remote.reward_range == local.reward_range


def test_adaptive_counts_reach_the_count_of_a_local_run(dask_client):
    # Each batch's runs go to the cluster together, as episodes first .. first + B - 1.
    from famsec_core.assessment import AdaptiveEpisodes

    swept = _small_sweep()
    a = attrs.evolve(swept, sweep=attrs.evolve(swept.sweep, grid={"solver.depth": [3]}))
    rule = AdaptiveEpisodes(1e-4, batch=10, cap=30)
    local = run_assessment(a, workers=1, progress=False, adaptive=rule)
    remote = run_assessment(a, scheduler=dask_client, progress=False, adaptive=rule)
    assert remote.adaptive == local.adaptive
    assert remote.adaptive.episodes == 30 and remote.adaptive.stopped_by == "cap"
    assert _factor_values(remote) == _factor_values(local)
    for c_local, c_remote in zip(local.candidates, remote.candidates, strict=True):
        _same_runs(c_local.run, c_remote.run)


def test_dataset_matches_a_local_build(dask_client):
    kw = {"points": 6, "episodes": 12, "seed": 3, "task_params": {
        k: v for k, v in ORIGINAL.items() if k != "p_trans"},
        "solver_params": {"depth": 2, "iterations": 60, "exploration": 2000.0}}
    local = build_dataset("vip-escort", "mcts", ["p_trans=0.2:1"], workers=1, **kw)
    ticks: list[int] = []
    remote = build_dataset("vip-escort", "mcts", ["p_trans=0.2:1"], scheduler=dask_client,
                           progress=lambda done, total: ticks.append(done), **kw)
    np.testing.assert_array_equal(local.X, remote.X)
    np.testing.assert_array_equal(local.samples, remote.samples)
    np.testing.assert_array_equal(local.outcome_counts, remote.outcome_counts)
    assert ticks[-1] == 6


def test_the_client_writes_the_store_and_a_batch_resumes(dask_client, tmp_path):
    store = ResultStore(tmp_path / "store")
    task = _task()
    reqs = [SimulationRequest(task, _mcts(depth=d, iterations=60), 16, 0) for d in (1, 2, 3)]
    first = simulate_many(reqs[:2], scheduler=dask_client, store=store, progress=False)
    assert [d.provenance["store"]["hit"] for d in first] == [False, False]
    again = simulate_many(reqs, scheduler=dask_client, store=store, progress=False)
    assert [d.provenance["store"]["hit"] for d in again] == [True, True, False]
    for a, b in zip(first, again[:2], strict=True):
        _same_runs(a, b)
    local = simulate(task, reqs[2].solver, episodes=16, seed=0, workers=1, progress=False)
    _same_runs(again[2], local)


def test_a_worker_with_other_code_stops_the_run(dask_client):
    task, solver = _task(), _mcts(depth=1, iterations=20)
    run = ClusterRun(task, solver, 4, 0, 100, False, {"famsec_core": "0+other"})
    with pytest.raises(sched.SchedulerError, match="other code"):
        run_on_cluster(dask_client, [run], bar=Progress(4, False),
                       on_done=lambda *a: None)


def test_a_scheduler_excludes_workers_and_bad_values_stop_first(dask_client):
    task, solver = _task(), _mcts()
    with pytest.raises(ParameterError, match="without workers"):
        simulate(task, solver, episodes=2, seed=0, workers=2, scheduler=dask_client)
    for bad in ("local:0", "local:x", "", "tcp://a b"):
        with pytest.raises(ParameterError, match="scheduler"):
            simulate(task, solver, episodes=2, seed=0, scheduler=bad)
    with pytest.raises(ParameterError, match="distributed.Client"):
        simulate(task, solver, episodes=2, seed=0, scheduler=3)


def test_without_dask_the_scheduler_names_the_extra(monkeypatch):
    monkeypatch.setattr(sched, "require_extra", _missing)
    with pytest.raises(MissingExtraError, match=r"famsec\[dask\]"):
        simulate(_task(), _mcts(), episodes=2, seed=0, scheduler="local:2")
    monkeypatch.setenv(sched.SCHEDULER_ENV, "local:2")
    assert _cli(["simulate", *_SIM, "--no-store"]) == 2


def _missing(extra: str, purpose: str) -> None:
    raise MissingExtraError(extra, purpose, ("distributed",))


def test_an_address_that_does_not_answer_stops_after_a_bounded_wait(monkeypatch, capsys):
    monkeypatch.setattr(sched, "CONNECT_TIMEOUT_S", 1.0)
    t0 = time.perf_counter()
    code = _cli(["simulate", *_SIM, "--no-store", "--scheduler", "tcp://127.0.0.1:9"])
    assert code == 2 and time.perf_counter() - t0 < 30
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("famsec: error: --scheduler 'tcp://127.0.0.1:9'")
    assert "no dask scheduler answered within 1 s" in err[0]


_SIM = ["--task", "vip-escort", *[a for k, v in ORIGINAL.items() for a in ("-t", f"{k}={v}")],
        "--solver", "mcts", "-s", "depth=2", "-s", "iterations=50", "--episodes", "24",
        "--seed", "5"]


def _cli(argv: list[str]) -> int:
    return main(argv)


def test_cli_scheduler_gives_the_numbers_of_workers(dask_client, capsys, monkeypatch):
    monkeypatch.delenv(sched.SCHEDULER_ENV, raising=False)
    assert _cli(["simulate", *_SIM, "--no-store", "--workers", "1", "--json"]) == 0
    local = json.loads(capsys.readouterr().out)
    address = dask_client.scheduler.address
    assert _cli(["simulate", *_SIM, "--no-store", "--scheduler", address, "--json"]) == 0
    remote = json.loads(capsys.readouterr().out)
    assert remote["samples"] == local["samples"] and remote["start_method"] == "dask"
    monkeypatch.setenv(sched.SCHEDULER_ENV, address)
    assert _cli(["simulate", *_SIM, "--no-store", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["start_method"] == "dask"
    # --workers wins over the environment.
    assert _cli(["simulate", *_SIM, "--no-store", "--workers", "1", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["start_method"] == "in-process"


def test_cli_workers_and_scheduler_are_exclusive(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["simulate", *_SIM, "--workers", "2", "--scheduler", "local:1"])
    assert exc.value.code == 2
    assert "not allowed with argument" in capsys.readouterr().err


@pytest.mark.slow
def test_cli_local_cluster_is_started_and_shut_down(capsys):
    assert _cli(["simulate", *_SIM, "--no-store", "--scheduler", "local:2", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["start_method"] == "dask" and out["workers"] == 2


@pytest.mark.slow
def test_a_worker_killed_mid_sweep_is_retried_and_the_result_is_the_same(dask_client):
    a = attrs.evolve(_small_sweep(), episodes=60)
    local = run_assessment(a, workers=1, progress=False)
    pids = list(dask_client.run(os.getpid).values())
    killed = threading.Event()

    def kill_one(_label: str) -> None:
        if not killed.is_set():
            killed.set()
            os.kill(pids[0], signal.SIGKILL)

    remote = run_assessment(a, scheduler=dask_client, progress=False, on_run=kill_one)
    assert killed.is_set()
    assert _factor_values(remote) == _factor_values(local)
    for c_local, c_remote in zip(local.candidates, remote.candidates, strict=True):
        _same_runs(c_local.run, c_remote.run)
    dask_client.wait_for_workers(2, timeout=60)


class _Elsewhere(fc.Solver):
    """A solver whose module exists only in this process (not on the workers)."""

    name = "only-here"
    params = fc.ParamSpec(())

    def solve(self, task, seed):  # pragma: no cover - never reached on a worker
        raise AssertionError


def test_a_worker_without_the_solver_says_so(dask_client, monkeypatch):
    import sys
    import types

    module = types.ModuleType("famsec_not_on_the_workers")
    module._Elsewhere = _Elsewhere  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, module.__name__, module)
    monkeypatch.setattr(_Elsewhere, "__module__", module.__name__)
    with pytest.raises(sched.SchedulerError, match="cannot load the task or solver"):
        simulate(_task(), _Elsewhere(), episodes=4, seed=0, scheduler=dask_client,
                 progress=False)


def _raise_plugin_error() -> None:
    raise fc.PluginError("solver 'x' broke its contract", plugin="x", component="solver 'x'")


def test_an_error_in_a_worker_comes_back_as_itself(dask_client):
    import sys

    import cloudpickle

    module = sys.modules[__name__]
    cloudpickle.register_pickle_by_value(module)  # the workers cannot import this file
    try:
        _expect_plugin_error(dask_client)
    finally:
        cloudpickle.unregister_pickle_by_value(module)


def _expect_plugin_error(dask_client):
    with pytest.raises(fc.PluginError, match="broke its contract") as exc:
        dask_client.submit(_raise_plugin_error, pure=False).result()
    assert exc.value.plugin == "x"


def test_cli_run_and_mission_give_the_numbers_of_local_runs(dask_client, tmp_path, capsys):
    path = tmp_path / "sweep.toml"
    small = _small_sweep()
    small = attrs.evolve(small, sweep=attrs.evolve(small.sweep, grid={"solver.depth": [1, 3]}))
    path.write_text(small.to_toml(), encoding="utf-8")
    address = dask_client.scheduler.address
    outs = []
    for how in (["--workers", "1"], ["--scheduler", address]):
        assert main(["run", str(path), "--no-store", "--quiet", "--json", *how]) == 0
        outs.append(AssessmentResult.from_json(json.loads(capsys.readouterr().out)))
    assert _factor_values(outs[0]) == _factor_values(outs[1])
    reports = []
    for how in (["--workers", "1"], ["--scheduler", address]):
        assert main(["mission", "--task", "vip-escort", "--solver", "mcts", "-s", "depth=2",
                     "-s", "iterations=50", "--trusted-solver", "value-iteration",
                     "--episodes", "20", "--no-store", "--json", *how]) == 0
        doc = json.loads(capsys.readouterr().out)
        reports.append([(f["kind"], f["value"]) for f in doc["factors"]])
    assert reports[0] == reports[1] and {k for k, _ in reports[0]} >= {"x_Q", "x_O"}


@pytest.mark.slow
def test_an_experiment_of_the_paper_gives_the_numbers_of_a_local_run(dask_client):
    from famsec_paper.experiments import run_experiment

    local = run_experiment("1", "smoke", workers=1)
    remote = run_experiment("1", "smoke", scheduler=dask_client)
    assert [(s.label, s.x_q.value, s.x_o.value) for s in local.settings] == \
        [(s.label, s.x_q.value, s.x_o.value) for s in remote.settings]


@pytest.mark.slow
def test_a_surrogate_experiment_gives_the_numbers_of_a_local_run(dask_client):
    from famsec_paper.experiments import run_experiment

    local = run_experiment("3", "smoke", workers=1)
    remote = run_experiment("3", "smoke", scheduler=dask_client)
    np.testing.assert_array_equal(local.dataset.samples, remote.dataset.samples)
    assert _factor_values(local.result) == _factor_values(remote.result)


def test_episodes_from_a_start_on_the_cluster_match_a_local_run(dask_client):
    from famsec_core.testing import ChainTask, EpsilonSolver
    from famsec_core.values import EpisodeStart

    task, solver = ChainTask(length=8), EpsilonSolver(epsilon=0.3, batch=True)
    begin = EpisodeStart(4, steps=10)
    local = simulate(task, solver, episodes=40, seed=3, workers=1, record=True,
                     progress=False, begin=begin)
    (remote,) = simulate_many([SimulationRequest(task, solver, 40, 3, True, begin=begin)],
                              scheduler=dask_client, progress=False)
    assert remote.table == local.table and remote.provenance["begin"] == begin.to_json()
    assert remote.provenance["path"] == "python"
    assert all(s[0] == 4 for s in (r.states for r in remote.episodes))
