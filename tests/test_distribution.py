"""The one `famsec` distribution: its metadata, without building it (a slow test builds it).

Every folder under plugins/ is a built-in plugin: its package is mapped in the root
pyproject, registered by an entry point in the ``famsec`` group, and listed in the
import-linter contracts that keep plugins independent of each other and of the core.
"""

from __future__ import annotations

import re
import tomllib
from importlib import metadata
from pathlib import Path

import pytest

import famsec_core

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
PLUGIN_DIRS = sorted(p for p in (ROOT / "plugins").iterdir() if p.is_dir())


def _package_of(folder: Path) -> str:
    (package,) = [p.name for p in folder.iterdir()
                  if p.is_dir() and (p / "__init__.py").is_file() and p.name.startswith("famsec_")]
    return package


def _contracts() -> dict[str, dict]:
    return {c["name"]: c for c in PYPROJECT["tool"]["importlinter"]["contracts"]}


def test_every_plugin_folder_is_packaged_and_registered() -> None:
    setuptools = PYPROJECT["tool"]["setuptools"]
    entry_points = PYPROJECT["project"]["entry-points"]["famsec"]
    packages = {_package_of(folder): folder for folder in PLUGIN_DIRS}
    assert set(setuptools["package-dir"]) == {"famsec_core", "famsec_pytest", *packages}
    for package, folder in packages.items():
        assert setuptools["package-dir"][package] == f"plugins/{folder.name}/{package}"
        assert package in setuptools["packages"]
        assert entry_points[folder.name] == f"{package}.plugin", folder.name
        assert (folder / package / "plugin.py").is_file()
    assert set(entry_points) == {folder.name for folder in PLUGIN_DIRS}


def test_every_subpackage_is_listed() -> None:
    # setuptools installs only the packages it is told of: a subpackage left out of the
    # list would be missing from the wheel although the editable install finds it.
    listed = set(PYPROJECT["tool"]["setuptools"]["packages"])
    for top, where in PYPROJECT["tool"]["setuptools"]["package-dir"].items():
        for init in (ROOT / where).rglob("__init__.py"):
            rel = init.parent.relative_to(ROOT / where)
            name = ".".join((top, *rel.parts))
            assert name in listed, f"{name} is not in [tool.setuptools] packages"


def test_the_import_contracts_cover_every_plugin() -> None:
    plugins = {_package_of(folder) for folder in PLUGIN_DIRS}
    contracts = _contracts()
    assert set(PYPROJECT["tool"]["importlinter"]["root_packages"]) == {
        "famsec_core", "famsec_pytest", *plugins}
    core = contracts["The core imports no plugin"]
    assert core["source_modules"] == ["famsec_core", "famsec_pytest"]
    assert set(core["forbidden_modules"]) == plugins
    assert set(contracts["No plugin imports another plugin"]["modules"]) == plugins


def test_the_installed_metadata_matches_the_pyproject() -> None:
    dist = metadata.distribution("famsec")
    assert dist.version == PYPROJECT["project"]["version"] == famsec_core.__version__
    installed = {ep.name: ep.value for ep in dist.entry_points if ep.group == "famsec"}
    assert installed == PYPROJECT["project"]["entry-points"]["famsec"]
    scripts = {ep.name: ep.value for ep in dist.entry_points if ep.group == "console_scripts"}
    assert scripts == {"famsec": "famsec_core.cli:main"}
    pytest_plugins = {ep.name: ep.value for ep in dist.entry_points if ep.group == "pytest11"}
    assert pytest_plugins == {"famsec": "famsec_pytest"}
    extras = set(dist.metadata.get_all("Provides-Extra") or [])
    assert extras == {"figures", "traces", "gym", "dask", "test", "bench", "lint", "docs",
                      "all"}


def _requirement_names(requirements: list[str]) -> dict[str, str]:
    return {re.split(r"[<>=!~\[ ;]", r, maxsplit=1)[0].lower(): r for r in requirements}


def test_runtime_dependencies_are_bounded_and_pinned() -> None:
    deps = _requirement_names(PYPROJECT["project"]["dependencies"])
    assert "xgboost-cpu" in deps and "xgboost" not in deps  # not the 337 MB CUDA build
    pins = _requirement_names([line for line in (ROOT / "constraints.txt").read_text()
                               .splitlines() if line.strip() and not line.startswith("#")])
    for name, req in deps.items():
        assert ">=" in req, f"{req}: no lower bound"
        assert name in pins, f"{name} is not pinned in constraints.txt"
    for tool in ("pip", "setuptools", "ruff", "import-linter", "mypy"):
        assert tool in pins, f"{tool} is not pinned in constraints.txt"
    for extra, reqs in PYPROJECT["project"]["optional-dependencies"].items():
        if extra == "all":
            continue
        for name in _requirement_names(reqs):
            assert name in pins, f"{name} (extra {extra}) is not pinned in constraints.txt"


def test_the_core_ships_its_type_information() -> None:
    assert (ROOT / "famsec_core" / "py.typed").is_file()
    assert "py.typed" in PYPROJECT["tool"]["setuptools"]["package-data"]["*"]


#: Files a package reads at run time, which the wheel must ship as package data.
DATA_SUFFIXES = {".json", ".csv", ".toml", ".txt"}


def test_every_data_file_of_a_package_is_package_data() -> None:
    """Each data file in a package folder matches a [tool.setuptools.package-data] pattern
    (globbed from its package's folder, as setuptools does); tests/test_build.py checks the
    built wheel."""
    setuptools = PYPROJECT["tool"]["setuptools"]
    patterns = setuptools["package-data"]
    for package in setuptools["packages"]:
        top, *sub = package.split(".")
        folder = ROOT / setuptools["package-dir"][top] / Path(*sub)
        shipped = {f for pattern in (*patterns["*"], *patterns.get(package, ()))
                   for f in folder.glob(pattern)}
        data = {f for f in folder.iterdir() if f.suffix in DATA_SUFFIXES} | {
            f for d in folder.iterdir() if d.is_dir() and not (d / "__init__.py").exists()
            and d.name != "__pycache__" for f in d.rglob("*") if f.suffix in DATA_SUFFIXES}
        missing = sorted(str(f.relative_to(ROOT)) for f in data - shipped)
        assert not missing, f"not in [tool.setuptools.package-data]: {missing}"


@pytest.mark.parametrize("folder", PLUGIN_DIRS, ids=lambda p: p.name)
def test_a_built_in_plugin_has_no_distribution_of_its_own(folder: Path) -> None:
    assert not (folder / "pyproject.toml").exists()
    assert not (folder / "setup.py").exists()


def test_the_core_docstring_example_runs() -> None:
    doc = famsec_core.__doc__ or ""
    code = "\n".join(line[4:] for line in doc.split("::", 1)[1].splitlines()
                     if line.startswith("    "))
    namespace: dict[str, object] = {}
    exec(compile(code, "famsec_core.__doc__", "exec"), namespace)
    assert type(namespace["xq"]).__name__ == "SolverQualityFactor"


def test_every_core_module_has_a_layer() -> None:
    contract = _contracts()["The core's layers: each imports only the layers below it"]
    placed = {m.strip() for layer in contract["layers"] for m in layer.split(":")}
    core = ROOT / "famsec_core"
    modules = {f"famsec_core.{p.stem}" for p in core.glob("*.py") if p.stem != "__init__"}
    modules |= {f"famsec_core.{p.parent.name}" for p in core.glob("*/__init__.py")}
    assert modules - placed == set(), "core modules without a layer in the pyproject"
    assert placed - modules == set(), "layers naming modules that do not exist"
