"""famsec factor x_I: interpretation confidence, and a VIP-escort command interpreter.

- :class:`VipEscortProfileInterpreter` (interpreter ``vip-escort-profiles``): a command
  -> a distribution over the aggressive, balanced and cautious mission profiles;
- :class:`ProfileSharpnessFactor` (``profile-sharpness``, the x_I default): x_I from the
  sharpness of that distribution;
- :func:`assess_command`: both in one call.
"""

from __future__ import annotations

from famsec_core import FactorResult, InterpretationEvidence, Interpreter

from .classifier import PhraseSet, load_phrases
from .factor import MEASURES, SCALE, ProfileSharpnessFactor, sharpness
from .interpreter import VipEscortProfileInterpreter
from .profiles import VIP_ESCORT_PROFILES, Profile
from .text import coverage, normalise

__all__ = [
    "VipEscortProfileInterpreter", "ProfileSharpnessFactor", "Profile", "VIP_ESCORT_PROFILES",
    "MEASURES", "SCALE", "sharpness", "normalise", "coverage", "PhraseSet", "load_phrases",
    "assess_command",
]


def assess_command(command: str, interpreter: Interpreter | None = None,
                   factor: ProfileSharpnessFactor | None = None) -> FactorResult:
    """x_I of ``command`` (defaults: the VIP-escort interpreter and ``profile-sharpness``)."""
    interpreter = interpreter or VipEscortProfileInterpreter()
    factor = factor or ProfileSharpnessFactor()
    return factor.assess(InterpretationEvidence(interpreter.interpret(command)))
