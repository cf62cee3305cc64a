"""Upper and lower partial moments of outcome samples about a threshold (Aitken et al. 2016).

::

    UPM = (1/n) sum max(R_i - theta, 0)      LPM = (1/n) sum max(theta - R_i, 0)
    score = (rho^k - 1) / (rho^k + 1),  rho = UPM / LPM;  LPM = 0 -> 1, else UPM = 0 -> -1

The outcome assessment x_O scores one set of samples this way; past performance x_P
scores similarity-weighted moments of past runs. ``form="absolute"`` is the authors'
code: it sums ``|R_i|`` over the samples above theta (UPM) and below theta (LPM) instead
of the distances to theta; a sample equal to theta counts on neither side. Both forms
agree for theta = 0.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from ..errors import EvidenceError, ParameterError
from ..params import Param

__all__ = ["FORMS", "UPM_LPM_PARAMS", "partial_moments", "upm_lpm_score"]

#: ``shifted``: Aitken et al. 2016's (R_i - theta); ``absolute``: the authors' code's |R_i|.
FORMS = ("shifted", "absolute")

#: The parameters of a UPM/LPM score: threshold ``theta``, slope ``k`` and ``form``.
UPM_LPM_PARAMS = (
    Param("theta", float, 0.0, "minimally acceptable cumulative reward"),
    Param("k", float, 1.0, "slope: x_O = (rho^k - 1) / (rho^k + 1)", low=0, high=1e6,
          low_open=True),
    Param("form", str, "shifted", "'shifted': sums of (R_i - theta) (Aitken et al. 2016); "
          "'absolute': sums of |R_i| on each side of theta (the authors' code)",
          choices=FORMS),
)


def _samples(samples: Any) -> np.ndarray:
    arr = np.asarray(samples, dtype=float)
    if arr.ndim == 0:
        arr = arr.reshape(1)
    if arr.shape[-1] == 0:
        raise EvidenceError("reward samples are empty; at least one sample is needed")
    if not np.all(np.isfinite(arr)):
        raise EvidenceError(f"reward samples hold {float(arr[~np.isfinite(arr)][0])!r}; rewards "
                            "must be finite numbers")
    return arr


def _check_theta(theta: float) -> float:
    theta = float(theta)
    if not np.isfinite(theta):
        raise ParameterError(f"parameter 'theta' = {theta!r}; expected a finite number")
    return theta


def partial_moments(samples: Any, theta: float = 0.0, form: str = "shifted"
                    ) -> tuple[np.ndarray, np.ndarray]:
    """``(UPM, LPM)`` of ``samples`` about ``theta``, over the last axis (vectorised)."""
    x = _samples(samples)
    theta = _check_theta(theta)
    if form == "shifted":
        upm = np.maximum(x - theta, 0.0).mean(axis=-1)
        lpm = np.maximum(theta - x, 0.0).mean(axis=-1)
    elif form == "absolute":
        ax = np.abs(x)
        upm = np.where(x > theta, ax, 0.0).mean(axis=-1)
        lpm = np.where(x < theta, ax, 0.0).mean(axis=-1)
    else:
        raise ParameterError(f"form = {form!r}; expected one of {', '.join(FORMS)}")
    return upm, lpm


def upm_lpm_score(upm: Any, lpm: Any, k: float = 1.0) -> np.ndarray:
    """``(rho^k - 1) / (rho^k + 1)`` with ``rho = UPM / LPM``, as ``tanh(k/2 ln rho)``.

    ``LPM = 0`` gives 1, otherwise ``UPM = 0`` gives -1 (vectorised).
    """
    if not (np.isfinite(k) and k > 0):
        raise ParameterError(f"parameter 'k' = {k!r}; expected a finite number > 0")
    upm, lpm = np.asarray(upm, dtype=float), np.asarray(lpm, dtype=float)
    if np.any(upm < 0) or np.any(lpm < 0) or not (np.all(np.isfinite(upm))
                                                  and np.all(np.isfinite(lpm))):
        raise EvidenceError("UPM and LPM must be finite numbers >= 0")
    with np.errstate(all="ignore"):          # log(0) and inf - inf are replaced below
        value = np.tanh(0.5 * k * (np.log(upm) - np.log(lpm)))
    result: np.ndarray = np.where(lpm == 0, 1.0, np.where(upm == 0, -1.0, value))
    return result
