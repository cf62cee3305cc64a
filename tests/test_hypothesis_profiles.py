"""The hypothesis profiles registered in the root conftest.py are the ones in effect."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]

_PROBE = """
import hypothesis, runpy
from hypothesis import settings
runpy.run_path({conftest!r})
s = settings()
print(settings.get_current_profile_name(), s.max_examples, s.derandomize, s.deadline,
      s.database, s.print_blob)
"""


def _expected_profile() -> str:
    explicit = os.environ.get("FAMSEC_HYPOTHESIS_PROFILE", "").strip()
    if explicit:
        return explicit
    ci = os.environ.get("CI", "").strip().lower() not in {"", "0", "false", "no"}
    return "ci" if ci else "dev"


def test_this_run_uses_the_chosen_profile() -> None:
    assert settings.get_current_profile_name() == _expected_profile()


def test_ci_profile_settings() -> None:
    ci = settings.get_profile("ci")
    assert ci.max_examples >= 200
    assert ci.derandomize is True
    assert ci.deadline is None
    assert ci.database is None
    assert ci.print_blob is True


def test_dev_profile_is_fast() -> None:
    dev = settings.get_profile("dev")
    assert dev.max_examples <= 50
    assert dev.deadline is None


def _probe(env: dict[str, str]) -> list[str]:
    full = {k: v for k, v in os.environ.items()
            if k not in {"CI", "FAMSEC_HYPOTHESIS_PROFILE"}}
    full.update(env)
    code = _PROBE.format(conftest=str(ROOT / "conftest.py"))
    out = subprocess.run([sys.executable, "-c", code], env=full, capture_output=True,
                         text=True, check=True)
    return out.stdout.split()


def test_ours_beats_hypothesis_builtin_ci_profile() -> None:
    # With CI set, hypothesis activates its own 'ci' profile (100 examples) at import;
    # after our conftest runs, ours (>= 200 examples) must be the active one.
    name, examples, derandomize, deadline, database, blob = _probe({"CI": "true"})
    assert name == "ci"
    assert int(examples) >= 200
    assert (derandomize, deadline, database, blob) == ("True", "None", "None", "True")


@pytest.mark.parametrize(("env", "profile"), [
    ({}, "dev"),
    ({"CI": "false"}, "dev"),
    ({"CI": "1", "FAMSEC_HYPOTHESIS_PROFILE": "dev"}, "dev"),
    ({"FAMSEC_HYPOTHESIS_PROFILE": "ci"}, "ci"),
])
def test_profile_selection(env: dict[str, str], profile: str) -> None:
    assert _probe(env)[0] == profile
