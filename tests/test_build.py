"""The wheel and the sdist build, and each installs into a fresh venv with every component.

Slow (a few minutes: two venvs with numpy, SciPy, scikit-learn, numba and XGBoost); run with
``pytest -m slow tests/test_build.py``. The default suite checks the metadata instead
(tests/test_distribution.py).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
pytestmark = pytest.mark.slow

#: The components the base install (no extras) must list: every one of the paper's.
EXPECTED = {("task", "vip-escort"), ("solver", "value-iteration"), ("solver", "mcts"),
            ("surrogate", "gp"), ("surrogate", "xgboost"), ("surrogate", "mlp"),
            ("command", "reproduce"), ("command", "mission")}


def _run(cmd: list[object], **kw: object) -> subprocess.CompletedProcess[str]:
    return subprocess.run([str(c) for c in cmd], capture_output=True, text=True, check=False,
                          timeout=900, **kw)  # type: ignore[call-overload]


@pytest.fixture(scope="module")
def artifacts(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    """The wheel and the sdist, built from a copy of the tracked files (no build/ left here)."""
    src = tmp_path_factory.mktemp("src")
    files = _run(["git", "ls-files", "-z"], cwd=ROOT).stdout.split("\0")
    for rel in filter(None, files):
        if (ROOT / rel).is_file():
            (src / rel).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / rel, src / rel)
    dist = tmp_path_factory.mktemp("dist")
    # setuptools' PEP 517 hooks, called as a build frontend would; they return file names.
    # (They rewrite sys.argv, so the arguments are read first.)
    code = ("import sys, pathlib; from setuptools import build_meta as b; "
            "dist, names = sys.argv[1:3]; w = b.build_wheel(dist); s = b.build_sdist(dist); "
            "pathlib.Path(names).write_text(w + ' ' + s)")
    names = tmp_path_factory.mktemp("names") / "built.txt"
    out = _run([sys.executable, "-c", code, dist, names], cwd=src)
    assert out.returncode == 0, out.stderr[-3000:]
    wheel, sdist = names.read_text().split()
    return {"wheel": dist / wheel, "sdist": dist / sdist}


def _fresh_venv(where: Path, requirement: Path) -> Path:
    venv.EnvBuilder(with_pip=True).create(where)
    py = where / "bin" / "python"
    out = _run([py, "-m", "pip", "install", "-q", "--disable-pip-version-check",
                "-c", ROOT / "constraints.txt", requirement])
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-3000:]
    return where / "bin"


def _components(bin_dir: Path, cwd: Path) -> set[tuple[str, str]]:
    out = _run([bin_dir / "famsec", "plugins", "--json", "--strict"], cwd=cwd)
    assert out.returncode == 0, out.stdout + out.stderr  # --strict: no plugin failed
    rows = json.loads(out.stdout)
    assert {row["distribution"] for row in rows} == {"famsec"}
    return {(row["kind"], row["name"]) for row in rows}


def test_the_wheel_holds_every_plugin_and_its_data(artifacts: dict[str, Path]) -> None:
    import zipfile

    names = set(zipfile.ZipFile(artifacts["wheel"]).namelist())
    for folder in sorted(p for p in (ROOT / "plugins").iterdir() if p.is_dir()):
        (package,) = [p.name for p in folder.iterdir() if p.name.startswith("famsec_")]
        assert f"{package}/plugin.py" in names
        for data in (folder / package).rglob("*"):
            if data.suffix in {".json", ".csv", ".toml"}:
                assert f"{package}/{data.relative_to(folder / package).as_posix()}" in names
    assert "famsec_core/py.typed" in names
    assert not any(n.startswith(("tests/", "plugins/")) or "/tests/" in n for n in names)


def test_the_wheel_alone_runs_every_component_and_reproduce(
        artifacts: dict[str, Path], tmp_path: Path) -> None:
    bin_dir = _fresh_venv(tmp_path / "venv", artifacts["wheel"])
    work = tmp_path / "work"
    work.mkdir()
    assert _components(bin_dir, work) >= EXPECTED
    env = {**os.environ, "FAMSEC_STORE": str(tmp_path / "store")}
    out = _run([bin_dir / "famsec", "reproduce", "1", "--preset", "smoke", "--quiet",
                "--workers", "1", "--out", work / "out"], cwd=work, env=env)
    assert out.returncode == 0, out.stderr
    # No extras: no figures (one note says which extra draws them), data and report.
    assert "pip install 'famsec[figures]'" in out.stderr
    assert (work / "out" / "report.html").is_file()
    assert list((work / "out").rglob("*.png")) == []


def test_the_sdist_installs_with_every_component(artifacts: dict[str, Path],
                                                 tmp_path: Path) -> None:
    bin_dir = _fresh_venv(tmp_path / "venv", artifacts["sdist"])
    work = tmp_path / "work"
    work.mkdir()
    assert _components(bin_dir, work) >= EXPECTED
