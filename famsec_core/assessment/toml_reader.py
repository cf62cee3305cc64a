"""Reading assessment files (TOML): every key checked, errors with their key path.

:mod:`famsec_core.assessment.toml_writer` writes the same format back.

The file's keys (schema 1)::

    schema = 1                      # required: the file format's version
    title = "..."                   # optional
    episodes = 250                  # per run (default 250)
    seed = 0                        # default 0
    reward_range = { low = -1e4, high = 2e3 }   # optional: fixes x_Q's r_L and r_H

    [task]                          # required
    name = "vip-escort"
    params = { p_trans = 0.8 }

    [[candidates]]                  # one or more
    label = "depth 3"               # optional: default "<solver> <index>"
    solver = "mcts"
    params = { depth = 3 }

    [trusted]                       # optional: a solver simulated on the task ...
    solver = "value-iteration"
    params = {}
    label = "trusted"
    episodes = 500                  # optional: its episodes (default: episodes)
    # ... or a saved surrogate: surrogate = "exp3-gp.json", solver_inputs = {...}

    [factors.x_Q]                   # optional per kind: implementation and parameters
    name = "solver-quality"
    params = { resamples = 1000 }

    [evidence.x_M]                  # source = "observations-file" (path) or
    source = "simulated-field"      # "simulated-field" (world, steps)
    world = { p_trans = 0.7 }
    [evidence.x_P]
    source = "history-file"         # path, record
    path = "past.db"
    [evidence.x_I]
    source = "command"              # command, interpreter
    command = "get the VIP out fast"

    [sweep]                         # optional: a grid and/or a list of points
    grid = { "solver.depth" = [1, 2, 3] }
    points = [{ "task.p_trans" = 0.5 }]

Relative paths are relative to the file's folder. An error names the file, the key path
(``candidates[2].params.depth``, indices from 0) and what is allowed; an unknown key is an
error with a "did you mean".
"""

from __future__ import annotations

import json
import math
import os
import tomllib
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import ParameterError
from ..input_errors import InputParameterError
from ..params import resolve_file_params, suggest
from ..values import FACTOR_KINDS, RewardRange
from .declaration import (
    AXIS_TARGETS,
    Assessment,
    Candidate,
    Command,
    ComponentChoice,
    EvidenceSource,
    FactorChoice,
    HistoryFile,
    ObservationsFile,
    ObservedEpisodesFile,
    SimulatedField,
    SimulatedTrusted,
    SurrogateTrusted,
    Sweep,
    Trusted,
)

__all__ = ["SCHEMA_VERSION", "EVIDENCE_SOURCES", "AssessmentFileError", "load", "loads"]

#: The version of the file format this famsec reads and writes.
SCHEMA_VERSION = 1

#: Which evidence sources each factor kind takes, by their ``source`` name.
EVIDENCE_SOURCES: Mapping[str, Mapping[str, type]] = {
    "x_M": {"observations-file": ObservationsFile, "simulated-field": SimulatedField,
            "observed-episodes-file": ObservedEpisodesFile},
    "x_P": {"history-file": HistoryFile},
    "x_I": {"command": Command},
}


class AssessmentFileError(InputParameterError):
    """A value in an assessment file is missing, of the wrong type or not allowed.

    ``source`` is the file (or ``<string>``), ``key`` the key path of the value and
    ``detail`` what is wrong with it (the message without source and key); as an
    :class:`~famsec_core.input_errors.InputFileError` its ``path`` is the source, its
    ``field`` the key path (None for the file as a whole) and its ``line`` the line of
    a TOML syntax error.
    """

    def __init__(self, source: str, key: str, message: str, line: int | None = None
                 ) -> None:
        self.source = source
        self.key = key
        self.detail = message
        super().__init__(source, message, field=key or None, line=line)

    def __reduce__(self) -> tuple[object, ...]:
        return (AssessmentFileError, (self.source, self.key, self.detail, self.line))


class _Reader:
    """Reads one parsed file, keeping the source name and the base folder for paths."""

    def __init__(self, source: str, base: Path) -> None:
        self.source = source
        self.base = base

    def fail(self, key: str, message: str) -> AssessmentFileError:
        return AssessmentFileError(self.source, key, message)

    def table(self, value: Any, key: str, allowed: Sequence[str],
              required: Sequence[str] = ()) -> dict[str, Any]:
        if not isinstance(value, dict):
            raise self.fail(key, f"expected a table, got {_type(value)} {_show(value)}")
        for name in value:
            if name not in allowed:
                where = f"{key}.{name}" if key else name
                raise self.fail(where, f"unknown key{suggest(name, allowed)} (allowed: "
                                f"{', '.join(allowed)})")
        for name in required:
            if name not in value:
                raise self.fail(f"{key}.{name}" if key else name, "is required")
        return value

    def string(self, value: Any, key: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(key, f"expected a non-empty string, got {_show(value)}")
        return value

    def integer(self, value: Any, key: str, low: int) -> int:
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise self.fail(key, f"expected an integer >= {low}, got {_show(value)}")
        return value

    def boolean(self, value: Any, key: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(key, f"expected true or false, got {_show(value)}")
        return value

    def params(self, value: Any, key: str) -> dict[str, Any]:
        # Parameter names and values are checked against the component's declaration
        # when the assessment is planned (with the same key path).
        return dict(self.table(value, key, allowed=list(value) if isinstance(value, dict)
                               else []))

    def files(self, kind: str, name: str, params: dict[str, Any]) -> dict[str, Any]:
        """``params`` of component ``name`` with its file parameters' relative paths made
        relative to the file's folder (an unknown name is left to the plan to report)."""
        from ..errors import FamsecError
        from ..plugins import get_registry

        try:
            spec = get_registry().get(kind, name).params
        except FamsecError:
            return params
        return resolve_file_params(spec, params, self.base)

    def path(self, value: Any, key: str) -> Path:
        text = self.string(value, key)
        path = Path(text).expanduser()
        return path if path.is_absolute() else self.base / path


def _type(value: Any) -> str:
    return {bool: "a boolean", int: "an integer", float: "a number", str: "a string",
            list: "an array", dict: "a table"}.get(type(value), type(value).__name__)


def _show(value: Any) -> str:
    text = json.dumps(value, default=str) if not isinstance(value, dict) else "{...}"
    return text if len(text) <= 60 else text[:57] + "..."


def _task(r: _Reader, value: Any) -> ComponentChoice:
    t = r.table(value, "task", ("name", "params"), required=("name",))
    name = r.string(t["name"], "task.name")
    return ComponentChoice(name, r.files("task", name,
                                         r.params(t.get("params", {}), "task.params")))


def _candidates(r: _Reader, value: Any) -> tuple[Candidate, ...]:
    if not isinstance(value, list) or not value:
        raise r.fail("candidates", "expected one or more [[candidates]] tables, got "
                     f"{_show(value)}")
    out: list[Candidate] = []
    labels: dict[str, int] = {}
    for i, item in enumerate(value):
        key = f"candidates[{i}]"
        c = r.table(item, key, ("label", "solver", "params"), required=("solver",))
        solver = r.string(c["solver"], f"{key}.solver")
        label = r.string(c["label"], f"{key}.label") if "label" in c else f"{solver} {i}"
        if label in labels:
            raise r.fail(f"{key}.label", f"{label!r} is already the label of "
                         f"candidates[{labels[label]}]; labels must be unique")
        labels[label] = i
        out.append(Candidate(label, solver, r.files(
            "solver", solver, r.params(c.get("params", {}), f"{key}.params"))))
    return tuple(out)


def _trusted(r: _Reader, value: Any) -> Trusted:
    t = r.table(value, "trusted", ("solver", "params", "label", "episodes", "surrogate",
                                   "solver_inputs"))
    if ("solver" in t) == ("surrogate" in t):
        raise r.fail("trusted", "give either solver (a solver simulated on the task) or "
                     "surrogate (a saved surrogate's file), not both and not neither")
    if "surrogate" in t:
        for key in ("params", "label", "episodes"):
            if key in t:
                raise r.fail(f"trusted.{key}", "belongs to a trusted solver, not a surrogate")
        return SurrogateTrusted(r.path(t["surrogate"], "trusted.surrogate"),
                                r.params(t.get("solver_inputs", {}), "trusted.solver_inputs"))
    if "solver_inputs" in t:
        raise r.fail("trusted.solver_inputs", "are a surrogate's inputs; a trusted solver "
                     "takes params")
    solver = r.string(t["solver"], "trusted.solver")
    return SimulatedTrusted(solver,
                            r.files("solver", solver,
                                    r.params(t.get("params", {}), "trusted.params")),
                            r.string(t["label"], "trusted.label") if "label" in t
                            else "trusted",
                            r.integer(t["episodes"], "trusted.episodes", 1) if "episodes" in t
                            else None)


def _factors(r: _Reader, value: Any) -> dict[str, FactorChoice]:
    t = r.table(value, "factors", FACTOR_KINDS)
    out = {}
    for kind, item in t.items():
        key = f"factors.{kind}"
        f = r.table(item, key, ("name", "params"))
        out[kind] = FactorChoice(r.string(f["name"], f"{key}.name") if "name" in f else None,
                                 r.params(f.get("params", {}), f"{key}.params"))
    return out


_SOURCE_KEYS: Mapping[type, tuple[tuple[str, ...], tuple[str, ...]]] = {
    ObservationsFile: (("path",), ("path",)),
    ObservedEpisodesFile: (("path",), ("path",)),
    SimulatedField: (("world", "steps"), ()),
    HistoryFile: (("path", "record"), ("path",)),
    Command: (("command", "interpreter"), ("command",)),
}


def _evidence(r: _Reader, value: Any) -> dict[str, EvidenceSource]:
    t = r.table(value, "evidence", tuple(EVIDENCE_SOURCES))
    out: dict[str, EvidenceSource] = {}
    for kind, item in t.items():
        key = f"evidence.{kind}"
        sources = EVIDENCE_SOURCES[kind]
        if not isinstance(item, dict):
            raise r.fail(key, f"expected a table, got {_type(item)} {_show(item)}")
        name = item.get("source")
        if len(sources) == 1 and name is None:
            name = next(iter(sources))
        if not isinstance(name, str) or name not in sources:
            raise r.fail(f"{key}.source", f"got {_show(name)}; expected one of "
                         f"{', '.join(map(repr, sources))}{suggest(str(name), sources)}")
        cls = sources[name]
        allowed, required = _SOURCE_KEYS[cls]
        e = r.table({k: v for k, v in item.items() if k != "source"}, key, allowed, required)
        if cls is ObservationsFile:
            out[kind] = ObservationsFile(r.path(e["path"], f"{key}.path"))
        elif cls is ObservedEpisodesFile:
            out[kind] = ObservedEpisodesFile(r.path(e["path"], f"{key}.path"))
        elif cls is SimulatedField:
            out[kind] = SimulatedField(r.params(e.get("world", {}), f"{key}.world"),
                                       r.integer(e.get("steps", 2000), f"{key}.steps", 1))
        elif cls is HistoryFile:
            out[kind] = HistoryFile(r.path(e["path"], f"{key}.path"),
                                    r.boolean(e.get("record", False), f"{key}.record"))
        else:
            out[kind] = Command(r.string(e["command"], f"{key}.command"),
                                r.string(e["interpreter"], f"{key}.interpreter")
                                if "interpreter" in e else None)
    return out


def _axis_name(r: _Reader, name: str, key: str) -> str:
    target, dot, param = name.partition(".")
    if not dot or target not in AXIS_TARGETS or not param:
        raise r.fail(key, f"axis {name!r} must be task.NAME or solver.NAME")
    return name


def _sweep(r: _Reader, value: Any) -> Sweep:
    t = r.table(value, "sweep", ("grid", "points"))
    if not t.get("grid") and not t.get("points"):
        raise r.fail("sweep", "give a grid (axis = [values]) or points (a list of tables)")
    grid: dict[str, tuple[Any, ...]] = {}
    g = r.table(t.get("grid", {}), "sweep.grid", list(t.get("grid", {}) or {}))
    for name, values in g.items():
        key = f'sweep.grid."{name}"'
        _axis_name(r, name, key)
        if not isinstance(values, list) or not values:
            raise r.fail(key, f"expected a non-empty array of values, got {_show(values)}")
        grid[name] = tuple(values)
    points = []
    raw = t.get("points", [])
    if not isinstance(raw, list):
        raise r.fail("sweep.points", f"expected an array of tables, got {_show(raw)}")
    for i, item in enumerate(raw):
        key = f"sweep.points[{i}]"
        p = r.table(item, key, list(item) if isinstance(item, dict) else [])
        if not p:
            raise r.fail(key, "is empty; give task.NAME or solver.NAME values")
        for name in p:
            _axis_name(r, name, f'{key}."{name}"')
        points.append(p)
    return Sweep(grid, tuple(points))


def _task_files(r: _Reader, task: str, sweep: Sweep) -> Sweep:
    """The sweep with the task's file parameters' relative paths resolved as the task's."""
    def resolve(values: Mapping[str, Any]) -> dict[str, Any]:
        mine = {k[len("task."):]: v for k, v in values.items() if k.startswith("task.")}
        done = r.files("task", task, mine)
        return {k: done[k[len("task."):]] if k.startswith("task.") else v
                for k, v in values.items()}

    grid = {k: tuple(resolve({k: v})[k] for v in vs) for k, vs in sweep.grid.items()}
    return Sweep(grid, tuple(resolve(p) for p in sweep.points))


_TOP = ("schema", "title", "episodes", "seed", "reward_range", "task", "candidates", "trusted",
        "factors", "evidence", "sweep")


def _reward_range(r: _Reader, value: Any) -> RewardRange:
    t = r.table(value, "reward_range", ("low", "high"), required=("low", "high"))
    for key in ("low", "high"):
        v = t[key]
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise r.fail(f"reward_range.{key}", f"expected a finite number, got {_show(v)}")
    if t["low"] >= t["high"]:
        raise r.fail("reward_range", f"low {t['low']} must be below high {t['high']}")
    return RewardRange(float(t["low"]), float(t["high"]), source="declared")


def _assessment(doc: dict[str, Any], r: _Reader) -> Assessment:
    t = r.table(doc, "", _TOP, required=("schema", "task", "candidates"))
    schema = t["schema"]
    if schema != SCHEMA_VERSION or isinstance(schema, bool):
        newer = isinstance(schema, int) and not isinstance(schema, bool) \
            and schema > SCHEMA_VERSION
        raise r.fail("schema", f"got {_show(schema)}; this famsec reads schema "
                     f"{SCHEMA_VERSION}" + (" (the file is from a newer famsec)" if newer
                                            else ""))
    task = _task(r, t["task"])
    return Assessment(
        task=task,
        candidates=_candidates(r, t["candidates"]),
        trusted=_trusted(r, t["trusted"]) if "trusted" in t else None,
        factors=_factors(r, t.get("factors", {})),
        evidence=_evidence(r, t.get("evidence", {})),
        sweep=_task_files(r, task.name, _sweep(r, t["sweep"])) if "sweep" in t else None,
        episodes=r.integer(t.get("episodes", 250), "episodes", 1),
        seed=r.integer(t.get("seed", 0), "seed", 0),
        title=r.string(t["title"], "title") if "title" in t else None,
        reward_range=_reward_range(r, t["reward_range"]) if "reward_range" in t else None,
    )


def loads(text: str, *, source: str = "<string>",
          base: str | os.PathLike[str] | None = None) -> Assessment:
    """Read an assessment from TOML text; relative paths are relative to ``base``."""
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        line = getattr(exc, "lineno", None)  # Python 3.14 has it; 3.11 says it in the text
        raise AssessmentFileError(source, "", f"not valid TOML: {exc}", line) from None
    return _assessment(doc, _Reader(source, Path(base) if base is not None else Path.cwd()))


def load(path: str | os.PathLike[str]) -> Assessment:
    """Read an assessment file; its relative paths are relative to its folder."""
    p = Path(path)
    if not p.is_file():
        what = "is a folder" if p.is_dir() else "does not exist"
        raise ParameterError(f"assessment file {str(p)!r} {what}")
    try:
        text = p.read_text(encoding="utf-8")
    except UnicodeDecodeError:
        raise AssessmentFileError(str(p), "", "is not a UTF-8 text file") from None
    return loads(text, source=str(p), base=p.parent)
