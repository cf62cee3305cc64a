"""The docs stay in step with the code: hooks, evidence types, checkers, modules, example."""

from __future__ import annotations

import inspect
import pkgutil
import re
import sys
import types
from pathlib import Path

import pytest

import famsec_core
from famsec_core import hookspecs, testing
from famsec_core.engine import simulate
from famsec_core.evidence import EVIDENCE_BY_KIND
from famsec_core.plugins import load_registry
from famsec_core.values import FACTOR_KINDS

DOCS = Path(__file__).resolve().parents[1] / "docs"
GUIDE = (DOCS / "plugin-guide.md").read_text(encoding="utf-8")
ARCHITECTURE = (DOCS / "architecture.md").read_text(encoding="utf-8")


def hook_signature(name: str) -> str:
    """``name(arg: Annotation) -> Return`` as written in famsec_core.hookspecs."""
    sig = inspect.signature(getattr(hookspecs, name))
    args = ", ".join(f"{p.name}: {p.annotation}" for p in sig.parameters.values())
    return f"{name}({args}) -> {sig.return_annotation}"


@pytest.mark.parametrize("hook", sorted(hookspecs.HOOKS))
def test_every_hook_is_documented_with_its_signature(hook: str) -> None:
    signature = hook_signature(hook)
    assert signature in GUIDE, f"docs/plugin-guide.md lacks the signature {signature!r}"
    assert f"### `{hook}`" in GUIDE, f"docs/plugin-guide.md has no section for {hook}"
    section = GUIDE.split(f"### `{hook}`", 1)[1].split("\n### ", 1)[0]
    assert f"def {hook}(registry: Registrar) -> None:" in section, \
        f"the {hook} section has no typed example"


def test_documented_hooks_exist() -> None:
    documented = set(re.findall(r"^### `(famsec_\w+)`", GUIDE, flags=re.M))
    assert documented == set(hookspecs.HOOKS)


def test_hook_signature_format() -> None:
    assert hook_signature("famsec_register_tasks") == \
        "famsec_register_tasks(registry: Registrar) -> None"


@pytest.mark.parametrize("kind", FACTOR_KINDS)
def test_evidence_types_per_kind_are_documented(kind: str) -> None:
    for cls in EVIDENCE_BY_KIND[kind]:
        assert re.search(rf"\| {kind} \| `{cls.__name__}` \|", GUIDE), \
            f"docs/plugin-guide.md's evidence table lacks {kind} -> {cls.__name__}"


@pytest.mark.parametrize("checker", [n for n in testing.__all__ if n.startswith("check_")
                                     and n != "check_component"])
def test_every_checker_is_documented(checker: str) -> None:
    assert f"`{checker}(" in GUIDE


@pytest.mark.parametrize("topic", [
    "## Packaging: an entry point", "## Declaring parameters", "## The sampling convention",
    "## The episode-batch extension point", "## Conformance checkers",
    "## Disabling plugins", "## What a broken plugin looks like", "FAMSEC_DISABLE_PLUGINS",
    "[project.entry-points.famsec]",
])
def test_guide_covers_topic(topic: str) -> None:
    assert topic in GUIDE


def _modules() -> list[str]:
    return sorted(m.name for m in pkgutil.walk_packages(famsec_core.__path__, "famsec_core.")
                  if not m.name.split(".")[-1].startswith("_"))


@pytest.mark.parametrize("module", _modules())
def test_architecture_places_every_core_module(module: str) -> None:
    top = ".".join(module.split(".")[:2])
    assert f"`{top}`" in ARCHITECTURE, f"docs/architecture.md does not place {top}"


def _example_source() -> str:
    block = GUIDE.split("<!-- doc-test: complete-example -->", 1)[1]
    match = re.match(r"\s*```python\n(.*?)\n```", block, flags=re.S)
    assert match, "the complete example must follow its doc-test marker"
    return match.group(1)


def test_complete_example_runs_and_conforms(monkeypatch: pytest.MonkeyPatch) -> None:
    module = types.ModuleType("famsec_coin_plugin")
    monkeypatch.setitem(sys.modules, module.__name__, module)  # so its classes pickle
    exec(compile(_example_source(), "docs/plugin-guide.md", "exec"), module.__dict__)
    reg = load_registry(entry_points=False, plugins=[("coin", module)], warn=False)
    assert reg.failures == []
    assert {(e.kind, e.name) for e in reg.entries()} == {
        ("task", "coin"), ("solver", "always-heads"), ("factor", "mean-sign")}
    task = reg.create("task", "coin", p_heads=0.7)
    solver = reg.create("solver", "always-heads")
    factor = reg.create("factor", "mean-sign")
    testing.check_task(task)
    testing.check_solver(solver, task)
    testing.check_factor(factor)
    rewards = simulate(task, solver, episodes=200, seed=0, workers=1, progress=False)
    assert rewards.mean == pytest.approx(5 * (0.7 - 0.3), abs=0.4)
    result = factor.assess(famsec_core.OutcomeEvidence(rewards))
    assert (result.value, result.label) == (1.0, "favourable")


def _readme_python_example() -> str:
    readme = (DOCS.parent / "README.md").read_text(encoding="utf-8")
    section = readme.split("## In Python", 1)[1]
    match = re.search(r"```python\n(.*?)\n```", section, flags=re.S)
    assert match, "README's 'In Python' section must open with a python block"
    return match.group(1)


def test_readme_python_example_runs_one_assessment(capsys: pytest.CaptureFixture[str]
                                                   ) -> None:
    source = _readme_python_example()
    assert "Assessment(" in source and ".run()" in source
    namespace: dict[str, object] = {}
    exec(compile(source, "README.md", "exec"), namespace)
    out = capsys.readouterr().out
    result = namespace["result"]
    report = result["mcts depth 3"]  # type: ignore[index]
    assert {f.kind for f in report.factors} == {"x_Q", "x_O"}
    assert "reward range for x_Q" in out and "solver-quality" in out
