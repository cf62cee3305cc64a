"""The plugin: registration, defaults per kind, conformance, declared parameters."""

from __future__ import annotations

import pickle
from pathlib import Path

import pytest
from famsec_solver_quality import plugin
from famsec_solver_quality.empirical import EmpiricalSolverQualityFactor
from famsec_solver_quality.solver_quality import SolverQualityFactor

import famsec_core as fc
from famsec_core.testing import check_factor

EXPECTED = {"solver-quality": ("x_Q", True), "solver-quality-empirical": ("x_Q", False)}


def test_registered_through_the_entry_point():
    reg = fc.get_registry()
    for name, (kind, default) in EXPECTED.items():
        entry = reg.entry("factor", name)
        assert entry.distribution == "famsec"
        assert entry.component.factor_kind == kind and entry.component.default is default
    assert reg.entry("factor", "x_Q").name == "solver-quality"
    assert isinstance(fc.create("factor", "x_Q", k=1.0), SolverQualityFactor)


def test_hook_registers_exactly_the_two_factors():
    reg = fc.Registry()
    for cls in plugin.FACTORS:
        reg.add(cls, plugin="solver-quality")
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
    o = SolverQualityFactor().options
    assert (o["alpha"], o["L"], o["k"], o["sigma_floor"]) == (0.5, 2.0, 5.0, 1e-6)
    assert [o[p.name] for p in SolverQualityFactor.params if p.name.endswith(("below", "upto"))
            ] == [0.25, 0.6, 0.95, 1.05, 1.4, 1.75]
    assert EmpiricalSolverQualityFactor().options["bins"] is None


@pytest.mark.parametrize("value, label", [
    (0.1, "much less capable"), (0.25, "moderately less capable"),
    (0.6, "slightly less capable"), (0.95, "about as capable"), (1.05, "about as capable"),
    (1.3, "slightly more capable"), (1.4, "slightly more capable"),
    (1.75, "moderately more capable"), (1.9, "much more capable"),
])
def test_x_q_verbal_scale(value, label):
    assert SolverQualityFactor()._scale.label(value) == label


def test_scale_thresholds_are_parameters():
    f = SolverQualityFactor(about_equal_upto=1.2)
    assert f._scale.label(1.15) == "about as capable"
    with pytest.raises(fc.ParameterError, match="must not decrease"):
        SolverQualityFactor(slightly_more_upto=1.0)


def test_wrong_evidence_is_refused():
    ev = fc.OutcomeEvidence(fc.RewardDistribution.from_samples([1.0, 2.0]))
    with pytest.raises(fc.EvidenceError, match="SolverQualityEvidence"):
        SolverQualityFactor().assess(ev)


DOCS = Path(__file__).resolve().parents[3] / "docs" / "solver-quality.md"


@pytest.mark.parametrize("cls", plugin.FACTORS)
def test_docs_list_every_parameter_as_declared(cls):
    text = DOCS.read_text(encoding="utf-8")
    assert f"`{cls.name}`" in text
    for row in cls.params.markdown().splitlines()[2:]:
        assert row in text, f"docs/solver-quality.md lacks or misstates: {row}"


def test_an_L_above_2_is_refused_so_x_q_stays_in_its_kinds_range():
    # x_Q = L / (1 + exp(-k q)) lies in (0, L); the kind's range is (0, 2).
    with pytest.raises(fc.ParameterError, match="L"):
        fc.create("factor", "x_Q", L=3.0)
    assert fc.create("factor", "x_Q", L=2.0).options["L"] == 2.0
