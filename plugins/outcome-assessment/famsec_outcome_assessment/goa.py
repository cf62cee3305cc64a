"""Generalized outcome assessment (Conlon et al. 2022), an x_O factor.

Ordinal outcome classes 1..M come from bin edges over the cumulative reward. The
``edges`` parameter lists the M - 1 finite interior edges ``e_1 < ... < e_(M-1)``; the
outer edges are implicit, ``e_0 = -inf`` and ``e_M = +inf``, so every reward falls in a
class: class 1 is ``(-inf, e_1)``, class i is ``[e_(i-1), e_i)``, class M is
``[e_(M-1), +inf)`` (a reward equal to an edge goes to the higher class). With the lowest
acceptable class z*::

    D_LPM = sum_{i < z*} (z* - i) p_i        D_UPM = sum_{i >= z*} (i - z* + 1) p_i
    GOA   = 2 / (1 + exp(-ln(D_UPM / D_LPM))) - 1 = (D_UPM - D_LPM) / (D_UPM + D_LPM)

with D_LPM = 0 -> 1 and D_UPM = 0 -> -1. Two classes give GOA = 2 P(success) - 1.
"""

from __future__ import annotations

import itertools
import math
from typing import Any

import numpy as np

from famsec_core import (
    EvidenceError,
    Factor,
    FactorResult,
    OutcomeEvidence,
    Param,
    ParameterError,
    ParamSpec,
)
from famsec_core.stats import BOOTSTRAP_PARAMS, bootstrap, percentile_interval, row_counts

from .goa_scale import GOA_SCALE_PARAMS, goa_scale

__all__ = [
    "parse_edges",
    "class_index",
    "class_probabilities",
    "goa_moments",
    "goa",
    "GoaFactor",
]


def parse_edges(text: str) -> tuple[float, ...]:
    """Parse ``"e1,e2,..."`` into strictly ascending finite floats; raise ValueError."""
    parts = [p.strip() for p in str(text).split(",")]
    if not parts or any(p == "" for p in parts):
        raise ValueError(f"cannot read edges {text!r}; expected comma-separated numbers such "
                         "as '0' or '-1000,0,1000'")
    edges = []
    for p in parts:
        try:
            e = float(p)
        except ValueError:
            raise ValueError(f"edge {p!r} in {text!r} is not a number") from None
        if not math.isfinite(e):
            raise ValueError(f"edge {p!r} in {text!r} is not finite; list only the interior "
                             "edges (the outer classes are open: (-inf, e_1) and "
                             "[e_last, +inf))")
        edges.append(e)
    for a, b in itertools.pairwise(edges):
        if not a < b:
            raise ValueError(f"edges {text!r} must be strictly ascending ({a!r} then {b!r})")
    return tuple(edges)


def _canonical_edges(text: str) -> str:
    return ",".join(repr(e) for e in parse_edges(text))


def class_index(samples: Any, edges: Any) -> np.ndarray:
    """0-based class of each sample: ``searchsorted(edges, x, side='right')`` in 0..M-1."""
    x = np.asarray(samples, dtype=float)
    if not np.all(np.isfinite(x)):
        raise EvidenceError("reward samples must be finite numbers")
    return np.searchsorted(np.asarray(edges, dtype=float), x, side="right")


def class_probabilities(samples: Any, edges: Any) -> np.ndarray:
    """Class probabilities ``p_1..p_M`` of ``samples`` (last axis), M = len(edges) + 1."""
    x = np.asarray(samples, dtype=float)
    if x.ndim == 0 or x.shape[-1] == 0:
        raise EvidenceError("reward samples are empty; at least one sample is needed")
    return row_counts(class_index(x, edges), len(edges) + 1) / x.shape[-1]


def _check_probs(probs: Any, z_star: int) -> tuple[np.ndarray, int]:
    p = np.asarray(probs, dtype=float)
    if p.ndim == 0 or p.shape[-1] == 0:
        raise EvidenceError("GOA needs at least one class probability")
    if not np.all(np.isfinite(p)) or np.any(p < 0):
        raise EvidenceError("class probabilities must be finite numbers >= 0")
    if not np.allclose(p.sum(axis=-1), 1.0, rtol=0, atol=1e-9):
        raise EvidenceError("class probabilities must sum to 1")
    m = p.shape[-1]
    if isinstance(z_star, bool) or int(z_star) != z_star or not 1 <= z_star <= m:
        raise ParameterError(f"z_star = {z_star!r}; expected an integer class in 1..{m}")
    return p, int(z_star)


def goa_moments(probs: Any, z_star: int) -> tuple[np.ndarray, np.ndarray]:
    """``(D_LPM, D_UPM)`` of class probabilities (last axis) about class ``z_star`` (1-based)."""
    p, z = _check_probs(probs, z_star)
    i = np.arange(1, p.shape[-1] + 1)
    w_lpm = np.where(i < z, z - i, 0)
    w_upm = np.where(i >= z, i - z + 1, 0)
    return (p * w_lpm).sum(axis=-1), (p * w_upm).sum(axis=-1)


def goa(probs: Any, z_star: int) -> np.ndarray:
    """GOA in [-1, 1] of class probabilities (last axis); vectorised over leading axes."""
    d_lpm, d_upm = goa_moments(probs, z_star)
    with np.errstate(divide="ignore", invalid="ignore"):
        value = (d_upm - d_lpm) / (d_upm + d_lpm)
    return np.where(d_lpm == 0, 1.0, np.where(d_upm == 0, -1.0, value))


def _class_label(i: int, edges: tuple[float, ...]) -> str:
    lo = "-inf" if i == 0 else f"{edges[i - 1]:g}"
    hi = "+inf" if i == len(edges) else f"{edges[i]:g}"
    return f"({lo}, {hi})" if i == 0 else f"[{lo}, {hi})"


class GoaFactor(Factor):
    """x_O by generalized outcome assessment over ordinal reward classes.

    The label follows the GOA scale on the [0, 1] rescaling ``(GOA + 1) / 2``; the
    interval is a percentile bootstrap over the episodes (on the GOA scale, [-1, 1]).
    """

    name = "goa"
    summary = "x_O: generalized outcome assessment over ordinal reward classes (Conlon 2022)"
    factor_kind = "x_O"
    evidence = OutcomeEvidence
    params = ParamSpec((
        Param("edges", str, "0", "comma-separated finite interior class edges, ascending; "
              "outer classes are open: (-inf, e_1), ..., [e_last, +inf)",
              validator=_canonical_edges),
        Param("z_star", int, 2, "lowest acceptable class (1-based, <= number of edges + 1)",
              low=1),
        *GOA_SCALE_PARAMS, *BOOTSTRAP_PARAMS,
    ))

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._edges = parse_edges(self.options["edges"])
        m = len(self._edges) + 1
        if self.options["z_star"] > m:
            raise ParameterError(
                f"{self.label()} parameter 'z_star' = {self.options['z_star']!r}; the "
                f"{len(self._edges)} edge(s) {self.options['edges']!r} make {m} classes, so "
                f"z_star must be in 1..{m}")
        self._scale = goa_scale(self.options, owner=self.label())

    def compute(self, evidence: OutcomeEvidence) -> FactorResult:
        o = self.options
        x = evidence.outcomes.samples
        edges, z = self._edges, o["z_star"]
        m = len(edges) + 1
        idx = class_index(x, edges)
        counts = np.bincount(idx, minlength=m)
        probs = counts / x.size
        d_lpm, d_upm = goa_moments(probs, z)
        value = float(goa(probs, z))
        interval = None
        if o["resamples"] > 0:
            def stat(rows: np.ndarray) -> np.ndarray:
                return goa(row_counts(idx[rows], m) / x.size, z)

            values = bootstrap(stat, [x.size], o["resamples"], o["seed"])
            interval = percentile_interval(
                values, o["level"], f"percentile bootstrap over episodes ({o['resamples']} "
                f"resamples, seed {o['seed']}), on the GOA scale [-1, 1]")
        inputs = {
            "classes": [{"class": i + 1, "rewards": _class_label(i, edges),
                         "count": int(counts[i]), "p": float(probs[i]),
                         "acceptable": i + 1 >= z} for i in range(m)],
            "z_star": z, "edges": list(edges), "D_LPM": float(d_lpm), "D_UPM": float(d_upm),
            "goa_01": (value + 1.0) / 2.0, "n": int(x.size),
            "bootstrap": {"resamples": o["resamples"], "level": o["level"], "seed": o["seed"]},
        }
        return FactorResult(factor=self.name, kind=self.factor_kind, value=value,
                            label=self._scale.label((value + 1.0) / 2.0), inputs=inputs,
                            params=self.params.to_json(self.options), interval=interval)
