"""The plugin: registration, the default x_O, conformance, declared parameters."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest
from famsec_outcome_assessment import plugin
from famsec_outcome_assessment.goa import GoaFactor
from famsec_outcome_assessment.outcome import UpmLpmFactor

import famsec_core as fc
from famsec_core.testing import check_factor

EXPECTED = {"upm-lpm": ("x_O", True), "goa": ("x_O", False)}


def test_registered_through_the_entry_point():
    reg = fc.get_registry()
    for name, (kind, default) in EXPECTED.items():
        entry = reg.entry("factor", name)
        assert entry.distribution == "famsec" and entry.plugin == "outcome-assessment"
        assert entry.component.factor_kind == kind and entry.component.default is default
    assert reg.entry("factor", "x_O").name == "upm-lpm"
    assert isinstance(fc.create("factor", "x_O", k=2.0), UpmLpmFactor)


def test_hook_registers_exactly_the_two_factors():
    reg = fc.Registry()
    for cls in plugin.FACTORS:
        reg.add(cls, plugin="outcome-assessment")
    assert reg.names("factor") == sorted(EXPECTED)


@pytest.mark.parametrize("cls", plugin.FACTORS)
def test_conformance(cls):
    check_factor(cls())
    check_factor(cls(resamples=0))


@pytest.mark.parametrize("cls", plugin.FACTORS)
def test_every_parameter_is_documented_and_defaults_resolve(cls):
    assert cls.summary
    for p in cls.params:
        assert p.doc.strip(), p.name
    factor = cls()
    assert dict(factor.options) == dict(cls(**factor.options).options)
    assert pickle.loads(pickle.dumps(factor)).config() == factor.config()
    assert cls.params.markdown().count("\n") == len(cls.params) + 1


def test_spec_defaults():
    o = UpmLpmFactor().options
    assert (o["theta"], o["k"], o["form"]) == (0.0, 1.0, "shifted")
    assert (GoaFactor().options["edges"], GoaFactor().options["z_star"]) == ("0.0", 2)
    assert (o["resamples"], o["level"], o["seed"]) == (1000, 0.95, 0)


def test_wrong_evidence_is_refused():
    t = fc.RewardDistribution.from_samples([1.0, 2.0])
    ev = fc.SolverQualityEvidence(t, t, fc.RewardRange(0.0, 3.0))
    for cls in plugin.FACTORS:
        with pytest.raises(fc.EvidenceError, match="OutcomeEvidence"):
            cls().assess(ev)


DOCS = Path(__file__).resolve().parents[3] / "docs" / "outcome-assessment.md"


@pytest.mark.parametrize("cls", plugin.FACTORS)
def test_docs_list_every_parameter_as_declared(cls):
    text = DOCS.read_text(encoding="utf-8")
    assert f"`{cls.name}`" in text
    for row in cls.params.markdown().splitlines()[2:]:
        assert row in text, f"docs/outcome-assessment.md lacks or misstates: {row}"
