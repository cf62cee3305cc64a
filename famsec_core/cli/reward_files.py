"""Files of episode rewards for the command line (``famsec factor --samples ...``).

Three formats, told apart by their content:

- **JSON**: what ``famsec simulate --out FILE`` or ``--json`` writes (an object whose
  ``samples`` are the rewards in episode order), or an array of numbers;
- **CSV with a header**: the ``reward`` column is read (other columns, such as
  ``episode``, are ignored); every row must have as many cells as the header;
- **one number per line**, without a header.

Blank lines and lines starting with ``#`` are skipped. Every reward must be a finite
number; an error names the file and line.
"""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Any

from ..errors import FamsecError

__all__ = ["REWARD_COLUMN", "REWARD_FILE_FORMATS", "read_rewards"]

#: The CSV column that holds the rewards.
REWARD_COLUMN = "reward"

#: The accepted formats, as help texts and errors list them.
REWARD_FILE_FORMATS = ("JSON from `famsec simulate --out` or `--json` (its samples), a CSV "
                       f"file with a {REWARD_COLUMN!r} column, or one number per line")


def read_rewards(path: str) -> list[float]:
    """The rewards in ``path`` (see the module docstring for the formats)."""
    p = Path(path)
    if not p.exists():
        raise FamsecError(f"file {path!r} does not exist; expected {REWARD_FILE_FORMATS}")
    if p.is_dir():
        raise FamsecError(f"{path!r} is a folder; expected {REWARD_FILE_FORMATS}")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise FamsecError(f"{path!r} is not UTF-8 text; expected {REWARD_FILE_FORMATS}"
                          ) from None
    out = _json(path, text) if text.lstrip()[:1] in ("{", "[") else _table(path, text)
    if not out:
        raise FamsecError(f"file {path!r} holds no rewards; expected {REWARD_FILE_FORMATS}")
    return out


def _finite(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, str)):
        raise FamsecError(f"{where}: {value!r} is not a number")
    try:
        number = float(value)
    except ValueError:
        raise FamsecError(f"{where}: {value!r} is not a number") from None
    if not math.isfinite(number):
        raise FamsecError(f"{where}: {value!r} is not a finite number")
    return number


def _json(path: str, text: str) -> list[float]:
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise FamsecError(f"{path}:{exc.lineno}: not valid JSON ({exc.msg}); expected "
                          f"{REWARD_FILE_FORMATS}") from None
    samples = doc.get("samples") if isinstance(doc, dict) else doc
    if not isinstance(samples, list):
        what = "has no 'samples' array" if isinstance(doc, dict) else "is not an array"
        raise FamsecError(f"{path}: the JSON {what}; expected {REWARD_FILE_FORMATS}")
    return [_finite(v, f"{path}: samples[{i}]") for i, v in enumerate(samples)]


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
    if all(_is_number(c) for c in first):
        header, column, body = None, 0, rows
        if len(first) != 1:
            raise FamsecError(f"{path}:{first_line}: {len(first)} numbers and no header; "
                              f"a file without a header holds one number per line (name the "
                              f"rewards column {REWARD_COLUMN!r} in a header line)")
    else:
        header, body = first, rows[1:]
        names = [c.lower() for c in header]
        if REWARD_COLUMN not in names:
            raise FamsecError(f"{path}:{first_line}: the header ({', '.join(header)}) has no "
                              f"{REWARD_COLUMN!r} column; expected {REWARD_FILE_FORMATS}")
        column = names.index(REWARD_COLUMN)
    width = len(first)
    out: list[float] = []
    for lineno, cells in body:
        if len(cells) != width:
            raise FamsecError(f"{path}:{lineno}: {len(cells)} cells, but "
                              + (f"the header has {width}" if header else
                                 "a file without a header holds one number per line"))
        out.append(_finite(cells[column], f"{path}:{lineno}"))
    return out
