"""Collecting a checker's problems, and the small type tests the checkers share."""

from __future__ import annotations

import contextlib
import json
from collections.abc import Iterator
from typing import Any

import numpy as np

from ..errors import ConformanceError
from ..values import to_jsonable

__all__ = ["Problems", "component_name", "is_int", "is_real", "is_bool", "json_problem"]


class Problems:
    """Collects problems; ``attempt`` turns an unexpected exception into one."""

    def __init__(self, component: str) -> None:
        self.component = component
        self.items: list[str] = []

    def add(self, message: str) -> None:
        self.items.append(message)

    def expect(self, ok: bool, message: str) -> bool:
        if not ok:
            self.add(message)
        return ok

    @contextlib.contextmanager
    def attempt(self, doing: str) -> Iterator[None]:
        try:
            yield
        except ConformanceError as exc:
            self.items.extend(exc.problems)
        except Exception as exc:
            self.add(f"{doing} raised {type(exc).__name__}: {exc}")

    def raise_if_any(self) -> None:
        if self.items:
            raise ConformanceError(self.component, self.items)


def component_name(component: Any) -> str:
    """``kind 'name'`` of a component (its ``label()``), else its repr."""
    label = getattr(component, "label", None)
    return label() if callable(label) else repr(component)


def is_int(x: object) -> bool:
    """Whether ``x`` is a Python or numpy integer (not a bool)."""
    return isinstance(x, (int, np.integer)) and not isinstance(x, (bool, np.bool_))


def is_real(x: object) -> bool:
    """Whether ``x`` is a Python or numpy real number (not a bool)."""
    return isinstance(x, (int, float, np.integer, np.floating)) and \
        not isinstance(x, (bool, np.bool_))


def is_bool(x: object) -> bool:
    """Whether ``x`` is a Python or numpy bool."""
    return isinstance(x, (bool, np.bool_))


def json_problem(value: Any) -> str | None:
    """None if ``value`` serialises to strict JSON (after :func:`to_jsonable`), else why."""
    try:
        json.dumps(to_jsonable(value), allow_nan=False, sort_keys=True)
    except (TypeError, ValueError) as exc:
        return str(exc)
    return None
