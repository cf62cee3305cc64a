"""Writing assessment files (TOML): what :func:`famsec_core.assessment.load` reads back
as an equal assessment; a value TOML cannot hold is refused naming its key path."""

from __future__ import annotations

import json
import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from .declaration import (
    Assessment,
    Command,
    HistoryFile,
    ObservationsFile,
    ObservedEpisodesFile,
    SimulatedField,
    SimulatedTrusted,
    SurrogateTrusted,
)
from .toml_reader import SCHEMA_VERSION

__all__ = ["dumps"]


class _Writer:
    def __init__(self) -> None:
        self.lines: list[str] = []

    def value(self, value: Any, key: str) -> str:
        if isinstance(value, bool):
            return "true" if value else "false"
        if isinstance(value, int):
            return str(value)
        if isinstance(value, float):
            if math.isnan(value):
                return "nan"
            if math.isinf(value):
                return "inf" if value > 0 else "-inf"
            return repr(value)
        if isinstance(value, str):
            return _string(value)
        if isinstance(value, Path):
            return _string(str(value))
        if isinstance(value, (list, tuple)):
            return "[" + ", ".join(self.value(v, f"{key}[{i}]")
                                   for i, v in enumerate(value)) + "]"
        if isinstance(value, Mapping):
            return self.inline(value, key)
        what = "no value (TOML has no null)" if value is None else \
            f"a {type(value).__name__}, which TOML cannot hold"
        raise ParameterError(f"cannot write {key} to TOML: it is {what}; give it a value "
                             "TOML can hold (a string, number, boolean, array or table)")

    def inline(self, table: Mapping[str, Any], key: str) -> str:
        parts = [f"{_key(k)} = {self.value(v, f'{key}.{k}')}" for k, v in table.items()]
        return "{ " + ", ".join(parts) + " }" if parts else "{}"

    def set(self, name: str, value: Any, key: str) -> None:
        self.lines.append(f"{_key(name)} = {self.value(value, key)}")

    def header(self, text: str) -> None:
        if self.lines:
            self.lines.append("")
        self.lines.append(text)


def _string(text: str) -> str:
    # JSON's escapes are TOML's, but TOML also forbids a raw DEL (U+007F) in a string.
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def _key(name: str) -> str:
    bare = name.replace("-", "").replace("_", "").isalnum() and name.isascii()
    return name if bare else _string(name)


_SOURCE_WRITERS: Mapping[type, Callable[[Any], dict[str, Any]]] = {
    ObservationsFile: lambda e: {"path": e.path},
    ObservedEpisodesFile: lambda e: {"path": e.path},
    SimulatedField: lambda e: {"world": dict(e.world), "steps": e.steps},
    HistoryFile: lambda e: {"path": e.path, "record": e.record},
    Command: lambda e: {"command": e.text,
                        **({"interpreter": e.interpreter} if e.interpreter else {})},
}


def dumps(assessment: Assessment) -> str:
    """The TOML text of ``assessment``; :func:`loads` of it gives an equal assessment.

    A value TOML cannot hold (``None`` inside parameters, a graph object, a function) is
    refused naming its key path; absent optional values are left out.
    """
    a, w = assessment, _Writer()
    w.set("schema", SCHEMA_VERSION, "schema")
    if a.title is not None:
        w.set("title", a.title, "title")
    w.set("episodes", a.episodes, "episodes")
    w.set("seed", a.seed, "seed")
    if a.reward_range is not None:
        w.set("reward_range", {"low": a.reward_range.low, "high": a.reward_range.high},
              "reward_range")
    w.header("[task]")
    w.set("name", a.task.name, "task.name")
    w.set("params", dict(a.task.params), "task.params")
    for i, c in enumerate(a.candidates):
        w.header("[[candidates]]")
        w.set("label", c.label, f"candidates[{i}].label")
        w.set("solver", c.solver, f"candidates[{i}].solver")
        w.set("params", dict(c.params), f"candidates[{i}].params")
    if isinstance(a.trusted, SimulatedTrusted):
        w.header("[trusted]")
        w.set("solver", a.trusted.solver, "trusted.solver")
        w.set("params", dict(a.trusted.params), "trusted.params")
        w.set("label", a.trusted.label, "trusted.label")
        if a.trusted.episodes is not None:
            w.set("episodes", a.trusted.episodes, "trusted.episodes")
    elif isinstance(a.trusted, SurrogateTrusted):
        w.header("[trusted]")
        w.set("surrogate", a.trusted.path, "trusted.surrogate")
        w.set("solver_inputs", dict(a.trusted.solver_inputs), "trusted.solver_inputs")
    for kind, f in a.factors.items():
        w.header(f"[factors.{kind}]")
        if f.name is not None:
            w.set("name", f.name, f"factors.{kind}.name")
        w.set("params", dict(f.params), f"factors.{kind}.params")
    for kind, e in a.evidence.items():
        w.header(f"[evidence.{kind}]")
        w.set("source", e.kind, f"evidence.{kind}.source")
        for name, value in _SOURCE_WRITERS[type(e)](e).items():
            w.set(name, value, f"evidence.{kind}.{name}")
    if a.sweep is not None:
        w.header("[sweep]")
        if a.sweep.grid:
            w.set("grid", {k: list(v) for k, v in a.sweep.grid.items()}, "sweep.grid")
        if a.sweep.points:
            w.set("points", [dict(p) for p in a.sweep.points], "sweep.points")
    return "\n".join(w.lines) + "\n"
