"""The CLI's exit statuses (docs/cli.md), each through the real ``famsec`` entry point.

0 success; 1 a check that ran and failed; 2 bad input; 3 a bug in a plugin (a component
breaking its contract), reported as one line naming the plugin and the component.
"""

from __future__ import annotations

import os
import pickle
import subprocess
import sys
import textwrap
import types
from pathlib import Path
from typing import Any

import numpy as np
import pytest

import famsec_core
from famsec_core import (
    Factor,
    FactorResult,
    OutcomeEvidence,
    ParameterError,
    PluginError,
    Policy,
    Solver,
    Task,
    chunk_runner,
    hookimpl,
    load_registry,
)
from famsec_core.cli import EXIT_BAD_INPUT, EXIT_BUG, EXIT_FAILED, EXIT_OK, main
from famsec_core.engine import simulate
from famsec_core.plugins import DISABLE_ENV, ENTRY_POINT_GROUP

ROOT = Path(__file__).resolve().parents[1]


class Line(Task):
    name = "line"
    summary = "three steps to the end"
    n_actions = 2
    discount = 0.9
    max_steps = 5

    def initial_state(self) -> int:
        return 0

    def step(self, state: Any, action: int, rng: np.random.Generator) -> tuple[Any, float, bool]:
        return state + 1, 1.0, state + 1 >= 3

    def is_terminal(self, state: Any) -> bool:
        return state >= 3


class ShortStep(Line):
    name = "short-step"
    summary = "step returns two values, not three"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> Any:
        return state + 1, 1.0


class _Const(Policy):
    def __init__(self, action: Any) -> None:
        self.action = action

    def act(self, state: Any, rng: np.random.Generator) -> Any:
        return self.action


class Good(Solver):
    name = "good"
    summary = "always action 0"

    def solve(self, task: Task, seed: int) -> Policy:
        return _Const(np.int64(0))


class NotAPolicy(Solver):
    name = "not-a-policy"
    summary = "solve returns a number"

    def solve(self, task: Task, seed: int) -> Any:
        return 42


class FloatAction(Solver):
    name = "float-action"
    summary = "its policy picks action 1.0"

    def solve(self, task: Task, seed: int) -> Policy:
        return _Const(1.0)


class OutOfRange(Solver):
    name = "out-of-range"
    summary = "its policy picks action 7"

    def solve(self, task: Task, seed: int) -> Policy:
        return _Const(7)


class Crashing(Solver):
    name = "crashing"
    summary = "solve divides by zero"

    def solve(self, task: Task, seed: int) -> Policy:
        return _Const(1 // 0)


class Refusing(Solver):
    name = "refusing"
    summary = "refuses every task with a ParameterError"

    def solve(self, task: Task, seed: int) -> Policy:
        raise ParameterError(f"{self.label()} refuses {task.label()}")


class Miscounting(Good):
    name = "miscounting"
    summary = "run_episodes returns no records"

    def run_episodes(self, task: Task, seeds: Any, max_steps: int, record: bool) -> list[Any]:
        return []


class BrokenFactor(Factor):
    name = "broken-outcome"
    summary = "x_O that looks up a key that is not there"
    factor_kind = "x_O"
    evidence = OutcomeEvidence

    def compute(self, evidence: OutcomeEvidence) -> FactorResult:
        return {}["UPM"]


def _explode(args: Any) -> int:
    raise RuntimeError("the command forgot its file")


def _hook(kind: str, *components: Any) -> Any:
    @hookimpl
    def hook(registry: Any) -> None:
        for c in components:
            registry.add(c)
    hook.__name__ = f"famsec_register_{kind}s"
    return hook


@hookimpl
def famsec_register_commands(registry: Any) -> None:
    registry.add_command("explode", lambda p: None, _explode, help="raises RuntimeError")


def _kit() -> types.ModuleType:
    mod = types.ModuleType("fake_broken_kit")
    mod.famsec_register_tasks = _hook("task", Line, ShortStep)
    mod.famsec_register_solvers = _hook("solver", Good, NotAPolicy, FloatAction, OutOfRange,
                                        Crashing, Refusing, Miscounting)
    mod.famsec_register_factors = _hook("factor", BrokenFactor)
    mod.famsec_register_commands = famsec_register_commands
    return mod


@pytest.fixture
def kit(monkeypatch: pytest.MonkeyPatch) -> famsec_core.Registry:
    """The process-wide registry holds only the plugin 'broken-kit'."""
    reg = load_registry(entry_points=False, plugins=[("broken-kit", _kit())], warn=False)
    assert reg.failures == []
    monkeypatch.setattr(famsec_core.plugins, "_default", reg)
    monkeypatch.delenv("FAMSEC_DEBUG", raising=False)
    return reg


def _run(capsys: pytest.CaptureFixture[str], *argv: str) -> tuple[int, str, str]:
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def _simulate(task: str, solver: str) -> list[str]:
    return ["simulate", "--task", task, "--solver", solver, "--episodes", "3", "--seed", "0",
            "--workers", "1", "--no-store"]


def _one_line(err: str) -> str:
    assert err.count("\n") == 1 and err.startswith("famsec: error: "), err
    assert "Traceback" not in err
    return err


def test_success_is_0(kit: Any, capsys: pytest.CaptureFixture[str]) -> None:
    code, out, err = _run(capsys, *_simulate("line", "good"))
    assert (code, err) == (EXIT_OK, "") and "3 episodes" in out


@pytest.mark.parametrize(("solver", "task", "words"), [
    ("not-a-policy", "line", ["solver 'not-a-policy': solve() returned int; expected a "
                              "famsec Policy"]),
    ("float-action", "line", ["solver 'float-action': its policy (_Const) chose action 1.0 "
                              "on state 0", "integer actions 0..1"]),
    ("out-of-range", "line", ["solver 'out-of-range': its policy (_Const) chose action 7"]),
    ("crashing", "line", ["solver 'crashing': solve() raised ZeroDivisionError: integer "
                          "division or modulo by zero"]),
    ("good", "short-step", ["task 'short-step': step(state, action, rng) in state 0 failed: "
                            "ValueError: not enough values to unpack",
                            "it must return (next_state, reward, terminal)"]),
    ("miscounting", "line", ["solver 'miscounting': run_episodes() returned 0 records for "
                             "3 seeds"]),
])
def test_a_component_breaking_its_contract_is_3_naming_the_plugin(
        kit: Any, capsys: pytest.CaptureFixture[str], solver: str, task: str,
        words: list[str]) -> None:
    code, out, err = _run(capsys, *_simulate(task, solver))
    assert code == EXIT_BUG and out == ""
    assert _one_line(err).startswith("famsec: error: plugin 'broken-kit': ")
    for w in words:
        assert w in err
    assert "FAMSEC_DEBUG=1" in err


def test_solve_command_checks_the_policy_too(kit: Any, capsys: Any) -> None:
    code, _, err = _run(capsys, "solve", "--task", "line", "--solver", "not-a-policy")
    assert code == EXIT_BUG and "solve() returned int" in _one_line(err)


def test_a_broken_factor_and_a_broken_command_are_3(kit: Any, capsys: Any,
                                                     tmp_path: Path) -> None:
    samples = tmp_path / "rewards.txt"
    samples.write_text("1\n2\n-1\n")
    code, _, err = _run(capsys, "factor", "broken-outcome", "--samples", str(samples))
    assert code == EXIT_BUG
    assert "plugin 'broken-kit': factor 'broken-outcome': compute() raised KeyError: 'UPM'" \
        in _one_line(err)
    code, _, err = _run(capsys, "explode")
    assert code == EXIT_BUG
    assert _one_line(err).startswith("famsec: error: plugin 'broken-kit': unexpected "
                                     "RuntimeError: the command forgot its file (in ")
    assert f"{_explode.__module__}._explode)" in err


def test_bad_input_is_2(kit: Any, capsys: Any) -> None:
    code, _, err = _run(capsys, *_simulate("line", "refusing"))
    assert code == EXIT_BAD_INPUT
    assert _one_line(err) == "famsec: error: solver 'refusing' refuses task 'line'\n"
    code, _, err = _run(capsys, *_simulate("line", "good")[:-1], "--episodes", "zero")
    assert code == EXIT_BAD_INPUT and "--episodes 'zero' is not an integer" in _one_line(err)
    code, _, err = _run(capsys, "simulate", "--task", "line", "-t", "width=3", "--solver",
                        "good", "--episodes", "1", "--seed", "0")
    assert code == EXIT_BAD_INPUT and "width" in _one_line(err)
    with pytest.raises(SystemExit) as usage:  # argparse: a usage line and status 2
        main(["simulate", "--no-such-option"])
    assert usage.value.code == EXIT_BAD_INPUT
    assert "famsec simulate: error: " in capsys.readouterr().err


def test_a_failed_check_is_1(monkeypatch: pytest.MonkeyPatch, capsys: Any) -> None:
    def famsec_register_tasks(registry: Any) -> None:
        raise RuntimeError("cannot reach the map server")

    reg = load_registry(entry_points=False, warn=False, plugins=[
        ("good", _kit()), ("raising", types.SimpleNamespace(
            famsec_register_tasks=hookimpl(famsec_register_tasks)))])
    monkeypatch.setattr(famsec_core.plugins, "_default", reg)
    code, out, err = _run(capsys, "plugins", "--strict")
    assert code == EXIT_FAILED and "line" in out
    assert "plugin 'raising' failed to register" in err
    assert _run(capsys, "plugins")[0] == EXIT_OK


def test_debug_shows_the_traceback(kit: Any, capsys: Any,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    for argv, env in ((["--traceback", *_simulate("line", "crashing")], None),
                      (_simulate("line", "crashing"), "1")):
        if env:
            monkeypatch.setenv("FAMSEC_DEBUG", env)
        code, _, err = _run(capsys, *argv)
        assert code == EXIT_BUG
        assert "Traceback (most recent call last)" in err and "ZeroDivisionError" in err
        assert err.splitlines()[-1].startswith("famsec: error: plugin 'broken-kit'")
        assert "FAMSEC_DEBUG=1" not in err


def test_the_engine_raises_a_plugin_error_with_its_origin(kit: Any) -> None:
    with pytest.raises(PluginError) as info:
        simulate(Line(), Crashing(), episodes=2, seed=0, workers=1)
    exc = info.value
    assert (exc.plugin, exc.distribution, exc.component) == ("broken-kit", None,
                                                             "solver 'crashing'")
    assert isinstance(exc.__cause__, ZeroDivisionError)
    back = pickle.loads(pickle.dumps(exc))  # it crosses from worker processes intact
    assert (str(back), back.plugin, back.component) == (str(exc), "broken-kit",
                                                        "solver 'crashing'")


class _BreaksInWorkers(Policy):
    parent = os.getpid()

    def act(self, state: Any, rng: np.random.Generator) -> int:
        return 0 if os.getpid() == self.parent else -1


class BreaksInWorkers(Solver):
    name = "breaks-in-workers"

    def solve(self, task: Task, seed: int) -> Policy:
        return _BreaksInWorkers()


def test_a_contract_broken_in_a_worker_process_is_reported_the_same(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("FAMSEC_START_METHOD", "fork")
    reg = load_registry(entry_points=False, warn=False, plugins=[
        ("worker-kit", types.SimpleNamespace(
            famsec_register_tasks=_hook("task", Line),
            famsec_register_solvers=_hook("solver", BreaksInWorkers)))])
    monkeypatch.setattr(famsec_core.plugins, "_default", reg)
    # Without stealing every chunk of the pool runs in a worker: the parent could take all
    # of them (chunks of this task are shorter than a thread's turn at the interpreter).
    submit_all = chunk_runner._Runner.submit_all
    monkeypatch.setattr(chunk_runner._Runner, "submit_all",
                        lambda self, ex, job, ranges, steal=False: submit_all(self, ex, job,
                                                                               ranges))
    with pytest.raises(PluginError, match=r"^plugin 'worker-kit': solver 'breaks-in-workers': "
                       r"its policy \(_BreaksInWorkers\) chose action -1") as info:
        simulate(Line(), BreaksInWorkers(), episodes=400, seed=0, workers=2)
    assert info.value.plugin == "worker-kit"


# -- through the console script, with an installed-looking distribution ------------------

FAKE_PLUGIN = '''
import numpy as np
from famsec_core import Policy, Solver, Task, hookimpl

class Line(Task):
    name = "fake-line"
    n_actions = 1
    discount = 0.9
    max_steps = 3
    def initial_state(self):
        return 0
    def step(self, state, action, rng):
        return state + 1, 1.0, state + 1 >= 3
    def is_terminal(self, state):
        return state >= 3

class Crashing(Solver):
    name = "fake-crashing"
    def solve(self, task, seed):
        raise KeyError("policy table")

@hookimpl
def famsec_register_tasks(registry):
    registry.add(Line)

@hookimpl
def famsec_register_solvers(registry):
    registry.add(Crashing)
'''


def test_console_script_names_plugin_and_distribution(tmp_path: Path) -> None:
    (tmp_path / "fake_crash_plugin.py").write_text(textwrap.dedent(FAKE_PLUGIN))
    info = tmp_path / "fake_crash-1.2.dist-info"
    info.mkdir()
    (info / "METADATA").write_text("Metadata-Version: 2.1\nName: fake-crash\nVersion: 1.2\n")
    (info / "entry_points.txt").write_text(f"[{ENTRY_POINT_GROUP}]\ncrash = fake_crash_plugin\n")
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(tmp_path),
                                                        os.environ.get("PYTHONPATH", "")])}
    env.pop("FAMSEC_DEBUG", None)
    env.pop(DISABLE_ENV, None)
    out = subprocess.run([sys.executable, "-m", "famsec_core.cli", "simulate", "--task",
                          "fake-line", "--solver", "fake-crashing", "--episodes", "2",
                          "--seed", "0", "--no-store"], env=env, capture_output=True,
                         text=True, timeout=120, check=False, cwd=ROOT)
    assert out.returncode == EXIT_BUG, out.stderr
    assert out.stderr == ("famsec: error: plugin 'crash' (distribution fake-crash): solver "
                          "'fake-crashing': solve() raised KeyError: 'policy table' (set "
                          "FAMSEC_DEBUG=1 for the traceback)\n")
