"""The VIP-escort interpreter: a command -> a distribution over the mission profiles.

Steps: normalise the command (:func:`~famsec_interpretation.text.normalise`); measure
its word coverage against the phrase set's vocabulary, reading near-misses of length >= 4
as the vocabulary word they resemble; classify the corrected text with the calibrated
phrase classifier; then shrink the classifier's distribution towards uniform by the
coverage ``c``::

    p = c * p_classifier + (1 - c) / K

so a command made of unknown words gets the uniform distribution (nothing understood)
and a fully covered one the classifier's own. ``known`` is ``c >= min_coverage``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from famsec_core import EvidenceError, Interpretation, Interpreter, Param, ParameterError, ParamSpec

from .classifier import PhraseClassifier, classifier_for, load_phrases
from .profiles import VIP_ESCORT_PROFILES, Profile
from .text import coverage, normalise

__all__ = ["VipEscortProfileInterpreter"]


class VipEscortProfileInterpreter(Interpreter):
    """Maps a VIP-escort command to the aggressive, balanced and cautious profiles."""

    name = "vip-escort-profiles"
    summary = ("VIP escort: a command -> probabilities of the aggressive, balanced and "
               "cautious mission profiles (each sets rwd_exit, rwd_caught, rwd_sense), from "
               "a calibrated TF-IDF + logistic-regression classifier of a shipped phrase set")
    params = ParamSpec((
        Param("phrases", str, "", "phrase set CSV (profile,phrase) to learn from (empty: the "
              "shipped one); its profiles must be among aggressive, balanced, cautious"),
        Param("min_coverage", float, 0.6, "fraction of a command's words the vocabulary must "
              "cover for it to count as understood", low=0.0, high=1.0),
        Param("typo_cutoff", float, 0.8, "difflib similarity from which an unknown word is "
              "read as the vocabulary word it resembles", low=0.0, high=1.0, low_open=True),
        Param("C", float, 10.0, "inverse regularisation strength of the logistic regression",
              low=0.0, low_open=True),
        Param("seed", int, 0, "seed of the calibration folds", low=0),
    ))
    profiles: tuple[Profile, ...] = VIP_ESCORT_PROFILES

    def __init__(self, **values: Any) -> None:
        super().__init__(**values)
        self._phrases = load_phrases(self.options["phrases"] or None)
        names = {p.name for p in self.profiles}
        extra = sorted(set(self._phrases.labels) - names)
        if extra:
            raise ParameterError(f"{self.label()}: phrase set {self._phrases.source} has "
                                 f"profiles {extra}; allowed: {sorted(names)}")

    @property
    def classifier(self) -> PhraseClassifier:
        """The fitted classifier (trained on first use, then cached for the process)."""
        return classifier_for(self._phrases, c=self.options["C"], seed=self.options["seed"])

    def interpret(self, command: str) -> Interpretation:
        """The profile distribution for ``command``; EvidenceError if it is empty.

        The Interpretation keeps ``command`` as given; its message quotes the normalised
        text, which is all the probabilities depend on.
        """
        if not isinstance(command, str):
            raise EvidenceError(f"a command must be a string, got {type(command).__name__}")
        text = normalise(command)
        if not text:
            raise EvidenceError(f"the command {command!r} is empty; say what the mission "
                                "should do, e.g. 'get the VIP out fast'")
        clf = self.classifier
        cov = coverage(text, clf.vocabulary, self.options["typo_cutoff"])
        names = [p.name for p in self.profiles]
        k = len(names)
        p = np.full(k, 1.0 / k)
        if cov.fraction > 0:
            raw = dict(zip(clf.profiles, clf.probabilities(cov.text), strict=True))
            p_clf = np.array([raw.get(n, 0.0) for n in names])
            p = cov.fraction * p_clf / p_clf.sum() + (1.0 - cov.fraction) * p
        p = p / p.sum()
        known = cov.fraction >= self.options["min_coverage"]
        top = self.profiles[int(np.argmax(p))]
        return Interpretation(command=command, profiles=names, probabilities=p,
                              task_spec=dict(top.task_params),
                              message=self._message(text, cov, p, known), known=known)

    def _message(self, text: str, cov: Any, p: np.ndarray, known: bool) -> str:
        order = np.argsort(-p, kind="stable")
        top, second = self.profiles[order[0]], self.profiles[order[1]]
        notes = []
        if cov.corrected:
            notes.append("read " + ", ".join(f"{a!r} as {b!r}" for a, b in cov.corrected))
        if cov.unknown:
            notes.append("did not know " + ", ".join(map(repr, cov.unknown)))
        tail = ("; " + "; ".join(notes)) if notes else ""
        if not known:
            understood = list(cov.known) + [b for _, b in cov.corrected]
            got = ", ".join(map(repr, understood)) if understood else "no mission words"
            return (f"not understood: {text!r} is mostly outside the mission vocabulary "
                    f"(understood {got}; {len(cov.unknown)} of {len(cov.content)} words "
                    f"unknown); closest reading {top.name!r} (p = {p[order[0]]:.2f}){tail}")
        msg = (f"understood {text!r} as {top.name!r} (p = {p[order[0]]:.2f}): "
               f"{top.description}")
        if p[order[1]] >= 0.2:
            msg += f"; it may also mean {second.name!r} (p = {p[order[1]]:.2f})"
        return msg + tail
