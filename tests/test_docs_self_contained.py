"""The docs are self-contained: no page, example or docstring cites a file the reader lacks.

famsec's docs state each formula, constant and choice with the paper or article it comes
from. A reference to the developers' specification file ("SPEC section 4", "SPEC.md",
"SPEC's value") or to a path outside the distribution (``../shared/...``) sends a reader to
something they do not have. This test reads what a user reads: the docs pages, the README,
the examples, the files shipped inside the plugins' packages, every docstring (module,
class, function and attribute docstrings, and ``#:`` attribute comments, which the API
reference renders) of the core, the pytest plugin, the plugins and the benchmarks, and every
registered component's summary and parameter table.
"""

from __future__ import annotations

import ast
import io
import re
import tokenize
from collections.abc import Iterator
from pathlib import Path

import pytest

from famsec_core.plugins import load_registry

ROOT = Path(__file__).resolve().parents[1]

#: A citation of the specification file or a path the reader does not have. ``SPEC`` in
#: capitals is always the file ("SPEC's", "(SPEC)", "SPEC 4"); any case of "spec" counts
#: when followed by ".md", a section sign, "section(s)" or a section number, so that the
#: legitimate words (``ParamSpec``, ``env.spec``, "a task spec", "specification") pass.
CITATION = re.compile(
    r"\bSPEC\b"
    r"|(?i:\bspec(?:\.md\b|\s*§|\s+sections?\b|\s+\d))"
    r"|\.\./shared\b|/work/|\bshared/(?:SPEC|paper|README)"
    r"|famsec-solver-quality\.tex")

TEXT_SUFFIXES = {".md", ".py", ".toml", ".json", ".csv", ".txt", ".yml", ".yaml", ".cfg"}


def _rel(path: Path) -> str:
    return path.relative_to(ROOT).as_posix()


def _text_files(folder: Path) -> Iterator[Path]:
    for path in sorted(folder.rglob("*")):
        if path.is_file() and path.suffix in TEXT_SUFFIXES and "__pycache__" not in path.parts:
            yield path


def _reader_files() -> list[Path]:
    """Every file a user reads whole: pages, README, examples, plugin READMEs and data."""
    files = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
    files += list(_text_files(ROOT / "examples"))
    for plugin in sorted((ROOT / "plugins").iterdir()):
        files += sorted(plugin.glob("README*"))
        for extra in ("docs", "examples"):
            if (plugin / extra).is_dir():
                files += list(_text_files(plugin / extra))
        for package in sorted(plugin.glob("famsec_*")):
            files += [p for p in _text_files(package) if p.suffix != ".py"]
    return files


def _python_sources() -> list[Path]:
    """The modules whose docstrings the API reference renders (and the benchmarks')."""
    roots = [ROOT / "famsec_core", ROOT / "famsec_pytest", ROOT / "benchmarks"]
    roots += sorted((ROOT / "plugins").glob("*/famsec_*"))
    roots += sorted((ROOT / "plugins").glob("*/benchmarks"))
    return [p for r in roots for p in sorted(r.rglob("*.py")) if "__pycache__" not in p.parts]


def docstrings(source: str) -> Iterator[tuple[int, str]]:
    """(line, text) of each docstring and ``#:`` comment line of a module's source.

    A docstring is any statement that is a bare string: the module's, a class's or a
    function's, and an attribute docstring after an assignment. Each line of a docstring is
    yielded with its own line number.
    """
    for node in ast.walk(ast.parse(source)):
        if (isinstance(node, ast.Expr) and isinstance(node.value, ast.Constant)
                and isinstance(node.value.value, str)):
            for i, line in enumerate(ast.get_source_segment(source, node).splitlines()):
                yield node.lineno + i, line
    for tok in tokenize.generate_tokens(io.StringIO(source).readline):
        if tok.type == tokenize.COMMENT and tok.string.startswith("#:"):
            yield tok.start[0], tok.string


def citations(lines: Iterator[tuple[int, str]], where: str) -> list[str]:
    return [f"{where}:{n}: {line.strip()}" for n, line in lines if CITATION.search(line)]


def _report(found: list[str], what: str) -> str:
    return (f"{len(found)} {what} cite the specification file or a path the reader does not "
            "have; state the formula, constant or choice and its source (the paper or "
            "article) instead:\n" + "\n".join(found))


@pytest.mark.parametrize("cited", [
    "the MDP of SPEC section 4", "SPEC's pinned value", "(SPEC)", "defaults from SPEC;",
    "see SPEC.md", "spec.md", "Spec section 2", "spec sections 4, 5 and 7", "SPEC 4",
    "spec 4's example", "SPEC §3", "spec § 3", "see ../shared/README.md",
    "/work/shared/paper", "shared/SPEC.md", "paper/famsec-solver-quality.tex",
])
def test_the_pattern_finds_citations(cited: str) -> None:
    assert CITATION.search(cited), cited


@pytest.mark.parametrize("legitimate", [
    "a ParamSpec of the task", "env.spec.max_episode_steps", "the task spec it maps to",
    "a specification of the task", "spec = dict(reading.task_spec)", "as ``spec`` says",
    "its spec (configuration, seed, sizes)", "specs: the hooks", "Inspect the result",
    "respective", "spectrum", "SPECIAL", "a shared grid", "shared/ by the workers",
])
def test_the_pattern_passes_legitimate_words(legitimate: str) -> None:
    assert not CITATION.search(legitimate), legitimate


def test_docstring_lines_are_found_with_their_line_numbers() -> None:
    source = ('"""Module (SPEC section 2)."""\n'
              'X = 1\n'
              '"""Attribute docstring, SPEC 3."""\n'
              '#: Comment doc, spec.md.\n'
              'Y = 2  # an ordinary SPEC comment, for developers\n'
              'def f():\n'
              '    """First line.\n'
              '\n'
              '    Third line (SPEC).\n'
              '    """\n')
    assert citations(docstrings(source), "m.py") == [
        "m.py:1: \"\"\"Module (SPEC section 2).\"\"\"",
        "m.py:3: \"\"\"Attribute docstring, SPEC 3.\"\"\"",
        "m.py:9: Third line (SPEC).",
        "m.py:4: #: Comment doc, spec.md.",
    ]


def test_pages_readme_examples_and_shipped_files_are_self_contained() -> None:
    files = _reader_files()
    assert ROOT / "docs" / "solver-quality.md" in files and ROOT / "README.md" in files
    found = [hit for path in files
             for hit in citations(enumerate(path.read_text(encoding="utf-8").splitlines(), 1),
                                  _rel(path))]
    assert not found, _report(found, "lines of pages, examples or shipped files")


def test_docstrings_are_self_contained() -> None:
    sources = _python_sources()
    assert ROOT / "famsec_core" / "engine.py" in sources
    found = [hit for path in sources
             for hit in citations(docstrings(path.read_text(encoding="utf-8")), _rel(path))]
    assert not found, _report(found, "docstring lines")


def test_component_summaries_and_parameter_tables_are_self_contained() -> None:
    registry = load_registry(warn=False)
    found = []
    for entry in registry.entries():
        cls = registry.get(entry.kind, entry.name)
        text = [str(getattr(cls, "summary", "")), cls.params.markdown()]
        found += citations(enumerate("\n".join(text).splitlines(), 1),
                           f"{entry.kind} {entry.name!r} (summary, parameters)")
    assert registry.entries(), "no component is registered"
    assert not found, _report(found, "summary or parameter lines")
