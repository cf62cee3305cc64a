"""The kit's hypothesis profiles, and the rule the root conftest.py picks one by."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import settings

from famsec_core.testing.profiles import (
    CI_PROFILE,
    DEV_PROFILE,
    profile_from_environment,
    register_profiles,
)

ROOT = Path(__file__).resolve().parents[1]

_PROBE = """
import hypothesis, runpy
from hypothesis import settings
runpy.run_path({conftest!r})
s = settings()
print(settings.get_current_profile_name(), s.max_examples, s.derandomize, s.deadline,
      s.database, s.print_blob)
"""


def test_this_run_uses_the_chosen_profile() -> None:
    assert settings.get_current_profile_name() == profile_from_environment()


def test_ci_profile_settings() -> None:
    register_profiles()
    ci = settings.get_profile(CI_PROFILE)
    assert ci.max_examples == 200
    assert ci.derandomize is True
    assert ci.deadline is None
    assert ci.database is None
    assert ci.print_blob is True


def test_dev_profile_is_fast() -> None:
    register_profiles()
    dev = settings.get_profile(DEV_PROFILE)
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
    # after our conftest runs, the kit's famsec-ci (200 examples) must be the active one.
    name, examples, derandomize, deadline, database, blob = _probe({"CI": "true"})
    assert name == CI_PROFILE
    assert int(examples) == 200
    assert (derandomize, deadline, database, blob) == ("True", "None", "None", "True")


@pytest.mark.parametrize(("env", "profile"), [
    ({}, DEV_PROFILE),
    ({"CI": "false"}, DEV_PROFILE),
    ({"CI": "1", "FAMSEC_HYPOTHESIS_PROFILE": DEV_PROFILE}, DEV_PROFILE),
    ({"FAMSEC_HYPOTHESIS_PROFILE": CI_PROFILE}, CI_PROFILE),
])
def test_profile_selection(env: dict[str, str], profile: str) -> None:
    assert _probe(env)[0] == profile
    assert profile_from_environment(env) == profile


def test_an_unknown_profile_is_refused() -> None:
    with pytest.raises(subprocess.CalledProcessError) as err:
        _probe({"FAMSEC_HYPOTHESIS_PROFILE": "nonsense"})
    assert "is not a hypothesis profile" in err.value.stderr
