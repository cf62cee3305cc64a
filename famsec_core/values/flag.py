"""A warning that travels with a result: a stable code for programs, a message for people."""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping
from typing import Any

import attrs

from ..errors import FamsecError

__all__ = ["Flag", "flag_tuple", "OUT_OF_DOMAIN", "TOO_LITTLE_EVIDENCE", "NOT_UNDERSTOOD"]

# Codes that several producers share; a producer's own codes live with it.
#: A surrogate was queried outside its training domain (an x_Q factor's flag, which the
#: surrogate pipeline replaces by one naming the reasons; also on the pipeline's report).
OUT_OF_DOMAIN = "out-of-domain"
#: The evidence is too thin for the factor to say anything: its value is the neutral 0
#: (x_M: a window below ``min_window``; x_P: an effective sample below ``min_ess``).
TOO_LITTLE_EVIDENCE = "too-little-evidence"
#: The interpreter did not understand the user's command (an x_I factor's flag; the
#: mission's report carries it too, as its task then uses the closest reading).
NOT_UNDERSTOOD = "not-understood"

_CODE = re.compile(r"[a-z][a-z0-9]*(?:-[a-z0-9]+)*")


def _check_code(_instance: Any, _attribute: Any, code: Any) -> None:
    if not (isinstance(code, str) and _CODE.fullmatch(code)):
        raise ValueError(f"flag code {code!r} must be lower-case words joined by hyphens, "
                         "e.g. 'out-of-domain'")


def _check_message(_instance: Any, _attribute: Any, message: Any) -> None:
    if not (isinstance(message, str) and message):
        raise ValueError(f"flag message {message!r} must be a non-empty string")


@attrs.frozen
class Flag:
    """A warning on a factor result or a report.

    ``code`` is a short, stable identifier (``"out-of-domain"``; every built-in code is
    listed in docs/architecture.md): programs compare it. ``message`` says the same in
    words, with the numbers, for people; it may change between releases.
    """

    code: str = attrs.field(validator=_check_code)
    message: str = attrs.field(validator=_check_message)

    def __str__(self) -> str:
        return self.message

    def to_json(self) -> dict[str, str]:
        return {"code": self.code, "message": self.message}

    @classmethod
    def from_json(cls, data: Any) -> Flag:
        if not (isinstance(data, Mapping) and {"code", "message"} <= set(data)):
            raise FamsecError(f"flag {data!r} must be an object with a 'code' and a "
                              "'message'")
        return cls(str(data["code"]), str(data["message"]))


def flag_tuple(flags: Iterable[Flag] | None) -> tuple[Flag, ...]:
    """``flags`` as a tuple (an attrs converter); each must be a :class:`Flag`."""
    out = tuple(flags or ())
    for f in out:
        if not isinstance(f, Flag):
            raise TypeError(f"flag {f!r} is a {type(f).__name__}; flags are "
                            "famsec_core.values.Flag(code, message)")
    return out
