"""Every flag code the core and the built-in plugins emit is documented, and only those."""

from __future__ import annotations

import ast
import importlib
import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SOURCES = [ROOT / "famsec_core", *sorted((ROOT / "plugins").glob("*/famsec_*"))]


def _package(path: Path) -> str:
    """The dotted name of the package ``path`` (a module file) belongs to."""
    parts: list[str] = []
    folder = path.parent
    while (folder / "__init__.py").exists():
        parts.insert(0, folder.name)
        folder = folder.parent
    return ".".join(parts)


def _constants(tree: ast.Module, package: str) -> dict[str, str]:
    """Module-level string constants and names imported from other modules, by name."""
    out: dict[str, str] = {}
    for node in tree.body:
        if isinstance(node, ast.Assign) and isinstance(node.value, ast.Constant) \
                and isinstance(node.value.value, str):
            for target in node.targets:
                if isinstance(target, ast.Name):
                    out[target.id] = node.value.value
        elif isinstance(node, ast.ImportFrom):
            name = importlib.util.resolve_name("." * node.level + (node.module or ""),
                                               package)
            module = importlib.import_module(name)
            for alias in node.names:
                value = getattr(module, alias.name, None)
                if isinstance(value, str):
                    out[alias.asname or alias.name] = value
    return out


def emitted_codes() -> dict[str, set[str]]:
    """Code -> the files whose ``Flag(code, ...)`` calls name it (a literal or a constant).

    Calls whose code is an attribute (``Flag(f.code, ...)``: a flag passed on with a new
    message) add no code of their own.
    """
    found: dict[str, set[str]] = {}
    for folder in SOURCES:
        for path in folder.rglob("*.py"):
            tree = ast.parse(path.read_text(encoding="utf-8"))
            calls = [node for node in ast.walk(tree)
                     if isinstance(node, ast.Call) and isinstance(node.func, ast.Name)
                     and node.func.id == "Flag" and node.args]
            names = _constants(tree, _package(path)) if calls else {}
            for node in calls:
                arg = node.args[0]
                if isinstance(arg, ast.Constant):
                    code = arg.value
                elif isinstance(arg, ast.Name):
                    assert arg.id in names, f"{path}: Flag code {arg.id} is not a constant"
                    code = names[arg.id]
                else:
                    continue
                found.setdefault(code, set()).add(str(path.relative_to(ROOT)))
    return found


def documented_codes() -> set[str]:
    text = (ROOT / "docs" / "architecture.md").read_text(encoding="utf-8")
    section = text.split("\n## Flags\n", 1)[1].split("\n## ", 1)[0]
    return set(re.findall(r"^\| `([a-z0-9-]+)` \|", section, flags=re.M))


def test_every_emitted_code_is_documented_and_every_documented_code_emitted() -> None:
    emitted = emitted_codes()
    assert {"out-of-domain", "timeouts", "too-little-evidence"} <= set(emitted)
    assert set(emitted) == documented_codes(), emitted


def test_shared_codes_come_from_the_core() -> None:
    """A code two packages emit is a core constant, not two copies of a string."""
    from famsec_core import values

    core = {values.OUT_OF_DOMAIN, values.TOO_LITTLE_EVIDENCE, values.NOT_UNDERSTOOD}
    for code, files in emitted_codes().items():
        packages = {Path(f).parts[0] if f.startswith("famsec_core") else Path(f).parts[1]
                    for f in files}
        if len(packages) > 1:
            assert code in core, (code, files)
