"""x_I: the VIP-escort interpreter and the profile-sharpness factor."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from famsec_interpretation import (
    MEASURES,
    VIP_ESCORT_PROFILES,
    ProfileSharpnessFactor,
    VipEscortProfileInterpreter,
    assess_command,
    coverage,
    load_phrases,
    normalise,
    sharpness,
)
from hypothesis import given
from hypothesis import strategies as st

import famsec_core as fc
from famsec_core import (
    EvidenceError,
    FactorResult,
    Interpretation,
    InterpretationEvidence,
    ParameterError,
)
from famsec_core.values import NOT_UNDERSTOOD

INTERPRETER = VipEscortProfileInterpreter()
FACTOR = ProfileSharpnessFactor()

CLEAR = ["be very cautious", "normal escort please", "aggressively pursue the exit",
         "take the safest route", "get me out of here fast"]
AMBIGUOUS = ["go", "quickly and safely", "go fast but be careful"]
UNKNOWN = ["banana purple monkey", "make me a sandwich", "what is the weather",
           "sing a song about trains"]


def x_i(command: str) -> FactorResult:
    return FACTOR.assess(InterpretationEvidence(INTERPRETER.interpret(command)))


def test_clear_commands_score_above_ambiguous_above_unknown() -> None:
    clear = [x_i(c) for c in CLEAR]
    ambiguous = [x_i(c) for c in AMBIGUOUS]
    unknown = [x_i(c) for c in UNKNOWN]
    assert min(r.value for r in clear) > max(r.value for r in ambiguous)
    assert min(r.value for r in ambiguous) > max(r.value for r in unknown)
    assert all(r.label in {"understood", "clearly understood"} for r in clear)
    assert all(r.label == "not understood" and not r.inputs["known"] for r in unknown)
    assert all(r.value <= -0.5 and [f.code for f in r.flags] == [NOT_UNDERSTOOD]
               for r in unknown)
    assert not any(r.flags for r in clear)
    assert {r.inputs["top"] for r in clear} == {"cautious", "balanced", "aggressive"}


def test_message_says_what_was_understood() -> None:
    it = INTERPRETER.interpret("Make me a SANDWICH")
    assert not it.known and "'make'" in it.message and "'sandwich'" in it.message
    it = INTERPRETER.interpret("get the vip out, agresively")
    assert it.known and "'agresively' as 'aggressively'" in it.message
    assert it.profiles[int(np.argmax(it.probabilities))] == "aggressive"
    it = INTERPRETER.interpret("banana purple monkey")
    assert np.allclose(it.probabilities, 1 / 3) and "no mission words" in it.message


def test_task_spec_configures_the_task() -> None:
    it = INTERPRETER.interpret("be very cautious")
    assert it.task_spec == dict(VIP_ESCORT_PROFILES[2].task_params)
    task = fc.create("task", "vip-escort", **it.task_spec)
    assert task.options["rwd_caught"] == -10000.0


words = st.sampled_from(CLEAR + AMBIGUOUS + UNKNOWN + ["escort the VIP", "hurry!"])


@given(words, st.lists(st.sampled_from([" ", "  ", "\t", "\n", " \u00a0"]), min_size=1,
                       max_size=6), st.randoms(use_true_random=False))
def test_invariant_to_case_and_whitespace(command, spaces, random) -> None:
    variant = "".join(ch.upper() if random.random() < 0.5 else ch for ch in command)
    parts = variant.split(" ")
    variant = spaces[0] + "".join(p + random.choice(spaces) for p in parts)
    a, b = x_i(command), x_i(variant)
    assert (a.value, a.label) == (b.value, b.label)
    assert b.inputs["command"] == variant  # kept as given; everything else is invariant
    assert {k: v for k, v in a.inputs.items() if k != "command"} == \
        {k: v for k, v in b.inputs.items() if k != "command"}


@given(st.text(st.characters(codec="ascii"), min_size=1, max_size=40),
       st.sampled_from([" ", "\t", "  \n "]))
def test_normalise_is_idempotent_and_ignores_case_and_spacing(text, space) -> None:
    n = normalise(text)
    assert normalise(n) == n
    assert normalise(space + text.upper().replace(" ", space) + space) == \
        normalise(text.lower())
    assert "  " not in n and n == n.strip()


@given(st.lists(st.floats(0.0, 1.0), min_size=1, max_size=6), st.sampled_from(MEASURES),
       st.booleans(), st.floats(-1.0, 1.0))
def test_factor_within_range(weights, measure, known, cap) -> None:
    w = np.array(weights) + 1e-9
    p = w / w.sum()
    names = [f"profile{i}" for i in range(len(p))]
    it = Interpretation("go", names, p, {}, "a message", known)
    r = ProfileSharpnessFactor(measure=measure, unknown_cap=cap).assess(
        InterpretationEvidence(it))
    assert r.in_range and 0.0 <= r.inputs["sharpness"] <= 1.0
    if not known:
        assert r.value <= cap and r.label == "not understood"


def test_sharpness_measures() -> None:
    assert sharpness(np.array([1 / 3, 1 / 3, 1 / 3]), "max-probability") == pytest.approx(0)
    assert sharpness(np.array([1.0, 0.0, 0.0]), "entropy") == pytest.approx(1)
    assert sharpness(np.array([0.5, 0.5, 0.0]), "margin") == 0.0
    assert sharpness(np.array([0.5, 0.5, 0.0]), "max-probability") == pytest.approx(0.25)
    assert sharpness(np.array([0.9, 0.05, 0.05]), "max-probability") == pytest.approx(0.85)
    assert sharpness(np.array([1.0]), "entropy") == 1.0


def test_bad_input() -> None:
    for empty in ("", "   ", "\t\n", "?!"):
        with pytest.raises(EvidenceError, match="is empty"):
            INTERPRETER.interpret(empty)
        with pytest.raises(EvidenceError, match="is empty"):
            assess_command(empty, INTERPRETER)
    with pytest.raises(EvidenceError, match="must be a string"):
        INTERPRETER.interpret(None)  # type: ignore[arg-type]
    with pytest.raises(EvidenceError, match="empty"):
        FACTOR.assess(InterpretationEvidence(Interpretation(" ", ["a"], [1.0])))
    with pytest.raises(EvidenceError, match="no mission profiles"):
        FACTOR.assess(InterpretationEvidence(Interpretation("go", [], [])))
    with pytest.raises(ParameterError, match="measure"):
        ProfileSharpnessFactor(measure="gini")


def test_phrase_sets(tmp_path: Path) -> None:
    shipped = load_phrases()
    assert len(shipped.phrases) >= 300
    assert set(shipped.labels) == {p.name for p in VIP_ESCORT_PROFILES}
    assert all(p == normalise(p) for p in shipped.phrases)
    bad = tmp_path / "bad.csv"
    bad.write_text("label,text\ncautious,go slow\n")
    with pytest.raises(ParameterError, match="profile,phrase"):
        VipEscortProfileInterpreter(phrases=str(bad))
    alien = tmp_path / "alien.csv"
    alien.write_text("profile,phrase\n" + "".join(f"reckless,go {i}\ncautious,slow {i}\n"
                                                  for i in range(6)))
    with pytest.raises(ParameterError, match="reckless"):
        VipEscortProfileInterpreter(phrases=str(alien))
    with pytest.raises(ParameterError, match="cannot read"):
        VipEscortProfileInterpreter(phrases=str(tmp_path / "missing.csv"))


def test_classifier_learns_the_phrase_set_and_is_seeded() -> None:
    clf = INTERPRETER.classifier
    phrases = clf.phrases
    p = clf.probabilities_many(phrases.phrases)
    hits = np.array(clf.profiles)[p.argmax(axis=1)] == np.array(phrases.labels)
    assert hits.mean() > 0.95
    cal = clf.calibration
    assert cal["oof_accuracy"] > 0.75
    assert cal["oof_log_loss"] <= cal["oof_log_loss_uncalibrated"]
    assert 0.05 < cal["temperature"] < 20
    assert VipEscortProfileInterpreter().classifier is clf  # cached per process
    again = VipEscortProfileInterpreter().interpret("take it slow")
    assert np.array_equal(again.probabilities, INTERPRETER.interpret("take it slow")
                          .probabilities)


def test_coverage_counts_content_words() -> None:
    cov = coverage("please take the vip to the airport", {"take", "vip"})
    assert cov.content == ("take", "vip", "airport") and cov.unknown == ("airport",)
    assert cov.fraction == pytest.approx(2 / 3)
    assert coverage("the the", {"go"}).fraction == 0.0


def test_registered_and_json_round_trip() -> None:
    assert isinstance(fc.create("interpreter", "vip-escort-profiles"),
                      VipEscortProfileInterpreter)
    assert isinstance(fc.create("factor", "x_I"), ProfileSharpnessFactor)
    for c in ("be very cautious", "banana purple monkey"):
        r = x_i(c)
        assert FactorResult.from_json(json.loads(json.dumps(r.to_json(), allow_nan=False))) == r
