"""Project-wide pytest setup: the hypothesis profiles every test suite in the repository uses.

Profiles (``FAMSEC_HYPOTHESIS_PROFILE`` picks one explicitly):

- ``ci``: used when the ``CI`` environment variable is set (``.ci/run`` sets it). At least
  200 examples per property, derandomised (the same examples on every run), no deadline,
  no example database, and a reproduction blob printed for every failure.
- ``dev``: the local default. 30 examples per property and no deadline, so the whole
  suite stays quick while editing.

Hypothesis loads a built-in profile named ``ci`` by itself when ``CI`` is set; registering
ours under the same name replaces it, and the explicit ``load_profile`` below makes ours
the active one whatever hypothesis chose at import.
"""

from __future__ import annotations

import os
import sys

# One BLAS/OpenMP thread per test process unless the caller says otherwise: on the
# project's 2-core machines, busy-waiting BLAS threads competing with other processes
# made small model fits many times slower. Set before numpy is first imported.
if "numpy" not in sys.modules:
    for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")

from hypothesis import HealthCheck, settings

#: Environment variable that selects a profile by name, overriding the CI detection.
PROFILE_ENV = "FAMSEC_HYPOTHESIS_PROFILE"
#: Examples per property in the ``ci`` profile.
CI_EXAMPLES = 200
#: Examples per property in the ``dev`` profile.
DEV_EXAMPLES = 30

settings.register_profile(
    "ci",
    max_examples=CI_EXAMPLES,
    derandomize=True,
    deadline=None,
    database=None,
    print_blob=True,
    suppress_health_check=[HealthCheck.too_slow],
)
settings.register_profile("dev", max_examples=DEV_EXAMPLES, deadline=None)


def _in_ci() -> bool:
    return os.environ.get("CI", "").strip().lower() not in {"", "0", "false", "no"}


def chosen_profile() -> str:
    """The profile in use: ``$FAMSEC_HYPOTHESIS_PROFILE``, else ``ci`` on CI, else ``dev``."""
    explicit = os.environ.get(PROFILE_ENV, "").strip()
    if explicit:
        return explicit
    return "ci" if _in_ci() else "dev"


_profile = chosen_profile()
if _profile not in {"ci", "dev", "default"}:
    raise RuntimeError(f"{PROFILE_ENV}={_profile!r} is not a hypothesis profile; expected ci, "
                       "dev or default")
settings.load_profile(_profile)
