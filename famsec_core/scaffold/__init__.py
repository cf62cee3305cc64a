"""``famsec new plugin``: the files of a new third-party plugin distribution.

:func:`create_plugin` writes a folder with a pyproject (the ``famsec`` entry point and a
dependency on famsec), the plugin module, one working skeleton per kind asked for
(:data:`KINDS`), a README and a tests file that uses the testing kit. The generated
plugin installs (``pip install -e '.[test]'``), is listed by ``famsec plugins`` and its
tests pass as generated.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from string import Template

from ..compat import PLUGIN_API_VERSION
from ..errors import ParameterError
from . import templates as t
from .names import PluginNames, plugin_names

__all__ = ["KINDS", "PluginNames", "plugin_names", "famsec_requirement", "create_plugin"]

#: The kinds a skeleton exists for, and the module, class suffix and template of each.
KINDS = {"task": ("task", "Task", t.TASK), "solver": ("solver", "Solver", t.SOLVER),
         "factor": ("factor", "Factor", t.FACTOR)}
_TESTS = {"task": t.TEST_TASK, "solver": t.TEST_SOLVER, "factor": t.TEST_FACTOR}
_KIT = {"task": ("check_task", "check_task_properties"),
        "solver": ("check_solver", "check_solver_properties"),
        "factor": ("check_factor", "check_factor_properties")}


def famsec_requirement() -> str:
    """``famsec>=X.Y,<X.Y+1`` for famsec ``0.Y`` (a plugin API major step comes with a
    new ``Y``), ``famsec>=X.Y,<X+1`` from 1.0 on."""
    from .. import __version__

    parts = [int(p) for p in __version__.split(".")[:2] if p.isdigit()]
    major, minor = [*parts, 0, 0][:2]
    upper = f"{major}.{minor + 1}" if major == 0 else f"{major + 1}"
    return f"famsec>={major}.{minor},<{upper}"


def _kinds(kinds: Sequence[str]) -> list[str]:
    chosen = [k.strip() for k in kinds if k.strip()]
    unknown = [k for k in chosen if k not in KINDS]
    if unknown or not chosen:
        raise ParameterError(f"--kinds {','.join(chosen) or '(none)'}: expected one or more "
                             f"of {', '.join(KINDS)}")
    return [k for k in KINDS if k in chosen]


def _files(names: PluginNames, kinds: list[str]) -> dict[str, str]:
    pkg, title = names.package, names.title
    classes = {k: f"{title}{KINDS[k][1]}" for k in kinds}
    values = {
        "plugin": names.plugin, "distribution": names.distribution, "package": pkg,
        "Title": title, "api": PLUGIN_API_VERSION, "famsec_requirement": famsec_requirement(),
        "kinds_text": ", ".join(f"a {k}" for k in kinds),
    }
    imports = "".join(f"from .{KINDS[k][0]} import {classes[k]}\n" for k in sorted(kinds))
    files = {
        "pyproject.toml": Template(t.PYPROJECT).substitute(values),
        ".gitignore": t.GITIGNORE,
        f"{pkg}/__init__.py": Template(t.INIT).substitute(
            values, imports=imports, exports=", ".join(f'"{c}"' for c in sorted(classes.values()))),
        f"{pkg}/plugin.py": Template(t.PLUGIN).substitute(
            values, imports=imports,
            hook_names="".join(f'\n    "famsec_register_{k}s",' for k in sorted(kinds)),
            hooks="".join(Template(t.HOOK).substitute(kind=k, cls=classes[k]) for k in kinds)),
    }
    for k in kinds:
        files[f"{pkg}/{KINDS[k][0]}.py"] = Template(KINDS[k][2]).substitute(values)
    listed = "\n".join(f"- {k} `{_component_name(names, k)}` (`{pkg}.{KINDS[k][0]}."
                       f"{classes[k]}`)" for k in kinds)
    files["README.md"] = Template(t.README).substitute(values, components_text=listed)
    kit = sorted({name for k in kinds for name in _KIT[k]} | {"check_param_properties"}
                 | ({"ChainTask"} if "solver" in kinds and "task" not in kinds else set()))
    solver_task = f"{classes['task']}()" if "task" in kinds else "ChainTask()"
    registered = "".join(f'\n        ("{k}", "{_component_name(names, k)}"),' for k in kinds)
    tests = "".join(Template(_TESTS[k]).substitute(values, solver_task=solver_task)
                    for k in kinds)
    files["tests/test_plugin.py"] = Template(t.TESTS).substitute(
        values, kit_imports="".join(f"    {n},\n" for n in kit).rstrip("\n"),
        imports=f"from {pkg} import {', '.join(sorted(classes.values()))}\n",
        registered=registered, tests=tests)
    return files


def _component_name(names: PluginNames, kind: str) -> str:
    return {"task": names.plugin, "solver": f"{names.plugin}-greedy",
            "factor": f"{names.plugin}-goal-rate"}[kind]


def create_plugin(name: str, kinds: Sequence[str] = tuple(KINDS), where: str | Path = "."
                  ) -> Path:
    """Write the plugin ``name`` into ``where/famsec-<name>`` and return that folder.

    Refuses (ParameterError) a name that is not a valid distribution or package name,
    an unknown kind, and a folder that exists already.
    """
    names = plugin_names(name)
    chosen = _kinds(kinds)
    base = Path(where)
    if base.exists() and not base.is_dir():
        raise ParameterError(f"{str(base)!r} is a file; expected a folder to create the "
                             "plugin in")
    root = base / names.distribution
    if root.exists():
        raise ParameterError(f"{str(root)!r} exists already; choose another name or folder")
    files = _files(names, chosen)
    for rel, text in files.items():
        path = root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(text, encoding="utf-8")
    return root
