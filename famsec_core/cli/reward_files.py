"""Files of episode rewards for the command line (``famsec factor --samples ...``).

Three formats, told apart by their content (docs/file-formats.md has the schema):

- **JSON**: what ``famsec simulate --out FILE`` or ``--json`` writes (an object whose
  ``samples`` are the rewards in episode order), or an array of numbers. Numbers must be
  JSON numbers (not strings or booleans). When the object also carries its summary, the
  summary must agree with the samples: ``n`` (and ``episodes``, when it is a count) is
  their number, ``min`` and ``max`` their extremes and ``mean`` their mean, so a file
  whose samples were cut or edited is refused;
- **CSV with a header**: the ``reward`` column is read (other columns, such as
  ``episode``, are ignored); the header names each column once, and every row has as
  many cells as the header;
- **one number per line**, without a header.

The file is UTF-8 (a byte-order mark is allowed). Blank lines and lines starting with
``#`` are skipped. Every reward must be a finite number, and their sum too (so that their
mean is one). The whole file is checked before
any work; an error names the file, the line (or the JSON key path) and the field
(:class:`~famsec_core.input_errors.InputEvidenceError`).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

from ..errors import FamsecError
from ..input_errors import InputEvidenceError
from ..input_json import json_kind, load_json

__all__ = ["REWARD_COLUMN", "REWARD_FILE_FORMATS", "read_rewards"]

#: The CSV column that holds the rewards.
REWARD_COLUMN = "reward"

#: The accepted formats, as help texts and errors list them.
REWARD_FILE_FORMATS = ("JSON from `famsec simulate --out` or `--json` (its samples), a CSV "
                       f"file with a {REWARD_COLUMN!r} column, or one number per line")

#: Relative tolerance of the ``mean`` check (the mean is recomputed from the samples).
_MEAN_RTOL = 1e-9

_E = InputEvidenceError


def read_rewards(path: str) -> list[float]:
    """The rewards in ``path`` (see the module docstring for the formats)."""
    p = Path(path)
    if not p.exists():
        raise FamsecError(f"file {path!r} does not exist; expected {REWARD_FILE_FORMATS}")
    if p.is_dir():
        raise FamsecError(f"{path!r} is a folder; expected {REWARD_FILE_FORMATS}")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise _E(path, f"not UTF-8 text (byte {exc.start})",
                 expected=REWARD_FILE_FORMATS) from None
    out = _json(path, text) if text.lstrip()[:1] in ("{", "[") else _table(path, text)
    if not out:
        raise _E(path, "holds no rewards", expected=REWARD_FILE_FORMATS)
    _check_sum(path, out)
    return out


def _check_sum(path: str, samples: list[float]) -> None:
    """The samples' sum, so their mean, must be a finite float."""
    try:
        total = math.fsum(samples)
    except OverflowError:
        total = math.inf
    if not math.isfinite(total):
        raise _E(path, f"the {len(samples)} rewards (largest magnitude "
                 f"{max(abs(s) for s in samples):g}) overflow: their sum is beyond the "
                 "largest float, so their mean cannot be computed",
                 expected="finite rewards whose sum is a finite float (magnitudes well "
                          "below 1e308)")


def _text_number(cell: str, path: str, line: int, field: str | None) -> float:
    try:
        number = float(cell)
    except ValueError:
        raise _E(path, f"{cell!r} is not a number", line=line, field=field,
                 expected="a finite number") from None
    if not math.isfinite(number):
        raise _E(path, f"{cell!r} is not a finite number", line=line, field=field,
                 expected="a finite number")
    return number


def _json_number(value: Any, path: str, field: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise _E(path, f"{json.dumps(value)[:40]} is {json_kind(value)}, not a number",
                 field=field,
                 expected="a finite JSON number")
    number = float(value)
    if not math.isfinite(number):
        raise _E(path, f"{value!r} is not a finite number", field=field,
                 expected="a finite JSON number")
    return number


def _json(path: str, text: str) -> list[float]:
    doc = load_json(text, path, REWARD_FILE_FORMATS, error=_E)
    if isinstance(doc, list):
        return [_json_number(v, path, f"[{i}]") for i, v in enumerate(doc)]
    samples = doc.get("samples") if isinstance(doc, dict) else None
    if not isinstance(samples, list):
        raise _E(path, "the JSON object has no 'samples' array", field="samples",
                 expected=REWARD_FILE_FORMATS)
    out = [_json_number(v, path, f"samples[{i}]") for i, v in enumerate(samples)]
    if out:
        _check_sum(path, out)
    _check_summary(doc, out, path)
    return out


def _check_summary(doc: Mapping[str, Any], samples: list[float], path: str) -> None:
    """The summary a famsec file carries must describe its samples."""
    n = len(samples)
    for key in ("n", "episodes"):
        value = doc.get(key)
        if (key == "episodes" and not isinstance(value, int)) or value is None:
            continue  # ``episodes`` is also a list of records in older files
        if isinstance(value, bool) or not isinstance(value, int) or value != n:
            raise _E(path, f"{value!r}, but the file holds {n} samples", field=key,
                     expected="the number of samples (a file whose samples were cut is "
                              "refused)")
    if not samples:
        return
    for key, actual in (("min", min(samples)), ("max", max(samples)),
                        ("mean", math.fsum(samples) / n)):
        value = doc.get(key)
        if value is None:
            continue
        stated = _json_number(value, path, key)
        scale = max(1.0, abs(actual), max(abs(s) for s in samples) if key == "mean" else 0)
        tol = _MEAN_RTOL * scale if key == "mean" else 0.0
        if abs(stated - actual) > tol:
            raise _E(path, f"{value!r}, but the samples' {key} is {actual!r}", field=key,
                     expected="the summary of the samples (a file whose samples were "
                              "edited is refused)")


def _is_number(cell: str) -> bool:
    try:
        float(cell)
    except ValueError:
        return False
    return True


def _table(path: str, text: str) -> list[float]:
    rows = [(n, [c.strip() for c in cells])
            for n, cells in enumerate(csv.reader(text.splitlines()), start=1)
            if cells and any(c.strip() for c in cells) and not cells[0].lstrip().startswith("#")]
    if not rows:
        return []
    first_line, first = rows[0]
    field: str | None
    if all(_is_number(c) for c in first):
        header, column, body, field = None, 0, rows, None
        if len(first) != 1:
            raise _E(path, f"{len(first)} numbers and no header", line=first_line,
                     expected=f"one number per line in a file without a header (or name the "
                              f"rewards column {REWARD_COLUMN!r} in a header line)")
    elif all(c.split() and all(_is_number(w) for w in c.split()) for c in first):
        # no header but numbers split by spaces, not commas: a header they are not
        words = sum(len(c.split()) for c in first)
        raise _E(path, f"{words} numbers separated by spaces or tabs and no header",
                 line=first_line,
                 expected="one number per line in a file without a header, or a CSV file "
                          f"(comma-separated) with a {REWARD_COLUMN!r} column")
    else:
        header, body, field = first, rows[1:], REWARD_COLUMN
        names = [c.lower() for c in header]
        if REWARD_COLUMN not in names:
            raise _E(path, f"the header ({', '.join(header)}) has no {REWARD_COLUMN!r} column",
                     line=first_line, expected=REWARD_FILE_FORMATS)
        repeated = sorted({c for c in names if names.count(c) > 1})
        if repeated:
            raise _E(path, f"the header names the column {repeated[0]!r} "
                     f"{names.count(repeated[0])} times", line=first_line,
                     expected="each column named once")
        column = names.index(REWARD_COLUMN)
    width = len(first)
    out: list[float] = []
    for lineno, cells in body:
        if len(cells) != width:
            raise _E(path, f"{len(cells)} cells", line=lineno,
                     expected=f"{width}, as the header has" if header else
                     "one number per line in a file without a header")
        out.append(_text_number(cells[column], path, lineno, field))
    return out
