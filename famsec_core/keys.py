"""Canonical JSON and the sha256 keys made from it (result-store keys, content hashes)."""

from __future__ import annotations

import hashlib
import json
from typing import Any

from .values import to_jsonable

__all__ = ["canonical_json", "make_key"]


def canonical_json(obj: Any, *, ascii: bool = False) -> str:
    """The canonical JSON text of ``obj``: sorted keys, no spaces, no NaN.

    ``obj`` goes through :func:`~famsec_core.values.to_jsonable` first. ``ascii``
    escapes every non-ASCII character (``\\uXXXX``); store keys use the default (UTF-8
    text), the content hash of surrogate model files and the past-performance history's
    configuration keys use ``ascii=True``, so their saved hashes and keys stay valid.
    """
    return json.dumps(to_jsonable(obj), sort_keys=True, separators=(",", ":"),
                      ensure_ascii=ascii, allow_nan=False)


def make_key(obj: Any) -> str:
    """The sha256 hex digest of :func:`canonical_json` of ``obj``: a store key."""
    return hashlib.sha256(canonical_json(obj).encode("utf-8")).hexdigest()
