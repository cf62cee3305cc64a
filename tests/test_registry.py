"""The typed registry: adding, duplicate names, lookup with suggestions, default factors."""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np
import pytest

import famsec_core
from famsec_core import (
    DuplicateComponentError,
    Factor,
    FactorResult,
    OutcomeEvidence,
    ParameterError,
    PluginError,
    Registry,
    Task,
    UnknownComponentError,
    hookspecs,
)
from famsec_core.hookspecs import HOOKS
from famsec_core.registry import PluginFailure, Registrar
from famsec_core.testing import ChainTask, ConstantSolver

LineTask, RightSolver = ChainTask, ConstantSolver  # the testing kit's toy components


def make_factor(name: str, default: bool = False, kind: str = "x_O") -> type[Factor]:
    class F(Factor):
        summary = "mean sign"
        factor_kind = kind
        evidence = OutcomeEvidence

        def compute(self, evidence: Any) -> FactorResult:
            m = evidence.outcomes.mean
            return FactorResult(self.name, self.factor_kind, float(np.sign(m)), "sign")

    F.name = name
    F.default = default
    F.__name__ = F.__qualname__ = f"Factor_{name.replace('-', '_')}"
    return F


def test_add_and_find() -> None:
    reg = Registry()
    entry = reg.add(LineTask, plugin="demo", distribution="demo-dist", version="1.2")
    assert (entry.kind, entry.name, entry.plugin, entry.distribution, entry.version) == \
        ("task", "toy-chain", "demo", "demo-dist", "1.2")
    assert reg.get("task", "toy-chain") is LineTask
    assert reg.names("task") == ["toy-chain"]
    task = reg.create("task", "toy-chain", length=5)
    assert task.options["length"] == 5
    js = entry.to_json()
    assert {k: js[k] for k in ("kind", "name", "plugin", "distribution", "version")} == \
        {"kind": "task", "name": "toy-chain", "plugin": "demo", "distribution": "demo-dist",
         "version": "1.2"}
    assert js["summary"] == LineTask.summary and js["component_version"] == "1"


def test_create_validates_parameters() -> None:
    reg = Registry()
    reg.add(LineTask)
    with pytest.raises(ParameterError, match=r"task 'toy-chain' has no parameter 'lenght'; did you "
                                             r"mean 'length'\?"):
        reg.create("task", "toy-chain", lenght=3)
    with pytest.raises(ParameterError, match=r"task 'toy-chain' parameter 'length': got 0; "
                                             r"expected an integer in \[1, 10000\]"):
        reg.create("task", "toy-chain", length=0)


def test_duplicate_names_rejected() -> None:
    reg = Registry()
    reg.add(LineTask, plugin="first")

    class Other(LineTask):
        pass

    with pytest.raises(DuplicateComponentError,
                       match=r"task 'toy-chain' from plugin 'second' clashes with the one from "
                             r"plugin 'first'"):
        reg.add(Other, plugin="second")
    assert reg.get("task", "toy-chain") is LineTask


def test_same_name_in_different_kinds_is_fine() -> None:
    reg = Registry()
    reg.add(LineTask)

    class LineSolver(RightSolver):
        name = "toy-chain"

    reg.add(LineSolver)
    assert reg.get("solver", "toy-chain") is LineSolver and reg.get("task", "toy-chain") is LineTask


def test_unknown_name_with_did_you_mean() -> None:
    reg = Registry()
    reg.add(RightSolver)
    with pytest.raises(UnknownComponentError,
                       match=r"no solver named 'toy-constnat'; did you mean 'toy-constant'\? "
                             r"\(available: toy-constant\)$"):
        reg.get("solver", "toy-constnat")
    with pytest.raises(UnknownComponentError, match=r"no task named 'x' \(available: none "
                                                    r"installed\)"):
        reg.get("task", "x")
    with pytest.raises(LookupError):  # UnknownComponentError is also a LookupError
        reg.get("solver", "zzz")


def test_unknown_kind_with_did_you_mean() -> None:
    with pytest.raises(UnknownComponentError, match=r"unknown component kind 'solvers'; did "
                                                    r"you mean 'solver'\?"):
        Registry().names("solvers")


def test_lookup_error_mentions_failed_plugins() -> None:
    reg = Registry()
    reg.failures.append(PluginFailure("broken", "broken-dist", "import", "boom"))
    with pytest.raises(UnknownComponentError, match=r"plugins that failed to load: 'broken' "
                                                    r"\(see `famsec plugins`\)"):
        reg.get("solver", "mcts")


def test_abstract_class_rejected() -> None:
    class Half(Task):
        name = "half"
        summary = "misses methods"

        def initial_state(self) -> int:
            return 0

    with pytest.raises(PluginError, match=r"task 'half' \(Half\) does not implement "
                                          r"discount, is_terminal, max_steps, n_actions, step"):
        Registry().add(Half)
    with pytest.raises(TypeError):  # and it cannot be constructed either
        Half()


@pytest.mark.parametrize(("obj", "match"), [
    (int, "is not a famsec Component subclass"),
    (LineTask(), "is not a famsec Component subclass"),
])
def test_non_components_rejected(obj: Any, match: str) -> None:
    with pytest.raises(PluginError, match=match):
        Registry().add(obj)


def test_component_without_name_rejected() -> None:
    class Nameless(RightSolver):
        name = ""

    with pytest.raises(PluginError, match="needs a non-empty string 'name'"):
        Registry().add(Nameless)


def test_factor_needs_kind_and_evidence() -> None:
    with pytest.raises(TypeError, match="factor_kind = 'x_Z'"):
        make_factor("bad", kind="x_Z")
    F = make_factor("no-evidence")
    F.evidence = dict  # type: ignore[assignment]
    with pytest.raises(PluginError, match="needs 'evidence' set to an Evidence subclass"):
        Registry().add(F)


def test_default_factor_per_kind() -> None:
    reg = Registry()
    reg.add(make_factor("upm-lpm", default=True))
    reg.add(make_factor("goa"))
    reg.add(make_factor("hellinger", kind="x_Q"))
    assert reg.entry("factor", "x_O").name == "upm-lpm"
    assert reg.entry("factor", "goa").name == "goa"
    # a kind with one implementation picks it even without the default flag
    assert reg.entry("factor", "x_Q").name == "hellinger"
    assert [e.name for e in reg.factors_of("x_O")] == ["goa", "upm-lpm"]
    with pytest.raises(UnknownComponentError, match="no factor of kind 'x_M' is installed"):
        reg.entry("factor", "x_M")
    assert reg.create("factor", "x_O").name == "upm-lpm"
    js = reg.entry("factor", "x_O").to_json()
    assert js["factor_kind"] == "x_O" and js["default"] is True


def test_default_factor_ambiguous() -> None:
    reg = Registry()
    reg.add(make_factor("a"))
    reg.add(make_factor("b"))
    with pytest.raises(UnknownComponentError, match=r"several implementations \(a, b\) and no "
                                                    r"single default; name one"):
        reg.entry("factor", "x_O")
    reg2 = Registry()
    reg2.add(make_factor("a", default=True))
    reg2.add(make_factor("b", default=True))
    with pytest.raises(UnknownComponentError, match=r"several implementations \(a, b\)"):
        reg2.entry("factor", "x_O")


def test_unknown_factor_suggests_kinds_and_names() -> None:
    reg = Registry()
    reg.add(make_factor("upm-lpm", default=True))
    with pytest.raises(UnknownComponentError, match=r"did you mean 'upm-lpm'\?"):
        reg.entry("factor", "upm_lpm")
    with pytest.raises(UnknownComponentError, match=r"did you mean 'x_O'\?"):
        reg.entry("factor", "x_Oo")


def test_entries_sorted_and_filtered() -> None:
    reg = Registry()
    reg.add(make_factor("zeta"))
    reg.add(RightSolver)
    reg.add(make_factor("alpha"))
    reg.add(LineTask)
    assert [(e.kind, e.name) for e in reg.entries()] == [
        ("task", "toy-chain"), ("solver", "toy-constant"), ("factor", "alpha"), ("factor", "zeta")]
    assert [e.name for e in reg.entries("factor")] == ["alpha", "zeta"]
    assert [e.name for e in reg] == ["toy-chain", "toy-constant", "alpha", "zeta"]


def test_registrar() -> None:
    reg = Registry()
    tasks = Registrar(reg, "task", "p", "p-dist", "0.3")
    assert tasks.kind == "task"
    tasks.add(LineTask)
    assert tasks.added == ["toy-chain"]
    assert reg.entry("task", "toy-chain").distribution == "p-dist"
    with pytest.raises(PluginError, match=r"has kind 'solver' but was added in the task hook"):
        tasks.add(RightSolver)
    with pytest.raises(PluginError, match=r"register commands in famsec_register_commands"):
        tasks.add_command("hello", lambda parser: None, lambda args: 0)
    assert reg.commands() == []
    cmds = Registrar(reg, "command", "p", None, None)
    cmds.add_command("hello", lambda parser: None, lambda args: 0, help="say hello")
    assert [(c.name, c.help, c.plugin) for c in reg.commands()] == [("hello", "say hello", "p")]
    assert cmds.added == ["hello"]
    with pytest.raises(PluginError, match=r"add_command\(name, add_parser, run, help=\.\.\.\)"):
        cmds.add(LineTask)  # type: ignore[arg-type]
    with pytest.raises(PluginError, match=r"needs callables add_parser\(parser\) and run"):
        cmds.add_command("bye", None, lambda args: 0)  # type: ignore[arg-type]
    with pytest.raises(PluginError, match=r"command name '' must be a non-empty string"):
        cmds.add_command("", lambda parser: None, lambda args: 0)
    with pytest.raises(DuplicateComponentError, match="command 'hello'"):
        cmds.add_command("hello", lambda parser: None, lambda args: 0)
    assert cmds.added == ["hello"]


def test_registrar_is_the_public_hook_argument() -> None:
    assert famsec_core.Registrar is Registrar and "Registrar" in famsec_core.__all__
    for name in HOOKS:
        assert inspect.signature(getattr(hookspecs, name)).parameters["registry"].annotation \
            == "Registrar"
