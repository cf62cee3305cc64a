"""The fitted phrase classifier on disk: one checksummed NPZ file per phrase set, settings
and library versions, in the user's cache (``$FAMSEC_STORE``'s folder, else
``~/.cache/famsec``), under ``interpreters/``.

Nothing is pickled: the arrays are numbers and strings, the calibration record JSON. A
file whose checksum, format or key does not match is ignored (and replaced on the next
training); an unwritable cache only means training again next time.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
from pathlib import Path

import numpy as np

from famsec_core.atomic_files import atomic_write_bytes
from famsec_core.store import default_root

from .weights import FittedWeights

__all__ = ["FORMAT", "cache_folder", "cache_path", "read_weights", "write_weights"]

#: The file format's name and version (part of the key).
FORMAT = "famsec-phrase-classifier-1"


def cache_folder() -> Path:
    """``interpreters/`` beside the result store's folder."""
    return default_root().parent / "interpreters"


def _key(digest: str, c: float, seed: int) -> str:
    from importlib import metadata

    text = json.dumps([FORMAT, digest, float(c), int(seed), metadata.version("scikit-learn"),
                       np.__version__])
    return hashlib.sha256(text.encode()).hexdigest()[:24]


def cache_path(digest: str, c: float, seed: int) -> Path:
    return cache_folder() / f"{_key(digest, c, seed)}.npz"


def _payload(weights: FittedWeights) -> dict[str, np.ndarray]:
    arrays = {"coef": weights.coef, "intercept": weights.intercept,
              "profiles": np.array(weights.profiles),
              "temperature": np.array(weights.temperature),
              "calibration": np.array(json.dumps(weights.calibration))}
    for i, (vocab, idf) in enumerate(zip(weights.vocabularies, weights.idfs, strict=True)):
        arrays[f"vocabulary_{i}"] = np.array(vocab)
        arrays[f"idf_{i}"] = idf
    return arrays


def _checksum(arrays: dict[str, np.ndarray]) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        h.update(name.encode())
        h.update(np.ascontiguousarray(arrays[name]).tobytes())
    return h.hexdigest()


def write_weights(digest: str, c: float, seed: int, weights: FittedWeights) -> Path | None:
    """Write the cache file (atomically); None when the cache folder is not writable."""
    arrays = _payload(weights)
    arrays["checksum"] = np.array(_checksum(arrays))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path = cache_path(digest, c, seed)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return atomic_write_bytes(path, buffer.getvalue())
    except OSError:
        return None


def read_weights(digest: str, c: float, seed: int) -> FittedWeights | None:
    """The cached weights, or None when there is no valid file for this key."""
    path = cache_path(digest, c, seed)
    if not path.is_file() or os.path.getsize(path) == 0:
        return None
    try:
        with np.load(path, allow_pickle=False) as data:
            arrays = {name: data[name] for name in data.files}
    except (OSError, ValueError, KeyError):
        return None
    stored = str(arrays.pop("checksum", ""))
    if stored != _checksum(arrays):
        return None
    n = sum(name.startswith("vocabulary_") for name in arrays)
    try:
        return FittedWeights(
            [list(arrays[f"vocabulary_{i}"]) for i in range(n)],
            [arrays[f"idf_{i}"] for i in range(n)], arrays["coef"], arrays["intercept"],
            list(arrays["profiles"]), float(arrays["temperature"]),
            json.loads(str(arrays["calibration"])))
    except (KeyError, ValueError, TypeError):
        return None
