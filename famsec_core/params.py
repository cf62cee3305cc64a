"""Parameter declarations: the one place a component says what it accepts.

A component lists its parameters once, as a :class:`ParamSpec` of :class:`Param`
values. Everything else derives from that declaration: parsing ``KEY=VALUE`` strings
from the command line, validating values passed from Python, the error messages, the
parameter tables in the docs, and the canonical configuration that keys cached results.
"""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Iterable, Iterator, Mapping
from pathlib import Path
from typing import Any

import attrs

from .errors import ParameterError
from .values import FrozenMapping

__all__ = ["Param", "ParamSpec", "suggest", "resolve_file_params"]

_SCALAR_TYPES = (int, float, bool, str)
_DECLARABLE = (int, float, bool, str, object)
_TRUE = {"true", "yes", "1", "on"}
_FALSE = {"false", "no", "0", "off"}


def suggest(name: str, candidates: Iterable[str]) -> str:
    """Return ``"; did you mean 'x'?"`` for the closest candidate, or ``""``."""
    pool = list(candidates)
    same_but_case = [c for c in pool if c.lower() == name.lower()]
    close = same_but_case or difflib.get_close_matches(name, pool, n=1, cutoff=0.6)
    return f"; did you mean {close[0]!r}?" if close else ""


def _fmt(x: float) -> str:
    return repr(int(x)) if float(x).is_integer() and abs(x) < 1e15 else repr(x)


@attrs.frozen
class Param:
    """One declared parameter.

    ``type`` is ``int``, ``float``, ``bool``, ``str`` or ``object`` (an arbitrary Python
    value, such as a graph, checked by ``validator`` and written to cache keys by
    ``encode``). Numeric bounds are inclusive unless ``low_open``/``high_open``.
    ``choices`` restricts a value to a fixed set. ``nullable`` admits ``None``.
    ``file_names`` marks a parameter whose text value names a file unless it is one of
    these names (``()``: always a file), e.g. a road network given by name or as an
    edge-list file: in an assessment file a relative file path is relative to that file's
    folder, not to the working folder (:func:`resolve_file_params`).
    """

    name: str
    type: type
    default: Any
    doc: str
    low: float | None = None
    high: float | None = None
    low_open: bool = False
    high_open: bool = False
    choices: tuple[Any, ...] | None = None
    nullable: bool = False
    validator: Callable[[Any], Any] | None = attrs.field(default=None, eq=False)
    encode: Callable[[Any], Any] | None = attrs.field(default=None, eq=False)
    file_names: tuple[str, ...] | None = None

    def __attrs_post_init__(self) -> None:
        # Declaration mistakes surface when the component class is defined, not at use.
        if not (isinstance(self.name, str) and self.name.isidentifier()):
            raise ValueError(f"parameter name {self.name!r} must be a Python identifier")
        if self.type not in _DECLARABLE:
            raise ValueError(f"parameter {self.name!r} has type {self.type!r}; expected one "
                             "of int, float, bool, str, object")
        if not self.doc.strip():
            raise ValueError(f"parameter {self.name!r} needs a one-line doc")
        if self.low is not None and self.high is not None and self.low > self.high:
            raise ValueError(f"parameter {self.name!r}: low {self.low} is above high {self.high}")
        if self.default is not None and self.type is not object:
            try:
                self.validate(self.default)
            except ParameterError as exc:
                raise ValueError(f"default is not allowed: {exc}") from None

    @property
    def required(self) -> bool:
        """Whether a value must be given (no default, and None is not allowed)."""
        return self.default is None and not self.nullable

    def allowed(self) -> str:
        """Describe the allowed values in words, for errors and docs."""
        if self.choices is not None:
            text = "one of " + ", ".join(repr(c) for c in self.choices)
        elif self.type is bool:
            text = "true or false"
        elif self.type in (int, float):
            noun = "an integer" if self.type is int else "a finite number"
            if self.low is not None and self.high is not None:
                lo = "(" if self.low_open else "["
                hi = ")" if self.high_open else "]"
                text = f"{noun} in {lo}{_fmt(self.low)}, {_fmt(self.high)}{hi}"
            elif self.low is not None:
                text = f"{noun} {'>' if self.low_open else '>='} {_fmt(self.low)}"
            elif self.high is not None:
                text = f"{noun} {'<' if self.high_open else '<='} {_fmt(self.high)}"
            else:
                text = noun
        elif self.type is str:
            text = "a string"
        else:
            text = "a value accepted by its validator"
        return text + (" or none" if self.nullable else "")

    def parse(self, text: str, owner: str = "") -> Any:
        """Turn a command-line string into a validated value."""
        raw = text.strip()
        if self.nullable and raw.lower() in {"none", "null"}:
            return self.validate(None, owner)
        try:
            if self.type is bool:
                low = raw.lower()
                if low not in _TRUE | _FALSE:
                    raise ValueError
                value: Any = low in _TRUE
            elif self.type is int:
                value = int(raw)
            elif self.type is float:
                value = float(raw)
            else:
                value = raw
        except ValueError:
            raise ParameterError(
                f"{self._where(owner)}: cannot parse {text!r}; expected {self.allowed()}"
            ) from None
        return self.validate(value, owner)

    def validate(self, value: Any, owner: str = "") -> Any:
        """Coerce ``value`` to the declared type and check it; raise ParameterError."""
        where = self._where(owner)
        if value is None:
            if self.nullable:
                return None
            raise ParameterError(f"{where}: got None; expected {self.allowed()}")
        value = self._coerce(value, where)
        if self.choices is not None and value not in self.choices:
            raise ParameterError(
                f"{where}: got {value!r}; expected {self.allowed()}"
                f"{suggest(str(value), map(str, self.choices))}"
            )
        if self.type in (int, float):
            self._check_range(value, where)
        if self.validator is not None:
            try:
                checked = self.validator(value)
            except (TypeError, ValueError) as exc:
                raise ParameterError(f"{where}: {exc}") from None
            if checked is not None:
                value = checked
        return value

    def to_json(self, value: Any) -> Any:
        """A JSON-able, canonical form of ``value`` (used in cache keys and reports)."""
        if self.encode is not None:
            return self.encode(value)
        if value is None or isinstance(value, _SCALAR_TYPES):
            return value
        return repr(value)

    def _where(self, owner: str) -> str:
        return f"{owner} parameter {self.name!r}" if owner else f"parameter {self.name!r}"

    def _coerce(self, value: Any, where: str) -> Any:
        if self.type is object:
            return value
        if self.type is bool:
            if isinstance(value, bool):
                return value
            if isinstance(value, str) and value.strip().lower() in _TRUE | _FALSE:
                return value.strip().lower() in _TRUE
        elif self.type is int:
            if isinstance(value, bool):
                pass
            elif (isinstance(value, int) or hasattr(value, "__index__")
                  or (isinstance(value, float) and value.is_integer())):
                return int(value)
        elif self.type is float:
            if isinstance(value, bool):
                pass
            elif isinstance(value, (int, float)) or hasattr(value, "__float__"):
                number = float(value)
                if math.isnan(number) or math.isinf(number):
                    raise ParameterError(f"{where}: got {value!r}; expected {self.allowed()}")
                return number
        elif self.type is str and isinstance(value, str):
            return value
        raise ParameterError(f"{where}: got {value!r} ({type(value).__name__}); "
                             f"expected {self.allowed()}")

    def _check_range(self, value: float, where: str) -> None:
        bad = False
        if self.low is not None:
            bad |= value <= self.low if self.low_open else value < self.low
        if self.high is not None:
            bad |= value >= self.high if self.high_open else value > self.high
        if bad:
            raise ParameterError(f"{where}: got {value!r}; expected {self.allowed()}")


@attrs.frozen
class ParamSpec:
    """The ordered parameters of one component."""

    params: tuple[Param, ...] = ()

    def __attrs_post_init__(self) -> None:
        names = [p.name for p in self.params]
        dupes = sorted({n for n in names if names.count(n) > 1})
        if dupes:
            raise ValueError(f"parameters declared twice: {', '.join(dupes)}")

    def __iter__(self) -> Iterator[Param]:
        return iter(self.params)

    def __len__(self) -> int:
        return len(self.params)

    def __contains__(self, name: object) -> bool:
        return any(p.name == name for p in self.params)

    @property
    def names(self) -> tuple[str, ...]:
        return tuple(p.name for p in self.params)

    def __getitem__(self, name: str) -> Param:
        for p in self.params:
            if p.name == name:
                return p
        raise KeyError(name)

    def extend(self, *params: Param) -> ParamSpec:
        """A new spec with ``params`` appended (a subclass adding parameters)."""
        return ParamSpec(self.params + tuple(params))

    def defaults(self) -> dict[str, Any]:
        return {p.name: p.default for p in self.params}

    def _lookup(self, name: str, owner: str) -> Param:
        if name not in self:
            known = ", ".join(self.names) or "none"
            raise ParameterError(
                f"{owner or 'component'} has no parameter {name!r}"
                f"{suggest(name, self.names)} (parameters: {known})"
            )
        return self[name]

    def resolve(self, values: Mapping[str, Any], owner: str = "") -> Mapping[str, Any]:
        """Validate ``values`` and fill in defaults; an unknown name is an error."""
        for name in values:
            self._lookup(name, owner)
        out = {}
        for p in self.params:
            if p.name in values:
                out[p.name] = p.validate(values[p.name], owner)
            elif p.default is not None:
                out[p.name] = p.validate(p.default, owner)
            elif p.nullable:
                out[p.name] = None
            else:
                raise ParameterError(
                    f"{p._where(owner)} is required; expected {p.allowed()}")
        return FrozenMapping(out)

    def parse_assignments(self, items: Iterable[str], owner: str = "") -> dict[str, Any]:
        """Parse ``["key=value", ...]`` into validated values (unknown keys rejected)."""
        out: dict[str, Any] = {}
        for item in items:
            key, sep, text = item.partition("=")
            key = key.strip()
            if not sep or not key:
                raise ParameterError(
                    f"{owner + ': ' if owner else ''}cannot read {item!r}; expected KEY=VALUE")
            if key in out:
                raise ParameterError(
                    f"{owner + ': ' if owner else ''}parameter {key!r} is given twice; "
                    "give each parameter once")
            out[key] = self._lookup(key, owner).parse(text, owner)
        return out

    def to_json(self, values: Mapping[str, Any]) -> dict[str, Any]:
        """Canonical JSON-able form of resolved values, in declaration order."""
        return {p.name: p.to_json(values[p.name]) for p in self.params if p.name in values}

    def markdown(self) -> str:
        """A Markdown table of the parameters, for the docs."""
        rows = ["| parameter | type | default | allowed | meaning |", "|---|---|---|---|---|"]
        for p in self.params:
            if p.default is not None:
                default = f"`{p.to_json(p.default)}`"
            else:
                default = "required" if p.required else "`none`"
            cells = (f"`{p.name}`", p.type.__name__, default, p.allowed(), p.doc)
            rows.append("| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |")
        return "\n".join(rows)


def resolve_file_params(spec: ParamSpec, values: Mapping[str, Any], base: Path
                        ) -> dict[str, Any]:
    """``values`` with every relative file path of a ``file_names`` parameter made
    relative to ``base`` (an assessment file's folder); names, absolute paths and other
    parameters are left as they are."""
    out = dict(values)
    for param in spec:
        value = out.get(param.name)
        if param.file_names is None or not isinstance(value, str) or not value \
                or value in param.file_names:
            continue
        path = Path(value).expanduser()
        out[param.name] = str(path if path.is_absolute() else base / path)
    return out
