"""The example plugin: found through its entry point, conformant, and assessed with x_O."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from importlib import metadata

import numpy as np
import pytest
from famsec_bandit import BanditTask, EpsilonGreedySolver

import famsec_core as fc
from famsec_core.engine import simulate
from famsec_core.testing import check_solver, check_task

DIST = "famsec-example-bandit"


def test_entry_point_is_installed() -> None:
    (ep,) = [e for e in metadata.entry_points(group="famsec") if e.name == "bandit"]
    assert ep.value == "famsec_bandit.plugin"
    assert ep.dist is not None and ep.dist.name == DIST


def test_registry_finds_the_components_with_their_distribution() -> None:
    reg = fc.get_registry()
    for kind, name, cls in (("task", "bandit", BanditTask),
                            ("solver", "epsilon-greedy", EpsilonGreedySolver)):
        entry = reg.entry(kind, name)
        assert entry.component is cls
        assert (entry.plugin, entry.distribution) == ("bandit", DIST)
        assert entry.version == metadata.version(DIST)
    assert not [f for f in reg.failures if f.plugin == "bandit"]


def test_famsec_plugins_json_lists_it() -> None:
    # Only this plugin is loaded, to keep the subprocess fast; the in-process registry
    # test above shows it next to every built-in.
    others = {e.name for e in metadata.entry_points(group="famsec")} - {"bandit"}
    env = {**os.environ, "FAMSEC_DISABLE_PLUGINS": ",".join(sorted(others))}
    out = subprocess.run([sys.executable, "-m", "famsec_core.cli", "plugins", "--json"],
                         capture_output=True, text=True, env=env, timeout=120, check=True)
    rows = {(r["kind"], r["name"]): r for r in json.loads(out.stdout)}
    for key in (("task", "bandit"), ("solver", "epsilon-greedy")):
        row = rows[key]
        assert (row["plugin"], row["distribution"]) == ("bandit", DIST)
        assert row["version"] == metadata.version(DIST)


@pytest.mark.parametrize("params", [{}, {"probs": "0.1,0.5,0.9", "pulls": 4},
                                    {"probs": (0.0, 1.0), "pulls": 1, "win": 3.0,
                                     "loss": 0.5}])
def test_task_conforms(params: dict[str, object]) -> None:
    check_task(BanditTask(**params))


@pytest.mark.parametrize("epsilon", [0.0, 0.25, 1.0])
def test_solver_conforms(epsilon: float) -> None:
    check_solver(EpsilonGreedySolver(epsilon=epsilon), BanditTask(probs="0.2,0.6,0.5"),
                 episodes=6)


def test_solver_conforms_on_a_builtin_tabular_task() -> None:
    names = fc.get_registry().names("task")
    others = [n for n in names if n != "bandit"]
    if not others:
        pytest.skip("no other task installed")
    task = fc.create("task", others[0])
    if task.tabular() is None:
        pytest.skip(f"task {others[0]!r} has no tabular export")
    check_solver(EpsilonGreedySolver(epsilon=0.1), task, episodes=2, max_steps=10)


def test_tabular_export() -> None:
    task = BanditTask(probs=(0.25, 0.75), pulls=3, win=2.0, loss=-1.0)
    mdp = task.tabular()
    mdp.check()
    assert (mdp.n_states, mdp.n_actions) == (4, 2)
    np.testing.assert_allclose(mdp.expected_reward()[:3],
                               [[0.25 * 2 - 0.75, 0.75 * 2 - 0.25]] * 3)
    assert mdp.terminal.tolist() == [False, False, False, True]
    assert mdp.row(3, 1)[0].tolist() == [3]


def _xo(samples: np.ndarray, theta: float) -> float:
    """x_O by UPM/LPM (Aitken et al. 2016), written out independently of the factor plugin."""
    upm = np.mean(np.maximum(samples - theta, 0))
    lpm = np.mean(np.maximum(theta - samples, 0))
    if lpm == 0:
        return 1.0
    if upm == 0:
        return -1.0
    rho = upm / lpm
    return float((rho - 1) / (rho + 1))


@pytest.mark.parametrize(("probs", "sign"), [("0.3,0.7", 1), ("0.1,0.35", -1)])
def test_outcome_assessment_of_simulated_rewards(probs: str, sign: int) -> None:
    reg = fc.get_registry()
    if not reg.factors_of("x_O"):
        pytest.skip("no x_O factor installed (the outcome-assessment plugin)")
    task = fc.create("task", "bandit", probs=probs, pulls=10)
    solver = fc.create("solver", "epsilon-greedy", epsilon=0.1)
    dist = simulate(task, solver, episodes=400, seed=11, workers=1, progress=False)
    assert dist.n == 400 and dist.provenance["seed"] == 11
    result = fc.create("factor", "x_O", theta=0.0).assess(fc.OutcomeEvidence(dist))
    assert result.kind == "x_O"
    assert result.value == pytest.approx(_xo(dist.samples, 0.0), abs=1e-12)
    assert math.copysign(1, result.value) == sign
    assert result.label


def test_greedy_earns_the_best_arm_mean() -> None:
    task = BanditTask(probs="0.3,0.7", pulls=10)
    dist = simulate(task, EpsilonGreedySolver(), episodes=2000, seed=3, workers=1,
                    progress=False)
    assert dist.mean == pytest.approx(10 * (0.7 - 0.3), abs=0.3)
    assert set(dist.outcome_counts()) == {"done"}


def test_simulation_independent_of_workers_and_path() -> None:
    task = BanditTask(probs="0.4,0.6,0.5", pulls=8)
    solver = EpsilonGreedySolver(epsilon=0.3)
    one = simulate(task, solver, episodes=64, seed=5, workers=1, progress=False)
    two = simulate(task, solver, episodes=64, seed=5, workers=2, progress=False)
    assert np.array_equal(one.samples, two.samples)

    class PythonOnly(EpsilonGreedySolver):
        def run_episodes(self, task, seeds, max_steps, record):  # type: ignore[no-untyped-def]
            return None

    stepped = simulate(task, PythonOnly(epsilon=0.3), episodes=64, seed=5, workers=1,
                       progress=False)
    assert np.array_equal(one.samples, stepped.samples)


@pytest.mark.parametrize(("params", "match"), [
    ({"probs": "0.5"}, "needs 2 to 32 arms; got 1"),
    ({"probs": "0.5,abc"}, "arm probabilities must be numbers"),
    ({"probs": (0.5, 1.5)}, r"arm 1 has win probability 1.5; expected a number in \[0, 1\]"),
    ({"probs": (0.5, float("nan"))}, "arm 1 has win probability nan"),
    ({"pulls": 0}, r"parameter 'pulls': got 0; expected an integer in \[1, 10000\]"),
    ({"discount": 1.0}, r"parameter 'discount': got 1.0"),
    ({"arms": 3}, r"has no parameter 'arms'"),
])
def test_bad_parameters(params: dict[str, object], match: str) -> None:
    with pytest.raises(fc.ParameterError, match=match):
        BanditTask(**params)


def test_cli_style_parameters() -> None:
    spec = BanditTask.params
    values = spec.parse_assignments(["probs=0.2, 0.9", "pulls=5", "win=2"], owner="task")
    task = BanditTask(**values)
    assert task.probs == (0.2, 0.9) and task.config()["params"]["probs"] == [0.2, 0.9]
    with pytest.raises(fc.ParameterError, match="action 2 is not an arm"):
        task.step(0, 2, np.random.default_rng(0))


def test_unsupported_task_is_refused() -> None:
    class NoTable(BanditTask):
        name = "no-table"

        def tabular(self):  # type: ignore[no-untyped-def]
            return None

    solver = EpsilonGreedySolver()
    assert not solver.supports(NoTable())
    with pytest.raises(fc.ParameterError, match="needs a task with a tabular export"):
        solver.solve(NoTable(), 0)


def test_property_suites() -> None:
    from famsec_core.testing import (
        check_param_properties,
        check_solver_properties,
        check_task_properties,
    )

    task = BanditTask(probs="0.2,0.6,0.5", pulls=5)
    check_task_properties(task)
    check_solver_properties(EpsilonGreedySolver(epsilon=0.3), task)
    report = check_param_properties(BanditTask)
    assert "generating 'probs'" in {r.property for r in report.results if r.status == "skipped"}
    check_param_properties(EpsilonGreedySolver)
