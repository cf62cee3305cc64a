"""Project-wide pytest setup: famsec's own suite runs with the testing kit's profiles.

The profiles are the kit's (:mod:`famsec_core.testing.profiles`): ``famsec-ci`` (200
examples per property, derandomised, no deadline, no example database, a reproduction
blob per failure) when the ``CI`` environment variable is set (``.ci/run`` sets it), else
``famsec-dev`` (30 examples, no deadline). ``FAMSEC_HYPOTHESIS_PROFILE`` names one
explicitly (``famsec-ci``, ``famsec-dev`` or hypothesis's ``default``).

Hypothesis loads a built-in profile named ``ci`` by itself when ``CI`` is set; the explicit
``load_profile`` below makes ours the active one whatever hypothesis chose at import.
"""

from __future__ import annotations

import os
import sys

# One BLAS/OpenMP thread per test process unless the caller says otherwise: on the
# project's 2-core machines, busy-waiting BLAS threads competing with other processes
# made small model fits many times slower. Set before numpy is first imported (famsec's
# pytest plugin imports nothing, so numpy is not loaded yet).
if "numpy" not in sys.modules:
    for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(_var, "1")

from famsec_core.testing.profiles import (
    PROFILE_ENV,
    PROFILES,
    load_profile,
    profile_from_environment,
)

_profile = profile_from_environment()
if _profile not in {*PROFILES, "default"}:
    raise RuntimeError(f"{PROFILE_ENV}={_profile!r} is not a hypothesis profile; expected "
                       f"{', '.join(PROFILES)} or default")
load_profile(_profile)


def pytest_collection_modifyitems(config, items):
    """Tests on a dask cluster run last: a dask client leaves threads in this process, and
    the engine forks its local workers only from a single-threaded process."""
    items.sort(key=lambda item: "dask_client" in getattr(item, "fixturenames", ()))
