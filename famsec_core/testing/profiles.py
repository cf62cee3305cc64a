"""The hypothesis profiles of the kit, by name (needs ``famsec[test]``).

- ``famsec-ci``: 200 examples per property, derandomised (the same examples on every
  run), no deadline, no example database, a reproduction blob printed for each failure;
- ``famsec-dev``: 30 examples per property, no deadline, for quick runs while editing.

Registering them does not load either; :func:`load_profile` does. The pytest plugin
loads one when asked (``pytest --famsec-profile famsec-ci``, or hypothesis's own
``--hypothesis-profile famsec-ci``); :func:`profile_from_environment` is the rule
famsec's own suite uses.
"""

from __future__ import annotations

import os
from collections.abc import Mapping

from hypothesis import HealthCheck, settings

__all__ = ["CI_PROFILE", "DEV_PROFILE", "PROFILES", "CI_EXAMPLES", "DEV_EXAMPLES",
           "PROFILE_ENV", "register_profiles", "load_profile", "profile_from_environment",
           "in_ci"]

#: The profile for CI: derandomised, CI_EXAMPLES examples per property.
CI_PROFILE = "famsec-ci"
#: The profile for development: DEV_EXAMPLES examples per property.
DEV_PROFILE = "famsec-dev"
#: Examples per property in ``famsec-ci`` and ``famsec-dev``.
CI_EXAMPLES = 200
#: Examples per property in ``famsec-dev``.
DEV_EXAMPLES = 30
#: The profiles' names.
PROFILES = (CI_PROFILE, DEV_PROFILE)
#: Environment variable that names the profile, overriding the CI detection.
PROFILE_ENV = "FAMSEC_HYPOTHESIS_PROFILE"


def register_profiles() -> None:
    """Register ``famsec-ci`` and ``famsec-dev`` with hypothesis (idempotent)."""
    settings.register_profile(CI_PROFILE, max_examples=CI_EXAMPLES, derandomize=True,
                              deadline=None, database=None, print_blob=True,
                              suppress_health_check=[HealthCheck.too_slow])
    # Every setting that hypothesis's own CI defaults change is stated, so a profile means
    # the same whether or not the CI environment variable is set.
    settings.register_profile(DEV_PROFILE, max_examples=DEV_EXAMPLES, deadline=None,
                              derandomize=False)


def load_profile(name: str) -> None:
    """Register the kit's profiles and load ``name`` (one of them, or any registered)."""
    register_profiles()
    settings.load_profile(name)


def in_ci(env: Mapping[str, str] | None = None) -> bool:
    """Whether the ``CI`` environment variable is set (and not 0, false or no)."""
    env = os.environ if env is None else env
    return env.get("CI", "").strip().lower() not in {"", "0", "false", "no"}


def profile_from_environment(env: Mapping[str, str] | None = None) -> str:
    """``$FAMSEC_HYPOTHESIS_PROFILE`` if set, else ``famsec-ci`` when ``$CI`` is set (and
    not 0/false/no), else ``famsec-dev``."""
    env = os.environ if env is None else env
    explicit = env.get(PROFILE_ENV, "").strip()
    if explicit:
        return explicit
    return CI_PROFILE if in_ci(env) else DEV_PROFILE
