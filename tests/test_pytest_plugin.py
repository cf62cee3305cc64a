"""famsec's pytest plugin (famsec_pytest): free to load, profiles, fixture, conformance items."""

from __future__ import annotations

import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

PROBE = '''
import sys

def test_loading_the_plugin_imported_nothing(request):
    assert request.config.pluginmanager.has_plugin("famsec")
    assert [m for m in ("famsec_core", "hypothesis", "numpy") if m in sys.modules] == []
'''

PROFILE = '''
from hypothesis import settings

def test_profile():
    s = settings()
    assert (settings.get_current_profile_name(), s.max_examples, s.derandomize) == {want!r}
'''

FIXTURE = '''
def test_registry(famsec_registry):
    assert ("task", "bandit") in {(e.kind, e.name) for e in famsec_registry.entries()}
'''


def _pytest(folder: Path, *args: str) -> subprocess.CompletedProcess[str]:
    # A project of its own (no famsec conftest, no famsec pyproject): what a user's looks like.
    (folder / "pytest.ini").write_text("[pytest]\n")
    return subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider",
                           *args], cwd=folder, capture_output=True, text=True, timeout=600,
                          check=False)


def _write(folder: Path, name: str, code: str) -> None:
    (folder / name).write_text(textwrap.dedent(code))


def test_loading_costs_nothing(tmp_path: Path) -> None:
    _write(tmp_path, "test_probe.py", PROBE)
    out = _pytest(tmp_path)
    assert out.returncode == 0, out.stdout + out.stderr
    assert "famsec: hypothesis profile" not in out.stdout


@pytest.mark.parametrize(("args", "want"), [
    (("--famsec-profile", "famsec-ci", "-v"), ("famsec-ci", 200, True)),
    (("--hypothesis-profile", "famsec-dev"), ("famsec-dev", 30, False)),
])
def test_profiles_by_name(tmp_path: Path, args: tuple[str, ...],
                          want: tuple[str, int, bool]) -> None:
    _write(tmp_path, "test_profile.py", PROFILE.format(want=want))
    out = _pytest(tmp_path, *args)
    assert out.returncode == 0, out.stdout + out.stderr
    if "-v" in args:
        assert f"famsec: hypothesis profile {want[0]}" in out.stdout


def test_registry_fixture_and_conformance_items(tmp_path: Path) -> None:
    _write(tmp_path, "test_fixture.py", FIXTURE)
    out = _pytest(tmp_path, "--famsec-conformance", "--famsec-plugin", "bandit", "-k",
                  "registry or task-bandit", "-rA")
    assert out.returncode == 0, out.stdout + out.stderr
    assert "PASSED famsec-conformance::task-bandit" in out.stdout
    assert "2 passed" in out.stdout
