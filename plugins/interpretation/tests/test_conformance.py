"""The interpreter and the x_I factor pass the core's conformance checkers; docs tables match."""

from __future__ import annotations

from pathlib import Path

from famsec_interpretation import ProfileSharpnessFactor, VipEscortProfileInterpreter

from famsec_core import InterpretationEvidence
from famsec_core.testing import check_factor, check_interpreter

DOCS = Path(__file__).resolve().parents[3] / "docs" / "interpretation.md"


def test_conformance() -> None:
    interp = VipEscortProfileInterpreter()
    check_interpreter(interp, ["Get the VIP out FAST", "be very cautious", "go"])
    check_factor(ProfileSharpnessFactor())
    evidence = [InterpretationEvidence(interp.interpret(c))
                for c in ("normal escort please", "banana purple monkey")]
    check_factor(ProfileSharpnessFactor(measure="entropy"), evidence)


def test_docs_parameter_tables_match_the_declarations() -> None:
    docs = DOCS.read_text(encoding="utf-8")
    for cls in (VipEscortProfileInterpreter, ProfileSharpnessFactor):
        assert cls.params.markdown() in docs, f"docs/interpretation.md lacks {cls.name}'s table"
