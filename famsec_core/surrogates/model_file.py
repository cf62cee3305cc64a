"""The surrogate model file: one JSON document, no pickle, with a format version and a
sha256 over its content."""

from __future__ import annotations

import hashlib
import json
import math
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from ..atomic_files import atomic_write_text
from ..errors import StoreError
from ..input_errors import InputStoreError
from ..input_json import check_format_tag, json_kind, load_json
from ..keys import canonical_json
from .metadata import SurrogateMetadata

__all__ = ["FORMAT", "FORMAT_VERSION", "CONTENT_KEYS", "ModelFile", "write_model_file",
           "read_model_file"]

#: The ``format`` tag of every surrogate model file.
FORMAT = "famsec-surrogate"
#: Bumped whenever the file layout changes incompatibly; files of another version are refused.
FORMAT_VERSION = 1


def _hashed_text(content: Any) -> str:
    """The one serialisation the content hash is computed over (ASCII-only)."""
    return canonical_json(content, ascii=True)


@attrs.frozen
class ModelFile:
    """The content of a surrogate model file (everything the sha256 covers)."""

    surrogate: str
    surrogate_version: str
    params: Mapping[str, Any]
    metadata: SurrogateMetadata
    scalers: Mapping[str, Any]
    payload: Mapping[str, Any]

    def content(self) -> dict[str, Any]:
        return {"surrogate": self.surrogate, "surrogate_version": self.surrogate_version,
                "params": dict(self.params), "metadata": self.metadata.to_json(),
                "scalers": dict(self.scalers), "payload": dict(self.payload)}


def write_model_file(path: str | os.PathLike[str], model: ModelFile) -> None:
    """Write ``model`` as JSON with format tag, version and sha256, atomically."""
    content = model.content()
    text = _hashed_text(content)
    doc = {"format": FORMAT, "format_version": FORMAT_VERSION,
           "sha256": hashlib.sha256(text.encode("ascii")).hexdigest(), "content": content}
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    atomic_write_text(path, json.dumps(doc, indent=1, sort_keys=True, allow_nan=False))


def read_model_file(path: str | os.PathLike[str]) -> ModelFile:
    """Read and verify a model file: format tag, format version, then the sha256, then
    its content's schema. A bad value is an
    :class:`~famsec_core.input_errors.InputStoreError` naming the file and its key path;
    a missing file or a folder a StoreError."""
    p = Path(path)
    if p.is_dir():
        raise StoreError(f"surrogate model file {str(p)!r} is a folder; expected a model file "
                         "(famsec surrogate fit --out)")
    if not p.exists():
        raise StoreError(f"surrogate model file {str(p)!r} does not exist")
    raw = p.read_bytes()
    try:
        text = raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise InputStoreError(p, f"not UTF-8 text (byte {exc.start} is "
                              f"{raw[exc.start:exc.start + 1]!r})",
                              expected=f"a famsec surrogate model file ({_WRITER})") from None
    doc = load_json(text, p, f"a famsec surrogate model file ({_WRITER})",
                    error=InputStoreError)
    if not isinstance(doc, dict):
        raise InputStoreError(p, f"the document is {json_kind(doc)}",
                              expected=f"a famsec surrogate model file ({_WRITER})")
    check_format_tag(doc, p, tag=FORMAT, version=FORMAT_VERSION,
                     what=f"a famsec surrogate model file ({_WRITER})",
                     remedy="refit the surrogate with this version")
    content: Any = doc.get("content")
    digest = hashlib.sha256(_hashed_text(content).encode("ascii")).hexdigest()
    if digest != doc.get("sha256"):
        raise InputStoreError(p, "does not match the content: the file has been modified "
                              "since it was written", field="sha256",
                              expected="the file as famsec surrogate fit wrote it (refit "
                              "the surrogate)")
    return _checked_content(p, content)


#: What writes a model file, for error messages.
_WRITER = "famsec surrogate fit --out"

#: The keys of a model file's ``content`` and the JSON type of each.
CONTENT_KEYS: Mapping[str, type] = {"surrogate": str, "surrogate_version": str,
                                    "params": dict, "metadata": dict, "scalers": dict,
                                    "payload": dict}
_KIND: dict[type, str] = {str: "a string", dict: "an object", list: "an array"}


def _fail(path: Path, field: str, problem: str, expected: str) -> InputStoreError:
    return InputStoreError(path, problem, field=field, expected=f"{expected} (refit the "
                           "surrogate with famsec surrogate fit)")


def _checked_content(p: Path, content: Any) -> ModelFile:
    """The content checked whole against its schema (a file can pass its checksum and
    still not be a model: the checksum is recomputed by whoever edits it)."""
    if not isinstance(content, dict):
        raise _fail(p, "content", f"got {json_kind(content)}", "an object")
    for key in content:
        if key not in CONTENT_KEYS:
            raise _fail(p, f"content.{key}", "unknown key", f"one of {', '.join(CONTENT_KEYS)}")
    for key, kind in CONTENT_KEYS.items():
        if key not in content:
            raise _fail(p, f"content.{key}", "missing", _KIND[kind])
        if not isinstance(content[key], kind):
            raise _fail(p, f"content.{key}", f"got {json_kind(content[key])}", _KIND[kind])
    meta = content["metadata"]
    for key, kind in _METADATA_TYPES.items():
        value = meta.get(key)
        if not isinstance(value, kind) or isinstance(value, bool):
            raise _fail(p, f"content.metadata.{key}", "missing" if value is None else
                        f"got {json_kind(value)}", _KIND.get(kind, "a number"))
    names = meta["feature_names"]
    for key in ("feature_low", "feature_high"):
        values = meta[key]
        if len(values) != len(names) or not all(_finite(v) for v in values):
            raise _fail(p, f"content.metadata.{key}", f"{len(values)} values for "
                        f"{len(names)} feature names", "one finite number per feature")
    for key in ("mean_range", "std_range"):
        if len(meta[key]) != 2 or not all(_finite(v) for v in meta[key]):
            raise _fail(p, f"content.metadata.{key}", f"got {meta[key]!r}"[:60],
                        "[low, high], two finite numbers")
    rr = meta.get("reward_range")
    if rr is not None and not (isinstance(rr, dict) and _finite(rr.get("low"))
                               and _finite(rr.get("high"))):
        raise _fail(p, "content.metadata.reward_range", f"got {rr!r}"[:60],
                    '{"low": r_L, "high": r_H} (or null)')
    try:
        metadata = SurrogateMetadata.from_json(meta)
    except (KeyError, TypeError, ValueError) as exc:
        raise _fail(p, "content.metadata", f"{type(exc).__name__}: {exc}",
                    "the metadata famsec surrogate fit writes") from None
    return ModelFile(content["surrogate"], content["surrogate_version"], content["params"],
                     metadata, content["scalers"], content["payload"])


#: The metadata keys every model file has, and their JSON types.
_METADATA_TYPES: Mapping[str, type] = {"feature_names": list, "feature_low": list,
                                       "feature_high": list, "n_train": int,
                                       "mean_range": list, "std_range": list}


def _finite(value: Any) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) \
        and math.isfinite(value)
