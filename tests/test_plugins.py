"""Plugin loading: failure isolation, misspelt hooks, duplicates, disabling, entry points, CLI."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import types
import warnings
from importlib import metadata
from pathlib import Path
from typing import Any

import pytest

import famsec_core
from famsec_core import Registrar, hookimpl, load_registry
from famsec_core.cli import main
from famsec_core.errors import UnknownComponentError
from famsec_core.hookspecs import HOOKS
from famsec_core.plugins import (
    DISABLE_ENV,
    ENTRY_POINT_GROUP,
    PluginWarning,
    get_registry,
    reset_registry,
)
from famsec_core.testing import ChainTask, ConstantSolver

DotTask, ZeroSolver = ChainTask, ConstantSolver  # the testing kit's toy components


def plugin(name: str, **hooks: Any) -> tuple[str, types.ModuleType]:
    """A plugin module named ``name`` whose attributes are ``hooks``."""
    mod = types.ModuleType(f"fake_{name}")
    for attr, fn in hooks.items():
        setattr(mod, attr, fn)
    return name, mod


def registers(*components: type, kind: str = "task") -> Any:
    @hookimpl
    def hook(registry: Registrar) -> None:
        for c in components:
            registry.add(c)
    hook.__name__ = f"famsec_register_{kind}s"
    return hook


def load(*plugins: tuple[str, Any]) -> famsec_core.Registry:
    return load_registry(entry_points=False, plugins=plugins, warn=False)


@pytest.fixture(autouse=True)
def _clean_env(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.delenv(DISABLE_ENV, raising=False)


# -- isolation with in-process plugins ----------------------------------------------------

def test_good_plugin_loads() -> None:
    reg = load(plugin("good", famsec_register_tasks=registers(DotTask),
                      famsec_register_solvers=registers(ZeroSolver, kind="solver")))
    assert reg.failures == []
    assert reg.entry("task", "toy-chain").plugin == "good"
    assert reg.entry("solver", "toy-constant").plugin == "good"


def test_plugin_raising_in_its_hook_is_isolated_and_all_or_nothing() -> None:
    @hookimpl
    def famsec_register_tasks(registry: Registrar) -> None:
        raise RuntimeError("database unavailable")

    reg = load(
        plugin("raiser", famsec_register_solvers=registers(ZeroSolver, kind="solver"),
               famsec_register_tasks=famsec_register_tasks),
        plugin("good", famsec_register_tasks=registers(DotTask)),
    )
    assert [(f.plugin, f.stage) for f in reg.failures] == [("raiser", "register")]
    assert "RuntimeError: database unavailable" in reg.failures[0].error
    assert reg.names("task") == ["toy-chain"]
    assert reg.names("solver") == []  # the raiser's solver hook ran, but nothing is kept


@pytest.mark.parametrize("marked", [True, False])
def test_misspelt_hook_fails_loudly_with_suggestion(marked: bool) -> None:
    def famsec_register_solver(registry: Registrar) -> None:
        registry.add(ZeroSolver)

    fn = hookimpl(famsec_register_solver) if marked else famsec_register_solver
    reg = load(plugin("typo", famsec_register_solver=fn,
                      famsec_register_tasks=registers(DotTask)),
               plugin("good", famsec_register_solvers=registers(ZeroSolver, kind="solver")))
    assert len(reg.failures) == 1
    failure = reg.failures[0]
    assert (failure.plugin, failure.stage) == ("typo", "validate")
    text = str(failure)
    assert text.startswith("plugin 'typo' failed to validate:")
    assert "unknown hook 'famsec_register_solver'; did you mean 'famsec_register_solvers'?" \
        in text
    assert reg.names("task") == []  # nothing from the broken plugin
    assert reg.entry("solver", "toy-constant").plugin == "good"  # the others still load


def test_hook_with_wrong_argument_name_fails_validation() -> None:
    @hookimpl
    def famsec_register_tasks(reg: Any) -> None:
        reg.add(DotTask)

    registry = load(plugin("args", famsec_register_tasks=famsec_register_tasks))
    assert [f.stage for f in registry.failures] == ["validate"]
    assert "reg" in registry.failures[0].error


def test_duplicate_name_across_two_plugins() -> None:
    class OtherDot(DotTask):
        pass

    reg = load(plugin("first", famsec_register_tasks=registers(DotTask)),
               plugin("second", famsec_register_tasks=registers(OtherDot),
                      famsec_register_solvers=registers(ZeroSolver, kind="solver")))
    assert reg.get("task", "toy-chain") is DotTask
    assert reg.names("solver") == []  # the clashing plugin is rolled back entirely
    (failure,) = reg.failures
    assert failure.plugin == "second" and failure.stage == "register"
    assert "task 'toy-chain' from plugin 'second' clashes with the one from plugin 'first'" \
        in failure.error


def test_duplicate_inside_one_plugin() -> None:
    class OtherDot(DotTask):
        pass

    reg = load(plugin("twice", famsec_register_tasks=registers(DotTask, OtherDot)))
    assert [f.plugin for f in reg.failures] == ["twice"] and reg.names("task") == []


def test_wrong_kind_in_hook() -> None:
    reg = load(plugin("mixed", famsec_register_tasks=registers(ZeroSolver)))
    assert "has kind 'solver' but was added in the task hook" in reg.failures[0].error


def test_disable_env(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(DISABLE_ENV, "first, third")
    # 'third' is no plugin: one warning says so, with a did-you-mean (issue 19).
    with pytest.warns(PluginWarning, match="names 'third', which is no installed plugin"):
        reg = load(plugin("first", famsec_register_tasks=registers(DotTask)),
                   plugin("second", famsec_register_solvers=registers(ZeroSolver,
                                                                      kind="solver")))
    assert reg.names("task") == [] and reg.names("solver") == ["toy-constant"]
    assert reg.disabled == ["first"]


def test_misspelt_disabled_name_suggests_the_plugin(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(DISABLE_ENV, "secnd")
    with pytest.warns(PluginWarning, match="did you mean 'second'"):
        load(plugin("second", famsec_register_solvers=registers(ZeroSolver, kind="solver")))


def test_component_of_a_disabled_plugin_is_reported_as_disabled(
        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(DISABLE_ENV, "first")
    reg = load(plugin("first", famsec_register_tasks=registers(DotTask)))
    with pytest.raises(UnknownComponentError, match="is disabled: its plugin 'first'"):
        reg.get("task", DotTask.name)
    with pytest.raises(UnknownComponentError, match="plugins disabled by "
                                                    "FAMSEC_DISABLE_PLUGINS: 'first'"):
        reg.get("task", "no-such-task")


def test_command_of_a_disabled_plugin_is_reported_as_disabled(
        monkeypatch: pytest.MonkeyPatch) -> None:
    ran: list[str] = []

    @hookimpl
    def famsec_register_commands(registry: Registrar) -> None:
        registry.add_command("greet", lambda p: ran.append("add_parser"),
                             lambda a: ran.append("run") or 0, help="say hello")

    monkeypatch.setenv(DISABLE_ENV, "cmds")
    reg = load(plugin("cmds", famsec_register_commands=famsec_register_commands))
    assert reg.commands() == []
    owner = reg.disabled_command("greet")
    assert owner is not None and owner.plugin == "cmds" and owner.named == ("cmds",)
    assert "remove 'cmds' from FAMSEC_DISABLE_PLUGINS" in owner.reason()
    assert reg.disabled_command("no-such-command") is None
    assert ran == []  # only registered, never built or run


def test_a_built_in_command_is_never_refused_for_a_disabled_plugins_command(
        monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]) -> None:
    """A disabled plugin that would register a command under a built-in's name (the clash
    a user disables it to fix) leaves the built-in alone, and is not even looked at."""
    from famsec_core import plugins

    looked: list[str] = []

    @hookimpl
    def famsec_register_commands(registry: Registrar) -> None:
        looked.append("clash")
        registry.add_command("check", lambda p: None, lambda a: 0, help="a clash")

    monkeypatch.setenv(DISABLE_ENV, "clash")
    monkeypatch.setattr(plugins, "_default", load(plugin(
        "clash", famsec_register_commands=famsec_register_commands)))
    with pytest.raises(SystemExit) as exit_info:
        main(["check", "--help"])
    assert exit_info.value.code == 0 and "usage: famsec check" in capsys.readouterr().out
    assert looked == []


def test_a_built_in_command_imports_no_disabled_plugin() -> None:
    code = ("import sys\nfrom famsec_core.cli import main\n"
            "main(['solve', '--task', 'vip-escort', '--solver', 'value-iteration'])\n"
            "print('famsec_paper' in sys.modules, 'famsec_mission' in sys.modules)")
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=False,
                          env={**os.environ, DISABLE_ENV: "paper,mission"}, timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-1] == "False False", proc.stdout


def test_failures_warn_when_asked() -> None:
    with pytest.warns(RuntimeWarning, match="plugin 'boom' failed to register"):
        load_registry(entry_points=False, warn=True, plugins=[
            plugin("boom", famsec_register_tasks=registers(int))])  # type: ignore[arg-type]


def test_commands_hook() -> None:
    @hookimpl
    def famsec_register_commands(registry: Registrar) -> None:
        registry.add_command("hello", lambda p: p.add_argument("--name"), lambda a: 0,
                             help="greet")

    reg = load(plugin("cmds", famsec_register_commands=famsec_register_commands))
    (cmd,) = reg.commands()
    assert (cmd.name, cmd.help, cmd.plugin) == ("hello", "greet", "cmds")


def test_hooks_cover_every_component_kind() -> None:
    assert set(HOOKS.values()) == {*famsec_core.COMPONENT_KINDS, "command"}
    assert all(name == f"famsec_register_{kind}s" for name, kind in HOOKS.items())


# -- real entry points from a temporary distribution ---------------------------------------

FAKE_MODULES = {
    "fake_good_plugin": """
        from famsec_core import Factor, FactorResult, OutcomeEvidence, hookimpl

        class SignFactor(Factor):
            name = "fake-sign"
            summary = "sign of the mean outcome"
            factor_kind = "x_O"
            evidence = OutcomeEvidence

            def compute(self, evidence):
                m = evidence.outcomes.mean
                return FactorResult(self.name, "x_O", float((m > 0) - (m < 0)), "sign")

        @hookimpl
        def famsec_register_factors(registry):
            registry.add(SignFactor)
    """,
    "fake_raising_plugin": """
        from famsec_core import hookimpl

        @hookimpl
        def famsec_register_tasks(registry):
            raise RuntimeError("cannot reach the map server")
    """,
    "fake_misspelt_plugin": """
        from famsec_core import hookimpl

        @hookimpl
        def famsec_register_factor(registry):
            pass
    """,
}
FAKE_DISTS = {  # distribution -> entry point name -> module
    "fake-good": {"fake-good": "fake_good_plugin"},
    "fake-broken-import": {"fake-broken-import": "fake_missing_module_xyz"},
    "fake-raising": {"fake-raising": "fake_raising_plugin"},
    "fake-misspelt": {"fake-misspelt": "fake_misspelt_plugin"},
}


@pytest.fixture
def fake_site(tmp_path: Path) -> Path:
    """A folder with four installed-looking distributions (dist-info + modules)."""
    for mod, src in FAKE_MODULES.items():
        (tmp_path / f"{mod}.py").write_text(textwrap.dedent(src))
    for dist, eps in FAKE_DISTS.items():
        info = tmp_path / f"{dist.replace('-', '_')}-0.7.dist-info"
        info.mkdir()
        (info / "METADATA").write_text(f"Metadata-Version: 2.1\nName: {dist}\nVersion: 0.7\n")
        lines = [f"[{ENTRY_POINT_GROUP}]"] + [f"{n} = {m}" for n, m in eps.items()]
        (info / "entry_points.txt").write_text("\n".join(lines) + "\n")
    return tmp_path


def _real_plugin_names() -> list[str]:
    return sorted({ep.name for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)})


def test_real_entry_points_isolate_failures(fake_site: Path,
                                            monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(fake_site))
    real = [n for n in _real_plugin_names() if not n.startswith("fake-")]
    monkeypatch.setenv(DISABLE_ENV, ",".join(real))  # keep this test independent of them
    reg = load_registry(warn=False)
    failures = {f.plugin: f for f in reg.failures}
    assert set(failures) == {"fake-broken-import", "fake-raising", "fake-misspelt"}
    assert failures["fake-broken-import"].stage == "import"
    assert failures["fake-broken-import"].distribution == "fake-broken-import"
    assert "No module named 'fake_missing_module_xyz'" in failures["fake-broken-import"].error
    assert failures["fake-raising"].stage == "register"
    assert "cannot reach the map server" in failures["fake-raising"].error
    assert str(failures["fake-misspelt"]).startswith(
        "plugin 'fake-misspelt' (distribution fake-misspelt) failed to validate")
    assert "did you mean 'famsec_register_factors'?" in failures["fake-misspelt"].error
    entry = reg.entry("factor", "fake-sign")
    assert (entry.plugin, entry.distribution, entry.version) == ("fake-good", "fake-good", "0.7")
    assert sorted(reg.disabled) == real


def test_disable_by_distribution_name(fake_site: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(fake_site))
    real = [n for n in _real_plugin_names() if not n.startswith("fake-")]
    monkeypatch.setenv(DISABLE_ENV, " ".join([*real, "fake-good", "fake-raising",
                                              "fake-misspelt", "fake-broken-import"]))
    reg = load_registry(warn=False)
    assert reg.failures == [] and reg.entries() == []


def _famsec(args: list[str], env: dict[str, str]) -> subprocess.CompletedProcess[str]:
    full = {**os.environ, **env}
    return subprocess.run([sys.executable, "-m", "famsec_core.cli", *args], env=full, check=False,
                          capture_output=True, text=True, timeout=120)


def test_cli_plugins_json_lists_everything_and_reports_broken(fake_site: Path) -> None:
    path = os.pathsep.join([str(fake_site), os.environ.get("PYTHONPATH", "")])
    env = {"PYTHONPATH": path}
    env.pop(DISABLE_ENV, None)
    out = _famsec(["plugins", "--json"], env)
    assert out.returncode == 0, out.stderr
    rows = json.loads(out.stdout)
    assert isinstance(rows, list) and rows
    for row in rows:
        assert {"kind", "name", "plugin", "distribution", "version"} <= set(row)
    fake = [r for r in rows if r["name"] == "fake-sign"]
    assert fake == [{**fake[0], "kind": "factor", "plugin": "fake-good",
                     "distribution": "fake-good", "version": "0.7"}]
    for name in ("fake-broken-import", "fake-raising", "fake-misspelt"):
        assert f"famsec: warning: plugin '{name}' (distribution {name}) failed to" in out.stderr
    assert "Traceback" not in out.stderr
    # every built-in entry point that loads shows up with its distribution
    dists = {ep.dist.name for ep in metadata.entry_points(group=ENTRY_POINT_GROUP)
             if ep.dist is not None}
    assert {r["distribution"] for r in rows if r["kind"] != "command"} <= dists | {"fake-good"}


def test_cli_plugins_strict_and_text(fake_site: Path) -> None:
    path = os.pathsep.join([str(fake_site), os.environ.get("PYTHONPATH", "")])
    real = [n for n in _real_plugin_names() if not n.startswith("fake-")]
    env = {"PYTHONPATH": path, DISABLE_ENV: ",".join(real)}
    strict = _famsec(["plugins", "--strict"], env)
    assert strict.returncode == 1
    lines = strict.stdout.splitlines()
    assert lines[0].split() == ["kind", "name", "plugin", "distribution", "version"]
    assert lines[1].split() == ["factor", "fake-sign", "fake-good", "fake-good", "0.7"]
    assert f"famsec: note: plugin '{real[0]}' is disabled by {DISABLE_ENV}" in strict.stderr
    env[DISABLE_ENV] += ",fake-raising,fake-misspelt,fake-broken-import"
    assert _famsec(["plugins", "--strict"], env).returncode == 0


# -- the process-wide registry -------------------------------------------------------------

def test_get_registry_is_cached_and_resettable(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(DISABLE_ENV, ",".join(_real_plugin_names()))
    reset_registry()
    try:
        first = get_registry()
        assert get_registry() is first
        reset_registry()
        assert get_registry() is not first
    finally:
        reset_registry()


def test_in_process_cli_json(capsys: pytest.CaptureFixture[str],
                             monkeypatch: pytest.MonkeyPatch) -> None:
    reg = load(plugin("good", famsec_register_tasks=registers(DotTask)))
    monkeypatch.setattr(famsec_core.plugins, "_default", reg)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert main(["plugins", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert rows == [{"kind": "task", "name": "toy-chain", "plugin": "good", "distribution": None,
                     "version": None, "summary": DotTask.summary, "component_version": "1"}]


def test_a_plugins_warning_names_the_plugin(monkeypatch: pytest.MonkeyPatch) -> None:
    """A warning raised in a third-party plugin's package names the plugin (when the
    registry is loaded); one from any other package names the package."""
    from famsec_core import plugins
    from famsec_core.cli.signals import warning_line

    class AcmeTask(ChainTask):
        name = "acme-chain"

    AcmeTask.__module__ = "acme_tasks.chain"
    monkeypatch.setattr(plugins, "_default", load(plugin("acme", famsec_register_tasks=
                                                          registers(AcmeTask))))
    assert plugins.loaded_plugin_of("acme_tasks") == "acme"
    assert warning_line("w", UserWarning, "/v/site-packages/acme_tasks/chain.py") == \
        "famsec: warning: w (UserWarning from plugin 'acme')"
    assert warning_line("w", UserWarning, "/v/site-packages/other/x.py") == \
        "famsec: warning: w (UserWarning from other)"
    monkeypatch.setattr(plugins, "_default", None)
    assert plugins.loaded_plugin_of("acme_tasks") is None  # never loads a registry
