"""One way to name a bad value in an input file: ``FILE:LINE: FIELD: PROBLEM; expected ...``.

Every reader of a user's file (reward samples, observed transitions, road networks,
assessment files, datasets, surrogate model files, history files) reports the first bad
value it finds as an :class:`InputFileError`: the file, the line when the format has
lines (CSV, JSON Lines, edge lists), the field (a column, a key, or a key path such as
``candidates[1].params.depth`` or ``samples[3]``, indices from 0), what is wrong and what
is allowed. Readers check a file whole before any work starts.

A reader whose errors belong to a family of their own raises the subclass that is both:
:class:`InputEvidenceError` (evidence: observed transitions, reward samples),
:class:`InputParameterError` (files a parameter names: assessment files, road networks)
or :class:`InputStoreError` (files famsec wrote: datasets, model files, histories).
"""

from __future__ import annotations

import os
from typing import Any

from .errors import EvidenceError, FamsecError, ParameterError, StoreError

__all__ = ["InputFileError", "InputEvidenceError", "InputParameterError", "InputStoreError",
           "place", "shown"]


def shown(value: Any) -> str:
    """``value`` as a message shows it: the repr of a plain Python value, so a numpy scalar
    reads ``1500.0``, not ``np.float64(1500.0)`` (arrays as lists)."""
    item = getattr(value, "tolist", None)
    return repr(item() if callable(item) else value)


def place(path: str | os.PathLike[str], line: int | None = None,
          field: str | None = None) -> str:
    """``FILE``, ``FILE:LINE``, ``FILE: FIELD`` or ``FILE:LINE: FIELD``."""
    where = f"{os.fspath(path)}:{line}" if line is not None else os.fspath(path)
    return f"{where}: {field}" if field else where


class InputFileError(FamsecError):
    """A value in an input file is missing, unreadable or not allowed.

    ``path`` is the file, ``line`` its line (1-based; None for formats without lines or
    for the file as a whole), ``field`` the column, key or key path (None for the whole
    line or file), ``problem`` what is wrong and ``expected`` what is allowed (None when
    the problem says it). The message is ``place(path, line, field): problem; expected
    ...``, one line.
    """

    def __init__(self, path: str | os.PathLike[str], problem: str, *,
                 line: int | None = None, field: str | None = None,
                 expected: str | None = None) -> None:
        self.path = os.fspath(path)
        self.line = line
        self.field = field
        self.problem = problem
        self.expected = expected
        text = f"{place(path, line, field)}: {problem}"
        super().__init__(f"{text}; expected {expected}" if expected else text)

    def __reduce__(self) -> tuple[object, ...]:  # pickles across worker processes
        return (_rebuild, (type(self), self.path, self.problem, self.line, self.field,
                           self.expected))


def _rebuild(cls: type[InputFileError], path: str, problem: str, line: int | None,
             field: str | None, expected: str | None) -> InputFileError:
    return cls(path, problem, line=line, field=field, expected=expected)


class InputEvidenceError(InputFileError, EvidenceError):
    """A bad value in a file of evidence (observed transitions, reward samples)."""


class InputParameterError(InputFileError, ParameterError):
    """A bad value in a file a parameter names (an assessment file, a road network)."""


class InputStoreError(InputFileError, StoreError):
    """A bad value in a file famsec wrote (a dataset, a model file, a history)."""
