"""x_I, interpretation: how sharp the interpreter's distribution over mission profiles is.

With ``K`` profiles and probabilities ``p`` (``p_(1) >= p_(2)`` the two largest), a
sharpness ``s`` in [0, 1] (0 for the uniform distribution, 1 for a certain one) is
mapped to ``x_I = 2 s - 1``:

- ``max-probability`` (default): ``s = (K p_(1) - 1) / (K - 1)``, where the top
  probability sits between chance (1/K) and certainty;
- ``entropy``: ``s = 1 - H(p) / ln K``;
- ``margin``: ``s = p_(1) - p_(2)`` (an even split between two readings gives -1).

A command the interpreter did not understand (``known`` false) is capped at
``unknown_cap`` and labelled "not understood", whatever the distribution. One profile
(K = 1) is certain: s = 1.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

from famsec_core import (
    EvidenceError,
    Factor,
    FactorResult,
    Flag,
    InterpretationEvidence,
    Param,
    ParamSpec,
    VerbalScale,
)
from famsec_core.values import NOT_UNDERSTOOD as FLAG_NOT_UNDERSTOOD

__all__ = ["MEASURES", "SCALE", "ProfileSharpnessFactor", "sharpness"]

#: The sharpness measures of the reading's profile probabilities (parameter ``measure``).
MEASURES = ("max-probability", "entropy", "margin")
NOT_UNDERSTOOD = "not understood"

#: Verbal labels of x_I (value < bound gets the label). With three profiles and the
#: default measure, x_I = 3 p_max - 2: "clearly understood" from p_max = 0.9,
#: "understood" from 0.8, "tentatively understood" from 2/3, "ambiguous" from 0.5.
SCALE = VerbalScale(bounds=(-0.5, 0.0, 0.4, 0.7),
                    labels=(NOT_UNDERSTOOD, "ambiguous", "tentatively understood",
                            "understood"),
                    top="clearly understood", strict=(True, True, True, True))


def sharpness(p: np.ndarray, measure: str) -> float:
    """The sharpness ``s`` in [0, 1] of a probability vector (see the module docstring)."""
    p = np.asarray(p, dtype=float)
    k = p.size
    if k == 1:
        return 1.0
    if measure == "max-probability":
        s = (k * float(p.max()) - 1.0) / (k - 1)
    elif measure == "entropy":
        nz = p[p > 0]
        s = 1.0 - float(-(nz * np.log(nz)).sum()) / math.log(k)
    elif measure == "margin":
        top2 = np.sort(p)[-2:]
        s = float(top2[1] - top2[0])
    else:
        raise EvidenceError(f"sharpness measure {measure!r}; expected one of {MEASURES}")
    return min(1.0, max(0.0, s))


class ProfileSharpnessFactor(Factor):
    """x_I from the sharpness of an interpretation's profile distribution."""

    name = "profile-sharpness"
    factor_kind = "x_I"
    evidence = InterpretationEvidence
    default = True
    summary = ("interpretation: sharpness of the interpreter's distribution over mission "
               "profiles, 2 s - 1; commands it did not understand are capped low")
    params = ParamSpec((
        Param("measure", str, "max-probability", "sharpness s: 'max-probability' "
              "(K p_max - 1)/(K - 1), 'entropy' 1 - H/ln K, or 'margin' p_1 - p_2",
              choices=MEASURES),
        Param("unknown_cap", float, -0.5, "largest x_I of a command the interpreter did "
              "not understand", low=-1.0, high=1.0),
    ))

    def compute(self, evidence: InterpretationEvidence) -> FactorResult:
        it = evidence.interpretation
        if not it.command.strip():
            raise EvidenceError("the interpretation's command is empty")
        if len(it.profiles) == 0:
            raise EvidenceError("the interpretation lists no mission profiles")
        p = it.probabilities
        s = sharpness(p, self.options["measure"])
        value = 2.0 * s - 1.0
        flags: list[Flag] = []
        if not it.known:
            value = min(value, self.options["unknown_cap"])
            flags.append(Flag(FLAG_NOT_UNDERSTOOD,
                              it.message or "the interpreter did not understand the command"))
        label = SCALE.label(value) if it.known else NOT_UNDERSTOOD
        order = np.argsort(-p, kind="stable")
        inputs: dict[str, Any] = {
            "command": it.command, "known": it.known, "message": it.message,
            "profiles": dict(zip(it.profiles, p.tolist(), strict=True)),
            "top": it.profiles[order[0]], "task_spec": dict(it.task_spec),
            "sharpness": s, "measure": self.options["measure"],
            "max_probability": float(p.max()),
            "normalised_entropy": 1.0 - sharpness(p, "entropy") if p.size > 1 else 0.0,
            "margin": float(p[order[0]] - p[order[1]]) if p.size > 1 else 1.0,
        }
        return FactorResult(self.name, self.factor_kind, value, label, inputs,
                            self.params.to_json(self.options), None, tuple(flags))
