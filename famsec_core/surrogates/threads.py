"""One BLAS/OpenMP thread while a surrogate fits or predicts."""

from __future__ import annotations

import contextlib
from typing import Any

__all__ = ["single_threaded"]


def single_threaded() -> contextlib.AbstractContextManager[Any]:
    """Limit BLAS/OpenMP to one thread (if threadpoolctl is installed).

    Surrogate matrices are small; on a busy machine (parallel simulation workers, other
    jobs) multi-threaded BLAS on them is up to ten times slower than one thread.
    """
    global _CONTROLLER
    if _CONTROLLER is None:
        try:
            from threadpoolctl import ThreadpoolController
        except ImportError:  # pragma: no cover - scikit-learn always brings it
            return contextlib.nullcontext()
        _CONTROLLER = ThreadpoolController()  # inspecting the libraries costs ~1 ms: once
    return _CONTROLLER.limit(limits=1)


_CONTROLLER: Any = None
