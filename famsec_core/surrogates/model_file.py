"""The surrogate model file: one JSON document, no pickle, with a format version and a
sha256 over its content."""

from __future__ import annotations

import hashlib
import json
import os
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import attrs

from ..atomic_files import atomic_write_text
from ..errors import StoreError
from ..keys import canonical_json
from .metadata import SurrogateMetadata

__all__ = ["FORMAT", "FORMAT_VERSION", "ModelFile", "write_model_file", "read_model_file"]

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
    """Read and verify a model file: format tag, format version, then the sha256."""
    p = Path(path)
    if p.is_dir():
        raise StoreError(f"surrogate model file {str(p)!r} is a folder; expected a model file "
                         "(famsec surrogate fit --out)")
    if not p.exists():
        raise StoreError(f"surrogate model file {str(p)!r} does not exist")
    try:
        doc = json.loads(p.read_text(encoding="utf-8"))
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise StoreError(f"{str(p)!r} is not a famsec surrogate model file (not JSON: "
                         f"{exc})") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT:
        raise StoreError(f"{str(p)!r} is not a famsec surrogate model file (no "
                         f"'format': {FORMAT!r} tag)")
    version = doc.get("format_version")
    if version != FORMAT_VERSION:
        raise StoreError(f"{str(p)!r} was written in surrogate format version {version!r}; "
                         f"this famsec reads version {FORMAT_VERSION} only: refit the "
                         "surrogate with this version")
    content: Any = doc.get("content")
    digest = hashlib.sha256(_hashed_text(content).encode("ascii")).hexdigest()
    if digest != doc.get("sha256"):
        raise StoreError(f"{str(p)!r} has been modified since it was written (its sha256 "
                         "does not match its content); refusing to load it")
    try:
        return ModelFile(content["surrogate"], str(content["surrogate_version"]),
                         content["params"], SurrogateMetadata.from_json(content["metadata"]),
                         content["scalers"], content["payload"])
    except (KeyError, TypeError, ValueError) as exc:
        raise StoreError(f"{str(p)!r} is missing part of a surrogate model ({exc})") from None
