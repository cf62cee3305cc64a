"""Loading any surrogate model file, its class found in the registry by the stored name."""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..errors import UnknownComponentError
from ..input_errors import InputStoreError
from .model_file import read_model_file
from .template import SurrogateTemplate

if TYPE_CHECKING:
    from ..registry import Registry

__all__ = ["load_surrogate"]


def load_surrogate(path: str | os.PathLike[str], expect_features: Sequence[str] | None = None,
                   registry: Registry | None = None) -> SurrogateTemplate:
    """Load any surrogate file, finding its class in the registry by the stored name."""
    from ..plugins import get_registry

    model = read_model_file(path)
    try:
        cls = (registry or get_registry()).get("surrogate", model.surrogate)
    except UnknownComponentError as exc:
        raise InputStoreError(path, str(exc), field="content.surrogate") from None
    if not issubclass(cls, SurrogateTemplate):
        raise InputStoreError(path, f"surrogate {model.surrogate!r} does not use the famsec "
                              "model file format", field="content.surrogate",
                              expected="a surrogate that does (load this file with its own "
                              "class)")
    return cls._from_model_file(model, path, expect_features)
