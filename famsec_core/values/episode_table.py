"""A columnar table of simulated episodes: one array per per-episode field, and for
recorded runs flat per-step columns with offsets for ragged episodes."""

from __future__ import annotations

from collections.abc import Iterable, Iterator, Mapping, Sequence
from typing import Any, overload

import attrs
import numpy as np

from ..errors import EvidenceError
from .episode import EpisodeRecord
from .frozen import FrozenMapping
from .jsonable import to_jsonable

__all__ = ["EpisodeTable", "EpisodeTableBuilder", "EpisodeRecords", "TABLE_FORMAT",
           "STEP_FIELDS", "STATE_FIELDS", "DECISION_PREFIX", "as_column"]

#: The ``format`` tag of a table's JSON form (its ``version`` is 1).
TABLE_FORMAT = "famsec-episode-table"
#: Per-step columns that fill :class:`EpisodeRecord` fields (one entry per step):
#: ``beliefs`` holds the belief the policy acted on at each decision (a partially observed
#: task's policy that exposes one; a 2-D float column when every entry has one length).
STEP_FIELDS = ("actions", "rewards", "decisions", "beliefs")
#: Per-state columns that fill :class:`EpisodeRecord` fields (one entry per visited state:
#: the initial one, then one after each step): ``observations`` holds what the agent of a
#: partially observed task observed there (None after a step that ended the episode).
STATE_FIELDS = ("states", "observations")
#: Per-step columns an episode without steps may leave out (the Python path records no
#: decision and no belief for it).
_OPTIONAL_WITHOUT_STEPS = ("decisions", "beliefs")
#: Per-step columns named ``decision.<key>`` hold one per-decision statistic each as a flat
#: array (e.g. ``decision.q``, one row of root Q values per step); a record's
#: ``decisions`` are built from them, one mapping ``{key: value}`` per step.
DECISION_PREFIX = "decision."


def _readonly(values: Any, dtype: Any) -> np.ndarray:
    arr = np.array(values, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr


def _ints(values: Any) -> np.ndarray:
    return _readonly(values, np.int64)


def _floats(values: Any) -> np.ndarray:
    return _readonly(values, np.float64)


def _names(values: Iterable[str]) -> tuple[str, ...]:
    return tuple(values)


def _objects(values: Sequence[Any]) -> np.ndarray:
    arr = np.empty(len(values), dtype=object)
    for i, v in enumerate(values):
        arr[i] = v
    return arr


def _is_int(v: Any) -> bool:
    return isinstance(v, (int, np.integer)) and not isinstance(v, (bool, np.bool_))


def as_column(values: Sequence[Any]) -> np.ndarray:
    """A trace column from per-step values: ``int64`` for integers, ``float64`` for floats,
    a 2-D ``int64`` array for tuples of integers of one length (e.g. the VIP escort's
    ``(u, p)`` states), else an object array holding the values themselves."""
    if all(_is_int(v) for v in values):
        return np.array(values, dtype=np.int64).reshape(len(values))
    if all(isinstance(v, (float, np.floating)) for v in values):
        return np.array(values, dtype=np.float64)
    if values and all(isinstance(v, tuple) for v in values):
        width = len(values[0])
        if width and all(len(v) == width and all(_is_int(x) for x in v) for v in values):
            return np.array(values, dtype=np.int64)
    return _objects(values)


def _cell_values(col: np.ndarray) -> tuple[Any, ...]:
    """The values of a column slice as the record fields hold them."""
    if col.dtype == object:
        return tuple(col.tolist()) if col.ndim == 1 else tuple(col)
    if col.ndim == 1:
        return tuple(col.tolist())
    return tuple(tuple(row) for row in col.tolist())


def _column_json(col: np.ndarray, arrays: bool = False) -> dict[str, Any]:
    if col.dtype == object:
        return {"dtype": "object", "data": [to_jsonable(v) for v in col.tolist()]}
    flat = col.ravel()
    return {"dtype": str(col.dtype), "shape": list(col.shape),
            "data": flat if arrays else flat.tolist()}


def _same_dtype(name: str, values: Any, dtype: Any) -> Any:
    """``values``; when they are an array (as the result store gives them back), its
    dtype must be ``dtype``: a column is never converted, so none loses digits."""
    if isinstance(values, np.ndarray) and values.dtype != np.dtype(dtype):
        raise EvidenceError(f"episode table column {name} has dtype {values.dtype}; "
                            f"expected {np.dtype(dtype)}")
    return values


def _tuple_lists(v: Any) -> Any:
    """JSON lists back to the tuples they were (nested ones too; mappings kept)."""
    return tuple(_tuple_lists(x) for x in v) if isinstance(v, list) else v


def _float_rows(values: Sequence[Any]) -> np.ndarray:
    """A beliefs column: 2-D ``float64`` when every entry is a sequence of numbers of one
    length, else an object array (e.g. with None where a policy had no belief)."""
    if values and all(isinstance(v, tuple) for v in values):
        width = len(values[0])
        if width and all(len(v) == width for v in values):
            try:
                return np.array(values, dtype=np.float64)
            except (TypeError, ValueError):
                pass
    return _objects(values)


def _column_from_json(data: Mapping[str, Any]) -> np.ndarray:
    dtype = str(data["dtype"])
    if dtype == "object":
        return _objects([_tuple_lists(v) for v in data["data"]])
    if dtype not in ("int64", "float64", "int32", "bool"):
        raise EvidenceError(f"episode table column dtype {dtype!r} is not one of int64, "
                            "float64, int32, bool, object")
    values = _same_dtype("data", data["data"], dtype)
    return np.array(values, dtype=dtype).reshape([int(s) for s in data["shape"]])


def _columns(value: Mapping[str, Any] | None) -> FrozenMapping:
    out = {}
    for name, col in (value or {}).items():
        arr = col if isinstance(col, np.ndarray) else as_column(list(col))
        if arr.flags.writeable:
            arr = arr.copy()
            arr.setflags(write=False)
        out[str(name)] = arr
    return FrozenMapping(out)


def _same_column(a: np.ndarray, b: np.ndarray) -> bool:
    if a.dtype != object and b.dtype != object:
        return a.shape == b.shape and bool(np.array_equal(a, b))
    return len(a) == len(b) and _cell_values(a) == _cell_values(b)


@attrs.frozen(eq=False)
class EpisodeTable:
    """The episodes of a run as columns, in episode order.

    Per episode: ``index``, ``reward`` (undiscounted), ``discounted_return``, ``steps`` and
    ``outcome``, a code into ``outcome_names``. The names are kept canonical (sorted,
    each used by some episode; the constructor remaps codes given against any name
    list), so equal runs give equal tables however they were chunked. Recorded runs add
    ``per_step`` columns (``actions``, ``rewards``, ``decisions``, on a partially observed
    task ``beliefs``; more may be added), whose entries for episode ``i`` are
    ``offsets[i] .. offsets[i + 1] - 1`` with ``offsets`` the running sum of ``steps``, and
    ``per_state`` columns (``states``, on a partially observed task ``observations``), one
    entry per visited state, ``offsets[i] + i .. offsets[i + 1] + i``.
    A column's first axis runs over entries; numeric columns are numpy arrays (2-D for
    tuple-valued states), anything else an object array. :class:`EpisodeRecord` objects
    are built only on request (:meth:`record`, :meth:`records`).
    """

    index: np.ndarray = attrs.field(converter=_ints)
    reward: np.ndarray = attrs.field(converter=_floats)
    discounted_return: np.ndarray = attrs.field(converter=_floats)
    steps: np.ndarray = attrs.field(converter=_ints)
    outcome: np.ndarray = attrs.field(converter=_ints)
    outcome_names: tuple[str, ...] = attrs.field(converter=_names)
    per_step: Mapping[str, np.ndarray] = attrs.field(factory=dict, converter=_columns)
    per_state: Mapping[str, np.ndarray] = attrs.field(factory=dict, converter=_columns)
    _offsets: np.ndarray = attrs.field(init=False, repr=False)

    def __attrs_post_init__(self) -> None:
        set_ = object.__setattr__
        n = self.reward.shape[0] if self.reward.ndim == 1 else -1
        for name in ("index", "reward", "discounted_return", "steps", "outcome"):
            arr = getattr(self, name)
            if arr.ndim != 1 or arr.shape[0] != n:
                raise EvidenceError(f"episode table column {name} has shape {arr.shape}; "
                                    f"expected ({n},), one entry per episode")
        if n and (self.steps.min() < 0 or self.outcome.min() < 0
                  or self.outcome.max() >= len(self.outcome_names)):
            raise EvidenceError("episode table: steps must be >= 0 and outcome codes in "
                                f"0..{len(self.outcome_names) - 1}")
        self._canonical_outcomes()
        offsets = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(self.steps, out=offsets[1:])
        offsets.setflags(write=False)
        set_(self, "_offsets", offsets)
        total = int(offsets[-1])
        for kind, columns, want, what in (
                ("per-step", self.per_step, total, "one per step"),
                ("per-state", self.per_state, total + n, "one per step plus one per episode")):
            for name, col in columns.items():
                if col.ndim == 0 or col.shape[0] != want:
                    raise EvidenceError(
                        f"episode table {kind} column {name!r} has {col.shape[:1]} entries; "
                        f"expected {want} ({what})")

    def _canonical_outcomes(self) -> None:
        names = self.outcome_names
        used = np.bincount(self.outcome, minlength=len(names)) > 0
        canon = tuple(sorted({names[c] for c in np.flatnonzero(used)}))
        if canon == names:
            return
        position = {name: i for i, name in enumerate(canon)}
        lookup = np.array([position.get(name, -1) for name in names], dtype=np.int64)
        codes = lookup[self.outcome]
        codes.setflags(write=False)
        object.__setattr__(self, "outcome", codes)
        object.__setattr__(self, "outcome_names", canon)

    # -- building ------------------------------------------------------------------------
    @classmethod
    def empty(cls) -> EpisodeTable:
        """A table of no episodes (the identity of :meth:`concatenate`)."""
        z = np.zeros(0)
        return cls(z, z, z, z, z, ())

    @classmethod
    def from_records(cls, records: Iterable[EpisodeRecord]) -> EpisodeTable:
        """The table of ``records`` (e.g. a third party's ``run_episodes``), in order."""
        builder = EpisodeTableBuilder()
        for rec in records:
            builder.add_record(rec)
        return builder.build()

    @classmethod
    def concatenate(cls, tables: Sequence[EpisodeTable]) -> EpisodeTable:
        """The episodes of ``tables`` one after the other (chunks of one run)."""
        tables = [t for t in tables if t.n] or list(tables[:1])
        if not tables:
            return cls.empty()
        if len(tables) == 1:
            return tables[0]
        names = tuple(sorted({n for t in tables for n in t.outcome_names}))
        position = {name: i for i, name in enumerate(names)}
        codes = [np.array([position[n] for n in t.outcome_names], dtype=np.int64)[t.outcome]
                 for t in tables]
        columns: list[dict[str, np.ndarray]] = [{}, {}]
        for k, attr in enumerate(("per_step", "per_state")):
            # A chunk without steps may leave out the per-step columns a policy gives per
            # decision (decisions, beliefs): it has no entry to give.
            stepless = {id(t) for t in tables if attr == "per_step" and t.offsets[-1] == 0}
            full = [t for t in tables if id(t) not in stepless]
            keys = set(getattr(full[0], attr)) if full else \
                set().union(*(getattr(t, attr) for t in tables))
            for t in tables:
                have = set(getattr(t, attr))
                if have != keys and not (id(t) in stepless and have <= keys):
                    raise EvidenceError(f"episode tables with different {attr} columns "
                                        f"({sorted(keys)} and {sorted(have)}) "
                                        "cannot be concatenated")
            for key in sorted(keys):
                parts = [getattr(t, attr).get(key, _objects([])) for t in tables]
                columns[k][key] = _concat_column(parts)

        def cat(attr: str) -> np.ndarray:
            return np.concatenate([getattr(t, attr) for t in tables])

        return cls(cat("index"), cat("reward"), cat("discounted_return"), cat("steps"),
                   np.concatenate(codes), names, columns[0], columns[1])

    def with_index(self, start: int) -> EpisodeTable:
        """The same episodes indexed ``start, start + 1, ...``."""
        if self.n and self.index[0] == start and self.index[-1] == start + self.n - 1 and \
                np.array_equal(self.index, np.arange(start, start + self.n)):
            return self
        return attrs.evolve(self, index=np.arange(start, start + self.n))

    def take(self, order: Sequence[int] | np.ndarray) -> EpisodeTable:
        """Episodes ``order[0], order[1], ...`` (their traces too), keeping their indices."""
        order = np.asarray(order, dtype=np.int64)
        steps = self.steps[order]
        per_step = {k: v[_ragged(self.offsets[order], steps)] for k, v in self.per_step.items()}
        per_state = {k: v[_ragged(self.offsets[order] + order, steps + 1)]
                     for k, v in self.per_state.items()}
        return EpisodeTable(self.index[order], self.reward[order],
                            self.discounted_return[order], steps, self.outcome[order],
                            self.outcome_names, per_step, per_state)

    # -- reading -------------------------------------------------------------------------
    @property
    def n(self) -> int:
        """Number of episodes."""
        return int(self.reward.shape[0])

    def __len__(self) -> int:
        return self.n

    @overload
    def __getitem__(self, i: int) -> EpisodeRecord: ...

    @overload
    def __getitem__(self, i: slice) -> list[EpisodeRecord]: ...

    def __getitem__(self, i: int | slice) -> EpisodeRecord | list[EpisodeRecord]:
        """Episode ``i`` (or a slice of episodes) as records, built now: code that read a
        solver's ``run_episodes`` result as a list of records keeps working."""
        if isinstance(i, slice):
            return [self.record(k) for k in range(*i.indices(self.n))]
        return self.record(int(i))

    def __iter__(self) -> Iterator[EpisodeRecord]:
        """The episodes as records, built one at a time."""
        return (self.record(k) for k in range(self.n))

    @property
    def recorded(self) -> bool:
        """Whether the table holds per-step data."""
        return bool(self.per_step or self.per_state)

    @property
    def offsets(self) -> np.ndarray:
        """``n + 1`` offsets into the per-step columns (the running sum of ``steps``)."""
        return self._offsets

    def outcomes(self) -> list[str]:
        """The outcome label of every episode."""
        names = self.outcome_names
        return [names[c] for c in self.outcome.tolist()]

    def outcome_counts(self) -> dict[str, int]:
        """Episodes per outcome label (labels that occur, sorted)."""
        counts = np.bincount(self.outcome, minlength=len(self.outcome_names)).tolist()
        return dict(zip(self.outcome_names, counts, strict=True))

    def trace(self, i: int) -> dict[str, np.ndarray]:
        """Episode ``i``'s slice of every per-step and per-state column, by name."""
        lo, hi = int(self._offsets[i]), int(self._offsets[i + 1])
        out = {k: v[lo:hi] for k, v in self.per_step.items()}
        out.update({k: v[lo + i:hi + i + 1] for k, v in self.per_state.items()})
        return out

    def values(self, name: str, i: int) -> tuple[Any, ...]:
        """Episode ``i``'s entries of the trace column ``name``, as record fields hold
        them (tuples of Python values; 2-D rows as tuples)."""
        lo, hi = int(self._offsets[i]), int(self._offsets[i + 1])
        if name in self.per_step:
            return _cell_values(self.per_step[name][lo:hi])
        if name in self.per_state:
            return _cell_values(self.per_state[name][lo + i:hi + i + 1])
        raise KeyError(f"the episode table has no trace column {name!r}; it has "
                       f"{sorted([*self.per_step, *self.per_state])}")

    def record(self, i: int) -> EpisodeRecord:
        """Episode ``i`` as an :class:`EpisodeRecord` (built now)."""
        if not -self.n <= i < self.n:
            raise IndexError(f"episode {i} of a table of {self.n} episodes")
        i %= max(self.n, 1)
        steps = int(self.steps[i])
        fields: dict[str, Any] = {}
        if self.recorded:
            lo = int(self._offsets[i])
            for name in STEP_FIELDS:
                col = self.per_step.get(name)
                if col is not None:
                    fields[name] = _cell_values(col[lo:lo + steps])
            for name in STATE_FIELDS:
                col = self.per_state.get(name)
                if col is not None:
                    fields[name] = _cell_values(col[lo + i:lo + i + steps + 1])
            stats = {k[len(DECISION_PREFIX):]: _cell_values(v[lo:lo + steps])
                     for k, v in self.per_step.items() if k.startswith(DECISION_PREFIX)}
            if stats and "decisions" not in fields:
                fields["decisions"] = tuple(dict(zip(stats, row, strict=True))
                                            for row in zip(*stats.values(), strict=True))
            for name in _OPTIONAL_WITHOUT_STEPS:
                if steps == 0 and name in fields:
                    fields[name] = None
        return EpisodeRecord(int(self.index[i]), float(self.reward[i]),
                             float(self.discounted_return[i]), steps,
                             self.outcome_names[int(self.outcome[i])], **fields)

    def records(self) -> list[EpisodeRecord]:
        """Every episode as an :class:`EpisodeRecord` (built now)."""
        if self.recorded:
            return [self.record(i) for i in range(self.n)]
        names = self.outcome_names
        return [EpisodeRecord(i, r, d, s, names[o]) for i, r, d, s, o in zip(
            self.index.tolist(), self.reward.tolist(), self.discounted_return.tolist(),
            self.steps.tolist(), self.outcome.tolist(), strict=True)]

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, EpisodeTable):
            if isinstance(other, (list, tuple, EpisodeRecords)):
                return self.records() == list(other)
            return NotImplemented
        if self.outcome_names != other.outcome_names:
            return False
        if not all(np.array_equal(getattr(self, f), getattr(other, f)) for f in
                   ("index", "reward", "discounted_return", "steps", "outcome")):
            return False
        for attr in ("per_step", "per_state"):
            a, b = getattr(self, attr), getattr(other, attr)
            if set(a) != set(b) or not all(_same_column(a[k], b[k]) for k in a):
                return False
        return True

    __hash__ = None  # type: ignore[assignment]

    # -- JSON ----------------------------------------------------------------------------
    def to_json(self, *, arrays: bool = False) -> dict[str, Any]:
        """A JSON document of the columns (lists of numbers; object cells as JSON).

        ``arrays``: numeric columns stay numpy arrays (the flat values of a 2-D one), for
        a writer that encodes them itself (the result store); :meth:`from_json` reads
        either form.
        """
        def numbers(col: np.ndarray) -> Any:
            return col if arrays else col.tolist()

        return {"format": TABLE_FORMAT, "version": 1, "n": self.n,
                "index": numbers(self.index), "reward": numbers(self.reward),
                "discounted_return": numbers(self.discounted_return),
                "steps": numbers(self.steps), "outcome": numbers(self.outcome),
                "outcome_names": list(self.outcome_names),
                "per_step": {k: _column_json(v, arrays) for k, v in self.per_step.items()},
                "per_state": {k: _column_json(v, arrays) for k, v in self.per_state.items()}}

    @classmethod
    def from_json(cls, data: Mapping[str, Any]) -> EpisodeTable:
        if data.get("format") != TABLE_FORMAT or data.get("version") != 1:
            raise EvidenceError(f"not an episode table of version 1 (format "
                                f"{data.get('format')!r}, version {data.get('version')!r})")
        index, reward, discounted, steps, outcome = (
            _same_dtype(name, data[name], dtype) for name, dtype in (
                ("index", np.int64), ("reward", np.float64),
                ("discounted_return", np.float64), ("steps", np.int64),
                ("outcome", np.int64)))
        return cls(index, reward, discounted, steps, outcome,
                   tuple(str(s) for s in data["outcome_names"]),
                   {k: _column_from_json(v) for k, v in data["per_step"].items()},
                   {k: _column_from_json(v) for k, v in data["per_state"].items()})


def _ragged(starts: np.ndarray, lengths: np.ndarray) -> np.ndarray:
    """Indices ``starts[k] .. starts[k] + lengths[k] - 1`` for every ``k``, concatenated."""
    total = int(lengths.sum())
    ends = np.cumsum(lengths)
    return np.repeat(starts - (ends - lengths), lengths) + np.arange(total, dtype=np.int64)


def _concat_column(parts: Sequence[np.ndarray]) -> np.ndarray:
    used = [p for p in parts if p.shape[0]] or list(parts[:1])
    kinds = {(p.dtype == object, p.shape[1:]) for p in used}
    if len(kinds) == 1 and len({p.dtype for p in used}) == 1:
        return np.concatenate(used)
    return _objects([v for p in used for v in _cell_values(p)])


class EpisodeTableBuilder:
    """Appends episodes one at a time (the Python path, a solver's own loop) and builds the
    :class:`EpisodeTable`. Outcome labels are coded as they come."""

    def __init__(self) -> None:
        self._cols: tuple[list[float], list[float], list[int], list[int]] = ([], [], [], [])
        self._index: list[int] = []
        self._codes: dict[str, int] = {}
        self._traces: dict[str, list[Any]] = {}
        self._has: dict[str, int] = {}

    def __len__(self) -> int:
        return len(self._cols[0])

    def add(self, reward: float, discounted_return: float, steps: int, outcome: str, *,
            index: int | None = None, **traces: Sequence[Any] | None) -> None:
        """One episode; ``traces`` by column name (``states``, ``actions``, ``rewards``,
        ``decisions``, or any other per-step or per-state column), None for absent."""
        i = len(self)
        code = self._codes.get(outcome)
        if code is None:
            if not isinstance(outcome, str):
                raise EvidenceError(f"episode {i} has outcome {outcome!r}; outcomes are "
                                    "strings")
            code = self._codes[outcome] = len(self._codes)
        r, d, s, o = self._cols
        r.append(reward)
        d.append(discounted_return)
        s.append(steps)
        o.append(code)
        self._index.append(i if index is None else index)
        missing = [k for k in self._traces if traces.get(k) is None]
        for name in missing:
            traces.setdefault(name, None)
        for name, values in traces.items():
            if values is None:
                if steps == 0 and name in _OPTIONAL_WITHOUT_STEPS and name in self._traces:
                    continue  # the Python path records no decisions for a 0-step episode
                if name in self._traces:
                    raise EvidenceError(f"episode {i} has no {name} but earlier episodes do; "
                                        "a run records every episode or none")
                continue
            got = len(values)
            want = steps + 1 if name in STATE_FIELDS else steps
            if got != want:
                raise EvidenceError(f"episode {i} has {got} {name} for {steps} steps; "
                                    f"expected {want}")
            column = self._traces.get(name)
            if column is None:
                if i and not (name in _OPTIONAL_WITHOUT_STEPS and not any(self._cols[2][:i])):
                    raise EvidenceError(f"episode {i} has {name} but episode 0 has none; "
                                        "a run records every episode or none")
                column = self._traces[name] = []
            column.extend(values)

    def add_record(self, rec: EpisodeRecord) -> None:
        """One :class:`EpisodeRecord` (its index is kept)."""
        self.add(rec.reward, rec.discounted_return, rec.steps, rec.outcome, index=rec.index,
                 states=rec.states, actions=rec.actions, rewards=rec.rewards,
                 decisions=rec.decisions, observations=rec.observations,
                 beliefs=rec.beliefs)

    def build(self) -> EpisodeTable:
        r, d, s, o = self._cols
        names = sorted(self._codes, key=self._codes.__getitem__)
        per_step = {k: _float_rows(v) if k == "beliefs" else as_column(v)
                    for k, v in self._traces.items() if k not in STATE_FIELDS}
        per_state = {k: as_column(v) for k, v in self._traces.items() if k in STATE_FIELDS}
        return EpisodeTable(self._index, r, d, s, o, names, per_step, per_state)


class EpisodeRecords(Sequence[EpisodeRecord]):
    """A read-only sequence view of a table's episodes as :class:`EpisodeRecord` objects,
    built when indexed or iterated (``RewardDistribution.episodes``)."""

    __slots__ = ("table",)

    def __init__(self, table: EpisodeTable) -> None:
        self.table = table

    def __len__(self) -> int:
        return self.table.n

    @overload
    def __getitem__(self, i: int) -> EpisodeRecord: ...

    @overload
    def __getitem__(self, i: slice) -> list[EpisodeRecord]: ...

    def __getitem__(self, i: int | slice) -> EpisodeRecord | list[EpisodeRecord]:
        if isinstance(i, slice):
            return [self.table.record(k) for k in range(*i.indices(self.table.n))]
        return self.table.record(int(i))

    def __iter__(self) -> Iterator[EpisodeRecord]:
        if self.table.recorded:
            return iter(self.table)
        return iter(self.table.records())

    def __eq__(self, other: object) -> bool:
        if isinstance(other, EpisodeRecords):
            return self.table == other.table
        if isinstance(other, Sequence):
            return list(self) == list(other)
        return NotImplemented

    __hash__ = None  # type: ignore[assignment]

    def __repr__(self) -> str:
        return f"EpisodeRecords({self.table.n} episodes)"
