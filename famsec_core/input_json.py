"""JSON input read strictly: a syntax error names its line, a key given twice is refused.

Python's :func:`json.loads` keeps the last of two equal keys without a word, and reads
``NaN`` and ``Infinity``; :func:`load_json` refuses a repeated key (a file edited by hand
where one value silently wins) and leaves non-finite numbers to the reader's schema,
which refuses them where a number must be finite.
"""

from __future__ import annotations

import json
import os
from collections.abc import Mapping
from typing import Any

from .input_errors import InputFileError, InputStoreError

__all__ = ["load_json", "json_kind", "check_format_tag"]


class _RepeatedKey(Exception):
    def __init__(self, key: str) -> None:
        self.key = key


def _pairs(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in pairs:
        if key in out:
            raise _RepeatedKey(key)
        out[key] = value
    return out


def load_json(text: str, path: str | os.PathLike[str], expected: str, *,
              error: type[InputFileError] = InputFileError, line: int | None = None
              ) -> Any:
    """The JSON document ``text`` of file ``path`` (``line``: its line, for JSON Lines).

    A syntax error, or a key given twice in one object, is an ``error`` naming the file
    and line; ``expected`` says what the file should hold.
    """
    try:
        return json.loads(text, object_pairs_hook=_pairs)
    except json.JSONDecodeError as exc:
        at = line if line is not None else exc.lineno
        raise error(path, f"not valid JSON ({exc.msg}, column {exc.colno})", line=at,
                    expected=expected) from None
    except _RepeatedKey as exc:
        raise error(path, f"the key {exc.key!r} is given twice in one object", line=line,
                    field=exc.key, expected="each key once") from None
    except RecursionError:
        raise error(path, "nested too deeply", line=line, expected=expected) from None


def check_format_tag(doc: Mapping[str, Any], path: str | os.PathLike[str], *, tag: str,
                     version: int, what: str, remedy: str, at: str = "") -> None:
    """Refuse a file famsec wrote whose ``format`` is not ``tag`` or whose
    ``format_version`` is not ``version``, with an InputStoreError naming the key.

    ``what`` says what the file is and which command writes it; ``remedy`` what to do
    with a file of another version; ``at`` prefixes the keys (``metadata.``).
    """
    if doc.get("format") != tag:
        raise InputStoreError(path, "missing" if "format" not in doc else
                              f"{json.dumps(doc['format'])[:40]} is not this format's tag",
                              field=f"{at}format", expected=f"{json.dumps(tag)} ({what})")
    found = doc.get("format_version")
    if isinstance(found, bool) or found != version:
        raise InputStoreError(path, "missing" if "format_version" not in doc else
                              f"version {json.dumps(found)[:40]} (written by another famsec)",
                              field=f"{at}format_version",
                              expected=f"{version}, the version this famsec reads ({remedy})")


def json_kind(value: Any) -> str:
    """What a parsed JSON value is, in JSON's words: ``a string``, ``an array``, ..."""
    if value is None:
        return "null"
    if isinstance(value, bool):
        return "a boolean"
    if isinstance(value, (int, float)):
        return "a number"
    if isinstance(value, str):
        return "a string"
    return "an array" if isinstance(value, list) else "an object"
