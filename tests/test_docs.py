"""The docs stay in step with the code: hooks, evidence types, checkers, modules, example,
and the reference of the documentation site (every public name has a docstring and a place)."""

from __future__ import annotations

import importlib.util
import inspect
import pkgutil
import re
import sys
import types
import zlib
from functools import cache
from pathlib import Path
from typing import Any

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


def _hook_module(name: str) -> types.ModuleType:
    """A module of docs_hooks/ (the site's build code, not a package)."""
    path = DOCS.parent / "docs_hooks" / f"{name}.py"
    spec = importlib.util.spec_from_file_location(f"famsec_docs_hooks_{name}", path)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


REFERENCE = _hook_module("reference")


def _public_modules() -> list[str]:
    """Every module whose ``__all__`` the reference renders: the core's public modules, the
    pytest plugin and each built-in plugin's package."""
    return [*REFERENCE.public_modules("famsec_core"), REFERENCE.PYTEST_PLUGIN,
            *sorted(set(REFERENCE.builtin_plugins().values()))]


@cache
def _griffe(package: str) -> Any:
    """``package`` as the reference sees it (griffe, with the site's extension)."""
    griffe = pytest.importorskip("griffe")
    extension = _hook_module("griffe_famsec").FamsecDocstrings()
    return griffe.load(package, resolve_aliases=True, resolve_external=False,
                       allow_inspection=False, extensions=griffe.Extensions(extension))


def _inventory(site: Path) -> set[str]:
    """The Python paths in the site's ``objects.inv`` (what mkdocstrings rendered)."""
    header, _, body = (site / "objects.inv").read_bytes().partition(
        b"# The remainder of this file is compressed using zlib.\n")
    assert header.startswith(b"# Sphinx inventory version 2")
    return {line.split(" ", 1)[0] for line in zlib.decompress(body).decode().splitlines()}


@pytest.mark.parametrize("module", _public_modules())
def test_every_public_name_has_a_docstring(module: str) -> None:
    pytest.importorskip("griffe", reason="the docs extra is not installed")
    if module.startswith(("famsec_core", "famsec_pytest")):
        assert hasattr(importlib.import_module(module), "__all__"), \
            f"{module} has no __all__: say which of its names are public"
    names = REFERENCE.exported(module) + REFERENCE.extra_members(module)
    missing = []
    for name in names:
        path = REFERENCE.canonical(module, name)
        top, _, rest = path.partition(".")
        obj = _griffe(top)[rest] if rest else _griffe(top)
        if obj.docstring is None or not obj.docstring.value.strip():
            missing.append(f"{module}.{name} (defined as {path})")
    assert not missing, "public names without a docstring (a #: comment for a constant): " \
        + ", ".join(missing)


@pytest.mark.parametrize("module", _public_modules())
def test_every_public_name_has_a_place_in_the_reference(module: str, docs_site: Path) -> None:
    reference = REFERENCE.reference_pages()
    rendered = _inventory(docs_site)
    for name in REFERENCE.exported(module) + REFERENCE.extra_members(module):
        public = f"{module}.{name}"
        assert public in reference.places, f"{public} is on no page of the reference"
        target = reference.targets[public]
        assert target in rendered, f"{public} ({target}) is not rendered in the reference"
        page = docs_site / reference.places[public].replace(".md", ".html")
        assert target in page.read_text(encoding="utf-8"), \
            f"{public}: {page.relative_to(docs_site)} neither renders nor links {target}"


def test_every_builtin_component_has_its_parameter_table(docs_site: Path) -> None:
    plugins = REFERENCE.builtin_plugins()
    entries = [e for e in load_registry(warn=False).entries()
               if e.distribution == "famsec" and e.plugin in plugins]
    assert len({e.kind for e in entries}) >= 5
    for e in entries:
        html = (docs_site / "reference" / "components" / f"{e.kind}s.html").read_text(
            encoding="utf-8")
        assert f'id="{e.kind}-{e.name}"' in html, f"{e.kind} {e.name!r} has no section"
        section = html.split(f'id="{e.kind}-{e.name}"', 1)[1].split("<h3", 1)[0]
        for param in e.component.params:
            assert f"<code>{param.name}</code>" in section, \
                f"{e.kind} {e.name!r}: parameter {param.name!r} is not in its table"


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


def test_getting_started_examples_run(capsys: pytest.CaptureFixture[str]) -> None:
    page = (DOCS / "getting-started.md").read_text(encoding="utf-8")
    blocks = re.findall(r"```python\n(.*?)\n```", page, flags=re.S)
    assert len(blocks) == 2, "getting-started.md: a first factor, a first assessment"
    namespace: dict[str, object] = {}
    for block in blocks:
        exec(compile(block, "docs/getting-started.md", "exec"), namespace)
    x_o = namespace["x_o"]
    assert -1 <= x_o.value <= 1 and x_o.interval is not None  # type: ignore[attr-defined]
    out = capsys.readouterr().out
    assert "mcts depth 3" in out and "x_Q" in out
