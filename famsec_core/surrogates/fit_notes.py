"""The warnings a fitting library raises, kept as notes in the surrogate's metadata."""

from __future__ import annotations

import warnings
from typing import Any

__all__ = ["FitNotes"]


class FitNotes:
    """Collects the UserWarnings (e.g. sklearn's ConvergenceWarning) raised while fitting.

    Other warning categories are re-issued unchanged when the block ends.
    """

    def __enter__(self) -> FitNotes:
        self._cm = warnings.catch_warnings(record=True)
        self._records = self._cm.__enter__()
        warnings.simplefilter("always", UserWarning)
        self.messages: list[str] = []
        return self

    def __exit__(self, *exc: Any) -> None:
        self._cm.__exit__(*exc)
        for rec in self._records:
            if issubclass(rec.category, UserWarning):
                text = f"{rec.category.__name__}: {str(rec.message).splitlines()[0]}"
                if text not in self.messages:
                    self.messages.append(text)
            else:
                warnings.warn_explicit(rec.message, rec.category, rec.filename, rec.lineno)
