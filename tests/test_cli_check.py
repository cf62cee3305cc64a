"""``famsec check``: per-component outcomes, exit status 1 on a failure, 2 for bad input."""

from __future__ import annotations

import json
from typing import Any

import numpy as np
import pytest

from famsec_core import Registry, plugins
from famsec_core.cli import main
from famsec_core.testing import ChainTask, ConstantSolver


class TwoDraws(ChainTask):
    name = "two-draws"

    def step(self, state: Any, action: int, rng: np.random.Generator) -> Any:
        rng.random()
        return super().step(state, action, rng)


@pytest.fixture
def registry(monkeypatch: pytest.MonkeyPatch) -> Registry:
    reg = Registry()
    reg.add(ChainTask, plugin="toys")
    reg.add(ConstantSolver, plugin="toys")
    monkeypatch.setattr(plugins, "_default", reg)
    return reg


def test_passing_components(registry: Registry, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "--no-properties"]) == 0
    out = capsys.readouterr().out
    assert "task 'toy-chain' (plugin 'toys')" in out
    assert "solver 'toy-constant' on task 'toy-chain' (plugin 'toys')" in out
    assert "pass  conformance" in out
    assert out.strip().splitlines()[-1].startswith("famsec check: 2 passed, 0 skipped, 0 "
                                                   "failed (2 components)")


def test_a_failure_exits_1_and_says_what_failed(registry: Registry,
                                                capsys: pytest.CaptureFixture[str]) -> None:
    registry.add(TwoDraws, plugin="broken")
    assert main(["check", "broken", "--no-properties"]) == 1
    out = capsys.readouterr().out
    assert "FAIL  conformance" in out
    assert "consumed other than exactly one rng.random() draw" in out
    assert "toy-chain" not in out  # only the plugin asked for


def test_property_suites_and_json(registry: Registry,
                                  capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "toys", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    checks = {(r["component"], r["check"]): r["status"] for r in rows}
    assert checks[("task 'toy-chain'", "task properties: sampling convention")] == "passed"
    assert checks[("solver 'toy-constant'", "parameter properties: invalid values refused")] \
        == "passed"
    assert set(checks.values()) <= {"passed", "skipped"}


def test_an_in_process_check_keeps_the_callers_profile(registry: Registry) -> None:
    from hypothesis import settings

    before = settings.get_current_profile_name()
    assert main(["check", "toys", "--profile", "famsec-dev" if before != "famsec-dev"
                 else "famsec-ci"]) == 0
    assert settings.get_current_profile_name() == before


def test_unknown_plugin_is_bad_input(registry: Registry,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["check", "tosy"]) == 2
    assert "no plugin named 'tosy'; did you mean 'toys'?" in capsys.readouterr().err


def test_a_plugin_that_failed_to_load_fails_the_check(
        registry: Registry, capsys: pytest.CaptureFixture[str]) -> None:
    from famsec_core.registry import PluginFailure

    registry.failures.append(PluginFailure("dice", "famsec-dice", "import",
                                           "ModuleNotFoundError: No module named 'scipy'"))
    assert main(["check", "dice"]) == 1
    assert "No module named 'scipy'" in capsys.readouterr().out


class NeedsAnExtra(ChainTask):
    name = "needs-an-extra"

    def __init__(self, **values: Any) -> None:
        from famsec_core.extras import MissingExtraError

        raise MissingExtraError("figures", f"task {self.name!r}", ("matplotlib",))


def test_a_component_whose_extra_is_missing_is_skipped_not_failed(
        registry: Registry, capsys: pytest.CaptureFixture[str]) -> None:
    registry.add(NeedsAnExtra, plugin="extras")
    assert main(["check", "--no-properties", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    rows = rows["outcomes"] if isinstance(rows, dict) else rows
    mine = [r for r in rows if "needs-an-extra" in r["component"]]
    assert mine and {r["status"] for r in mine} == {"skipped"}
    assert all("pip install 'famsec[figures]'" in r["detail"] for r in mine)
