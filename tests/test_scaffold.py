"""``famsec new plugin``: names, refusals, the generated files, the grid-world scenario of
issue 13 (scaffold, write a task, check everything with the kit), and a slow test that
installs a generated plugin beside the local famsec wheel and runs its tests."""

from __future__ import annotations

import difflib
import importlib
import os
import shutil
import subprocess
import sys
import time
import venv
from pathlib import Path

import pytest

from famsec_core import ParameterError, load_registry
from famsec_core.cli import main
from famsec_core.scaffold import create_plugin, famsec_requirement, plugin_names
from famsec_core.testing import (
    check_factor,
    check_factor_properties,
    check_param_properties,
    check_solver,
    check_solver_properties,
    check_task,
    check_task_properties,
    example_evidence,
)
from famsec_core.testing.strategies import outcome_evidence

ROOT = Path(__file__).resolve().parents[1]

#: What the author of the grid world writes in place of the generated corridor's body.
GRID_TASK = '''\
class GridWorldTask(Task):
    """A size x size grid with walls: walk from the top-left cell to the bottom-right."""

    name = "grid-world"
    summary = "walk a grid with walls to its far corner"
    params = ParamSpec((
        Param("size", int, 5, "cells per side", low=2, high=30),
        Param("slip", float, 0.1, "probability that a move fails", low=0.0, high=1.0,
              high_open=True),
    ))
    outcomes = ("goal", "timeout")
    n_actions = 4                                  # up, down, left, right
    discount = 0.95
    max_steps = 100

    def __init__(self, **values):
        super().__init__(**values)
        n = self.options["size"]
        self.walls = {i * n + n // 2 for i in range(n - 1)}     # a wall with a gap below
        self._mdp = self._export()

    def initial_state(self) -> int:
        return 0

    def is_terminal(self, state: int) -> bool:
        return state == self.options["size"] ** 2 - 1

    def step(self, state: int, action: int, rng: np.random.Generator):
        nxt, reward = self._mdp.sample(state, action, rng)
        return nxt, reward, self.is_terminal(nxt)

    def outcome(self, state: int, steps: int) -> str:
        return "goal" if self.is_terminal(state) else "timeout"

    def tabular(self) -> TabularMDP:
        return self._mdp

    def _export(self) -> TabularMDP:
        n, slip, rows = self.options["size"], self.options["slip"], []
        for s in range(n * n):
            for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
                r, c = divmod(s, n)
                t = (r + dr) * n + c + dc
                if not (0 <= r + dr < n and 0 <= c + dc < n) or t in self.walls:
                    t = s
                rows.append([(s, 1.0, 0.0)] if self.is_terminal(s) else
                            [(t, 1 - slip, 10.0 if self.is_terminal(t) else -1.0),
                             (s, slip, -1.0)])
        flat = [x for row in rows for x in row]
        return TabularMDP(
            n_states=n * n, n_actions=4, row_ptr=np.cumsum([0] + [len(r) for r in rows]),
            next_state=[x[0] for x in flat], prob=[x[1] for x in flat],
            reward=[x[2] for x in flat], terminal=np.arange(n * n) == n * n - 1,
            initial_state=0, discount=self.discount, decode=int, encode=int)
'''


def test_names() -> None:
    names = plugin_names("Grid-World")
    assert (names.plugin, names.distribution, names.package, names.title) == \
        ("grid-world", "famsec-grid-world", "famsec_grid_world", "GridWorld")
    assert plugin_names("famsec-dice.v2").package == "famsec_dice_v2"
    for bad in ("", "-bad", "has space", "a/b", "ünï", "bad-"):
        with pytest.raises(ParameterError, match="is not a valid distribution name"):
            plugin_names(bad)
    with pytest.raises(ParameterError, match="'famsec_core', which is already installed"):
        plugin_names("core")


def test_famsec_requirement() -> None:
    req = famsec_requirement()
    assert req.startswith("famsec>=") and ",<" in req


def test_refusals(tmp_path: Path) -> None:
    create_plugin("dice", ["task"], tmp_path)
    with pytest.raises(ParameterError, match="exists already"):
        create_plugin("dice", ["task"], tmp_path)
    with pytest.raises(ParameterError, match="--kinds task,surrogate: expected one or more of"):
        create_plugin("other", ["task", "surrogate"], tmp_path)
    (tmp_path / "file").write_text("")
    with pytest.raises(ParameterError, match="is a file"):
        create_plugin("other", ["task"], tmp_path / "file")


def test_cli(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["new", "plugin", "grid-world", "--dir", str(tmp_path)]) == 0
    assert f"created {tmp_path / 'famsec-grid-world'}" in capsys.readouterr().out
    root = tmp_path / "famsec-grid-world"
    assert sorted(p.relative_to(root).as_posix() for p in root.rglob("*") if p.is_file()) == [
        ".gitignore", "README.md", "famsec_grid_world/__init__.py",
        "famsec_grid_world/factor.py", "famsec_grid_world/plugin.py",
        "famsec_grid_world/solver.py", "famsec_grid_world/task.py", "pyproject.toml",
        "tests/test_plugin.py"]
    pyproject = (root / "pyproject.toml").read_text()
    assert 'grid-world = "famsec_grid_world.plugin"' in pyproject
    assert f'dependencies = ["{famsec_requirement()}"]' in pyproject
    assert main(["new", "plugin", "grid-world", "--dir", str(tmp_path)]) == 2
    assert "exists already" in capsys.readouterr().err
    assert main(["new", "plugin", "bad name", "--dir", str(tmp_path)]) == 2
    assert "is not a valid distribution name" in capsys.readouterr().err


def _import(root: Path, monkeypatch: pytest.MonkeyPatch, package: str) -> object:
    monkeypatch.syspath_prepend(str(root))
    for name in [m for m in sys.modules if m == package or m.startswith(package + ".")]:
        monkeypatch.delitem(sys.modules, name)
    return importlib.import_module(package)


@pytest.mark.parametrize("kinds", [["task", "solver", "factor"], ["solver"], ["factor"]])
def test_the_generated_components_pass_the_kit(tmp_path: Path, kinds: list[str],
                                               monkeypatch: pytest.MonkeyPatch) -> None:
    name = "kit-" + "-".join(kinds)
    root = create_plugin(name, kinds, tmp_path)
    names = plugin_names(name)
    module = _import(root, monkeypatch, names.package)
    plugin = importlib.import_module(f"{names.package}.plugin")
    reg = load_registry(entry_points=False, plugins=[(names.plugin, plugin)], warn=False)
    assert reg.failures == [] and {e.kind for e in reg.entries()} == set(kinds)
    # the generated tests, as pytest would run them (the fixture's registry is ours)
    tests = {}
    exec(compile((root / "tests" / "test_plugin.py").read_text(), "test_plugin.py", "exec"),
         tests)
    for test_name, test in tests.items():
        if test_name.startswith("test_"):
            test(reg) if test_name == "test_the_plugin_registers_its_components" else test()
    assert module.__all__


def test_grid_world_scenario(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Issue 13's author: a grid world, a greedy solver and a goal-rate x_O, with the kit."""
    root = create_plugin("grid-world", where=tmp_path)
    task_file = root / "famsec_grid_world" / "task.py"
    generated = task_file.read_text()
    head = generated[:generated.index("class GridWorldTask(Task):")]
    task_file.write_text(head + GRID_TASK)
    written = [line for line in difflib.ndiff(generated.splitlines(),
                                              task_file.read_text().splitlines())
               if line.startswith("+ ") and line[2:].strip()]
    assert len(written) < 40, f"the author wrote {len(written)} lines"
    pkg = _import(root, monkeypatch, "famsec_grid_world")
    task, solver, factor = pkg.GridWorldTask(), pkg.GridWorldSolver(), pkg.GridWorldFactor()
    check_task(task)
    check_task(pkg.GridWorldTask(size=2, slip=0.0))
    check_solver(solver, task)
    check_factor(factor)
    for report in (check_task_properties(task), check_solver_properties(solver, task),
                   check_factor_properties(factor, evidence=outcome_evidence()),
                   check_param_properties(pkg.GridWorldTask)):
        assert report.ok
    evidence = example_evidence(factor.evidence)[0]
    assert factor.assess(evidence).inputs["episodes"] == evidence.outcomes.n


def _run(cmd: list[object], **kw: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=False,
                          timeout=1800, **kw)  # type: ignore[call-overload]


@pytest.mark.slow
def test_a_generated_plugin_installs_and_its_tests_pass(tmp_path: Path) -> None:
    src = tmp_path / "src"
    files = _run(["git", "ls-files", "-z"], cwd=ROOT).stdout.split("\0")
    for rel in filter(None, files):
        if (ROOT / rel).is_file():
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, src / rel)
    dist = tmp_path / "dist"
    out = _run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                "-q", "-w", dist, src])
    assert out.returncode == 0, out.stderr[-3000:]
    (wheel,) = dist.glob("famsec-*.whl")
    plugin = create_plugin("grid-world", where=tmp_path)
    venv.EnvBuilder(with_pip=True).create(tmp_path / "venv")
    bin_dir = tmp_path / "venv" / "bin"
    out = _run([bin_dir / "python", "-m", "pip", "install", "-q", "--disable-pip-version-check",
                "-c", ROOT / "constraints.txt", f"{wheel}[test]", plugin])
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    env = {k: v for k, v in os.environ.items() if k not in {"CI", "PYTHONPATH"}}
    listed = _run([bin_dir / "famsec", "plugins"], cwd=plugin, env=env)
    assert listed.returncode == 0 and "grid-world-goal-rate" in listed.stdout
    checked = _run([bin_dir / "famsec", "check", "grid-world"], cwd=plugin, env=env)
    assert checked.returncode == 0, checked.stdout + checked.stderr
    start = time.perf_counter()
    tested = _run([bin_dir / "python", "-m", "pytest", "-q"], cwd=plugin, env=env)
    seconds = time.perf_counter() - start
    assert tested.returncode == 0, tested.stdout + tested.stderr
    assert " passed" in tested.stdout and seconds < 300
