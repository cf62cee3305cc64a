"""Helpers shared by CLI subcommands: one-line errors, JSON output, file readers."""

from __future__ import annotations

import json
import math
import sys
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import FamsecError
from ..values import to_jsonable

__all__ = ["fail", "print_json", "read_numbers", "parse_factor_params"]


def fail(message: str, code: int = 2) -> int:
    """Print ``famsec: error: message`` to stderr and return ``code``."""
    print(f"famsec: error: {message}", file=sys.stderr)
    return code


def print_json(obj: Any) -> None:
    print(json.dumps(to_jsonable(obj), indent=2, allow_nan=False))


def read_numbers(path: str) -> list[float]:
    """Read one number per line (an optional non-numeric header line; blank lines skipped).

    For CSV files with several columns, the first column is read.
    """
    p = Path(path)
    if not p.exists():
        raise FamsecError(f"file {path!r} does not exist")
    if p.is_dir():
        raise FamsecError(f"{path!r} is a folder; expected a text or CSV file of numbers")
    out: list[float] = []
    lines = p.read_text(encoding="utf-8", errors="replace").splitlines()
    first = True
    for lineno, line in enumerate(lines, start=1):
        cell = line.split(",")[0].strip()
        if not cell or cell.startswith("#"):
            continue
        try:
            value = float(cell)
        except ValueError:
            if first:  # the optional header line
                first = False
                continue
            raise FamsecError(f"{path}:{lineno}: {cell!r} is not a number") from None
        first = False
        if not math.isfinite(value):
            raise FamsecError(f"{path}:{lineno}: {cell!r} is not a finite number")
        out.append(value)
    if not out:
        raise FamsecError(f"file {path!r} holds no numbers; expected one number per line")
    return out


def parse_factor_params(items: Sequence[str], known: Mapping[str, str], *,
                        what: str = "NAME") -> dict[str, dict[str, Any]]:
    """``--factor-param WHAT:KEY=VALUE`` items -> ``{WHAT: {key: value}}``.

    ``known`` maps each accepted ``WHAT`` (a factor name or kind) to the factor whose
    parameter declaration parses its values.
    """
    from ..plugins import get_registry

    reg = get_registry()
    out: dict[str, dict[str, Any]] = {}
    for item in items:
        name, sep, assignment = item.partition(":")
        if not sep:
            raise FamsecError(f"--factor-param {item!r}: expected {what}:KEY=VALUE, e.g. "
                              "x_Q:resamples=2000")
        if name not in known:
            raise FamsecError(f"--factor-param {item!r}: {name!r} is not one of "
                              f"{', '.join(known)}")
        cls = reg.entry("factor", known[name]).component
        out.setdefault(name, {}).update(cls.params.parse_assignments([assignment],
                                                                     owner=cls.label()))
    return out
