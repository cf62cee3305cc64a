"""The history store: an append-only SQLite file of past runs (x_P's evidence).

Shared by whatever records runs (the engine, through ``RunSink``; a mission assessment)
and whatever reads them (the x_P factors), so it lives in the core.

One row per run: when it was recorded, the task's name, configuration and named
features, the solver's configuration, the outcome samples (float64) with the count of
each outcome label, and the run's provenance. The file:

- is an SQLite database in WAL mode, written only inside ``BEGIN IMMEDIATE``
  transactions with a busy timeout, so several processes can append at once and a
  writer killed mid-transaction leaves the last committed state;
- is created whole: the schema is written to a temporary file that is then linked into
  place, so no reader ever sees a half-created history;
- carries ``PRAGMA application_id`` (:data:`APPLICATION_ID`) and ``PRAGMA user_version``
  (:data:`SCHEMA_VERSION`); a file from a newer schema, an empty file, another SQLite
  database or a corrupt file is refused with a :class:`~famsec_core.StoreError`;
- is append-only: triggers abort any UPDATE or DELETE of a run.

:class:`HistoryStore` implements the engine's ``RunSink`` protocol, so
``simulate(task, solver, ..., sink=store)`` appends every run it computes.
"""

from __future__ import annotations

import json
import math
import os
import sqlite3
import threading
import time
import uuid
from collections.abc import Iterable, Iterator, Mapping, Sequence
from contextlib import contextmanager
from pathlib import Path
from typing import Any

import numpy as np

from .components import Solver, Task
from .errors import EvidenceError, StoreError
from .evidence import HistoryEvidence, HistoryRecord
from .input_errors import InputStoreError
from .input_json import json_kind
from .keys import canonical_json
from .values import RewardDistribution

__all__ = ["APPLICATION_ID", "SCHEMA_VERSION", "HistoryStore"]

#: ``PRAGMA application_id`` of a famsec history file ("FMSH").
APPLICATION_ID = 0x464D5348
#: The schema this code writes and reads; a file with a larger ``user_version`` is refused.
SCHEMA_VERSION = 1
_HEADER = b"SQLite format 3\x00"
#: What a history file is, for error messages.
_HISTORY = "a famsec history (famsec mission --history FILE --record-history)"

_SCHEMA = """
CREATE TABLE meta (key TEXT PRIMARY KEY, value TEXT NOT NULL);
CREATE TABLE runs (
    id            INTEGER PRIMARY KEY AUTOINCREMENT,
    time          REAL    NOT NULL,
    task_name     TEXT    NOT NULL,
    task_config   TEXT    NOT NULL,
    feature_names TEXT    NOT NULL,
    features      TEXT    NOT NULL,
    solver_name   TEXT    NOT NULL,
    solver_key    TEXT    NOT NULL,
    n_outcomes    INTEGER NOT NULL CHECK (n_outcomes > 0),
    outcomes      BLOB    NOT NULL CHECK (length(outcomes) = 8 * n_outcomes),
    outcome_labels TEXT   NOT NULL,
    provenance    TEXT    NOT NULL
);
CREATE INDEX runs_by_task ON runs (task_name);
CREATE INDEX runs_by_solver ON runs (solver_key);
CREATE TRIGGER runs_append_only_update BEFORE UPDATE ON runs
    BEGIN SELECT RAISE(ABORT, 'the famsec history is append-only'); END;
CREATE TRIGGER runs_append_only_delete BEFORE DELETE ON runs
    BEGIN SELECT RAISE(ABORT, 'the famsec history is append-only'); END;
"""
_COLUMNS = ("time", "task_name", "task_config", "feature_names", "features", "solver_name",
            "solver_key", "n_outcomes", "outcomes", "outcome_labels", "provenance")


def _stored_json(value: Any) -> str:
    """:func:`famsec_core.keys.canonical_json` with ``ascii=True``: the form histories
    have always stored, so the solver key of an existing file still matches."""
    return canonical_json(value, ascii=True)


class HistoryStore:
    """An append-only history of runs in the SQLite file ``path``.

    ``create``: make the file if it does not exist (otherwise a missing file is a
    StoreError). ``timeout``: seconds a writer waits for another writer's lock.
    The store keeps one connection per process, opened on first use; it pickles by
    path, so worker processes reopen it.
    """

    def __init__(self, path: str | os.PathLike[str], *, create: bool = True,
                 timeout: float = 30.0) -> None:
        self.path = Path(path)
        self.timeout = float(timeout)
        self._conn: sqlite3.Connection | None = None
        self._pid = -1
        self._lock = threading.RLock()  # one connection per process, shared by its threads
        if not self.path.exists():
            if not create:
                raise StoreError(f"history file {str(self.path)!r} does not exist")
            self._create()
        self._connect()

    # -- opening ----------------------------------------------------------------------
    def _create(self) -> None:
        parent = self.path.parent
        if not parent.is_dir():
            raise StoreError(f"cannot create history {str(self.path)!r}: folder "
                             f"{str(parent)!r} does not exist")
        tmp = parent / f".{self.path.name}.{os.getpid()}.{uuid.uuid4().hex}.tmp"
        try:
            conn = sqlite3.connect(tmp, isolation_level=None)
            try:
                conn.execute("PRAGMA journal_mode=WAL")
                conn.execute(f"PRAGMA application_id={APPLICATION_ID}")
                conn.execute(f"PRAGMA user_version={SCHEMA_VERSION}")
                conn.executescript("BEGIN;" + _SCHEMA + "COMMIT;")
                conn.executemany("INSERT INTO meta VALUES (?, ?)", [
                    ("created", repr(time.time())), ("schema_version", str(SCHEMA_VERSION)),
                    ("format", "famsec history")])
            finally:
                conn.close()
            try:
                os.link(tmp, self.path)  # atomic, and fails if another process won the race
            except FileExistsError:
                pass
            except OSError:  # a file system without hard links
                if not self.path.exists():
                    os.replace(tmp, self.path)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot create history {str(self.path)!r}: {exc}") from None
        finally:
            for p in (tmp, Path(f"{tmp}-wal"), Path(f"{tmp}-shm")):
                p.unlink(missing_ok=True)

    def _check_file(self) -> None:
        p = self.path
        if p.is_dir():
            raise StoreError(f"history {str(p)!r} is a folder; expected a famsec history file")
        try:
            with open(p, "rb") as fh:
                head = fh.read(len(_HEADER))
        except OSError as exc:
            raise StoreError(f"cannot read history {str(p)!r}: {exc.strerror or exc}") from None
        if not head:
            raise InputStoreError(p, "the file is empty", expected=f"{_HISTORY}; remove it, or "
                                  "give a new path to start one")
        if head != _HEADER:
            raise InputStoreError(p, "not an SQLite database (corrupt, or another kind of "
                                  "file)", expected=_HISTORY)

    def _connect(self) -> sqlite3.Connection:
        if self._conn is not None and self._pid == os.getpid():
            return self._conn
        self._check_file()
        try:
            conn = sqlite3.connect(self.path, timeout=self.timeout, isolation_level=None,
                                   check_same_thread=False)
        except sqlite3.Error as exc:
            raise StoreError(f"cannot open history {str(self.path)!r}: {exc}") from None
        try:
            app = conn.execute("PRAGMA application_id").fetchone()[0]
            version = conn.execute("PRAGMA user_version").fetchone()[0]
            if app != APPLICATION_ID:
                raise InputStoreError(self.path, f"{app:#x}: an SQLite database, but not a "
                                      "famsec history", field="application_id",
                                      expected=f"{APPLICATION_ID:#x}, the famsec history id")
            if version > SCHEMA_VERSION:
                raise InputStoreError(self.path, f"schema version {version}, written by a "
                                      "newer famsec", field="user_version",
                                      expected=f"1..{SCHEMA_VERSION}, the versions this "
                                      "famsec reads (upgrade it to read this file)")
            if version < 1:
                raise InputStoreError(self.path, f"schema version {version}",
                                      field="user_version", expected=f"1..{SCHEMA_VERSION}")
            tables = {r[0] for r in conn.execute(
                "SELECT name FROM sqlite_master WHERE type = 'table'")}
            if not {"runs", "meta"} <= tables:
                lost = sorted({"runs", "meta"} - tables)[0]
                raise InputStoreError(self.path, "the table is missing (corrupt)", field=lost,
                                      expected=f"the tables runs and meta ({_HISTORY})")
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=FULL")
            check = conn.execute("PRAGMA quick_check").fetchone()[0]
            if check != "ok":
                raise InputStoreError(self.path, f"corrupt (SQLite's quick_check: {check})",
                                      expected=_HISTORY)
        except sqlite3.DatabaseError as exc:
            conn.close()
            raise InputStoreError(self.path, f"corrupt or unreadable ({exc})",
                                  expected=_HISTORY) from None
        except StoreError:
            conn.close()
            raise
        self._conn, self._pid = conn, os.getpid()
        return conn

    def close(self) -> None:
        """Close this process's connection (reopened on next use)."""
        with self._lock:
            if self._conn is not None and self._pid == os.getpid():
                self._conn.close()
            self._conn = None

    def __enter__(self) -> HistoryStore:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def __reduce__(self) -> tuple[Any, ...]:
        return (HistoryStore, (str(self.path),), {"timeout": self.timeout})

    def __setstate__(self, state: Mapping[str, Any]) -> None:
        self.timeout = float(state["timeout"])

    def __repr__(self) -> str:
        return f"HistoryStore({str(self.path)!r})"

    @contextmanager
    def _read(self) -> Iterator[sqlite3.Connection]:
        with self._lock:
            conn = self._connect()
            try:
                yield conn
            except sqlite3.DatabaseError as exc:
                raise StoreError(f"cannot read history {str(self.path)!r}: {exc}") from None

    # -- writing ----------------------------------------------------------------------
    def append(self, record: HistoryRecord, *, task_name: str | None = None,
               outcome_labels: Mapping[str, int] | None = None,
               provenance: Mapping[str, Any] | None = None) -> int:
        """Append one record; returns its id."""
        return self.append_many([record], task_name=task_name,
                                outcome_labels=[outcome_labels or {}],
                                provenance=[provenance or {}])[0]

    def append_many(self, records: Iterable[HistoryRecord], *, task_name: str | None = None,
                    outcome_labels: Sequence[Mapping[str, int]] | None = None,
                    provenance: Sequence[Mapping[str, Any]] | None = None) -> list[int]:
        """Append records in one transaction: all of them are written, or none.

        ``task_name`` defaults to each record's ``task["name"]``. Records are validated
        as they are read; a bad one rolls the whole transaction back.
        """
        with self._lock:
            return self._append_many(records, task_name, outcome_labels, provenance)

    def _append_many(self, records: Iterable[HistoryRecord], task_name: str | None,
                     outcome_labels: Sequence[Mapping[str, int]] | None,
                     provenance: Sequence[Mapping[str, Any]] | None) -> list[int]:
        conn = self._connect()
        ids: list[int] = []
        try:
            conn.execute("BEGIN IMMEDIATE")
        except sqlite3.Error as exc:
            raise StoreError(f"cannot write history {str(self.path)!r}: {exc}") from None
        try:
            for i, rec in enumerate(records):
                labels = outcome_labels[i] if outcome_labels is not None else {}
                prov = provenance[i] if provenance is not None else {}
                row = self._row(rec, task_name, labels, prov)
                cur = conn.execute(f"INSERT INTO runs ({', '.join(_COLUMNS)}) VALUES "
                                   f"({', '.join('?' * len(_COLUMNS))})", row)
                assert cur.lastrowid is not None  # set by every INSERT
                ids.append(cur.lastrowid)
            conn.execute("COMMIT")
        except BaseException as exc:
            try:
                conn.execute("ROLLBACK")
            except sqlite3.Error:
                pass  # the transaction is gone already; nothing was committed
            if isinstance(exc, sqlite3.Error):
                raise StoreError(f"cannot write history {str(self.path)!r}: {exc}") from None
            raise
        return ids

    @staticmethod
    def _row(rec: HistoryRecord, task_name: str | None, labels: Mapping[str, int],
             provenance: Mapping[str, Any]) -> tuple[Any, ...]:
        if not isinstance(rec, HistoryRecord):
            raise EvidenceError(f"history records must be HistoryRecord, got "
                                f"{type(rec).__name__}")
        name = task_name if task_name is not None else rec.task.get("name")
        if not isinstance(name, str) or not name:
            raise EvidenceError("a history record needs a task name (task['name'] or "
                                "task_name=)")
        names = list(rec.feature_names)
        if len(set(names)) != len(names) or not all(isinstance(n, str) and n for n in names):
            raise EvidenceError(f"feature names {names!r} must be unique non-empty strings")
        if not math.isfinite(rec.time):
            raise EvidenceError(f"record time {rec.time!r} must be a finite number")
        solver = rec.solver
        solver_name = solver.get("name") if isinstance(solver, Mapping) else None
        if not isinstance(solver_name, str):
            raise EvidenceError("a history record's solver configuration needs a 'name'")
        try:
            return (float(rec.time), name, _stored_json(rec.task), json.dumps(names),
                    json.dumps([float(v) for v in rec.features]), solver_name,
                    _stored_json(solver), int(rec.outcomes.size),
                    np.ascontiguousarray(rec.outcomes, dtype="<f8").tobytes(),
                    _stored_json(dict(labels)), _stored_json(provenance))
        except (TypeError, ValueError) as exc:
            raise EvidenceError(f"a history record is not JSON-serialisable: {exc}") from None

    def record_run(self, task: Task, solver: Solver, distribution: RewardDistribution) -> None:
        """The engine's ``RunSink`` hook: append one finished run.

        A task without features is recorded with none (x_P then never finds it similar);
        a summary-only distribution (no samples) cannot be recorded.
        """
        if distribution.samples is None:
            raise StoreError("a run without outcome samples cannot be recorded in the history")
        try:
            feats = task.features()
            names, values = feats.names, feats.values
        except NotImplementedError:
            names, values = (), np.zeros(0)
        prov = dict(distribution.provenance)
        rec = HistoryRecord(feature_names=names, features=values, solver=solver.config(),
                            outcomes=distribution.samples, time=time.time(),
                            task=task.config())
        self.append(rec, task_name=task.name, outcome_labels=distribution.outcome_counts(),
                    provenance=prov)

    # -- reading ----------------------------------------------------------------------
    def __len__(self) -> int:
        with self._read() as conn:
            return int(conn.execute("SELECT count(*) FROM runs").fetchone()[0])

    def records(self, *, task_name: str | None = None, solver: Mapping[str, Any] | None = None,
                solver_name: str | None = None) -> tuple[HistoryRecord, ...]:
        """The stored records, oldest first, optionally filtered by task name and solver
        (its whole configuration, or only its name)."""
        where, args = [], []
        if task_name is not None:
            where.append("task_name = ?")
            args.append(task_name)
        if solver is not None:
            where.append("solver_key = ?")
            args.append(_stored_json(solver))
        if solver_name is not None:
            where.append("solver_name = ?")
            args.append(solver_name)
        sql = ("SELECT id, time, task_config, feature_names, features, solver_key, "
               "n_outcomes, outcomes FROM runs"
               + (" WHERE " + " AND ".join(where) if where else "") + " ORDER BY id")
        with self._read() as conn:
            rows = conn.execute(sql, args).fetchall()
        return tuple(self._record(*row) for row in rows)

    def _record(self, run_id: int, t: Any, task_cfg: Any, names: Any, feats: Any, skey: Any,
                n: Any, blob: Any) -> HistoryRecord:
        """One row checked against the schema; an error names the run and the column."""
        def fail(column: str, problem: str, expected: str) -> InputStoreError:
            return InputStoreError(self.path, problem, field=f"runs[id={run_id}].{column}",
                                   expected=expected)

        def parsed(column: str, text: Any, kind: type, expected: str) -> Any:
            try:
                value = json.loads(text) if isinstance(text, str) else None
            except json.JSONDecodeError as exc:
                raise fail(column, f"not valid JSON ({exc.msg})", expected) from None
            if not isinstance(value, kind):
                raise fail(column, "missing" if value is None else
                           f"got {json_kind(value)}", expected)
            return value

        task = parsed("task_config", task_cfg, dict, "the task's configuration, a JSON "
                      "object with a 'name'")
        solver = parsed("solver_key", skey, dict, "the solver's configuration, a JSON "
                        "object with a 'name'")
        for column, config in (("task_config", task), ("solver_key", solver)):
            if not isinstance(config.get("name"), str):
                raise fail(column, "has no 'name' string", "a component configuration")
        feature_names = parsed("feature_names", names, list, "a JSON array of names")
        features = parsed("features", feats, list, "a JSON array of numbers")
        if not isinstance(t, (int, float)) or not math.isfinite(t):
            raise fail("time", f"got {t!r}", "a finite number of seconds")
        if not isinstance(blob, bytes) or not isinstance(n, int) or n < 1 \
                or len(blob) != 8 * n:
            raise fail("outcomes", "not n_outcomes float64 values", "8 * n_outcomes bytes, "
                       "n_outcomes >= 1")
        outcomes = np.frombuffer(blob, dtype="<f8")
        if not np.isfinite(outcomes).all():
            raise fail("outcomes", f"sample {int(np.argmin(np.isfinite(outcomes)))} is not "
                       "finite", "finite rewards")
        if not all(isinstance(v, str) and v for v in feature_names) \
                or len(set(feature_names)) != len(feature_names):
            raise fail("feature_names", f"got {json.dumps(feature_names)[:60]}",
                       "unique non-empty strings")
        if len(features) != len(feature_names) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)
                for v in features):
            raise fail("features", f"got {json.dumps(features)[:60]}",
                       f"{len(feature_names)} finite numbers, one per feature name")
        try:
            return HistoryRecord(feature_names=feature_names, features=features,
                                 solver=solver, outcomes=outcomes.astype(float), time=t,
                                 task=task)
        except (TypeError, ValueError) as exc:
            raise InputStoreError(self.path, str(exc), field=f"runs[id={run_id}]",
                                  expected="a record famsec wrote") from None

    def check(self) -> int:
        """Read every row against the schema (docs/file-formats.md), before any work uses
        the file: an InputStoreError names the first bad run and column. Returns the
        number of runs."""
        return len(self.records())

    def evidence(self, task: Task, solver: Solver | None = None, *,
                 same_task_name: bool = True) -> HistoryEvidence:
        """x_P evidence for a new ``task`` (and the solver to be used, if given)."""
        feats = task.features()
        history = self.records(task_name=task.name if same_task_name else None)
        return HistoryEvidence(history=history, feature_names=feats.names,
                               features=feats.values,
                               solver=solver.config() if solver is not None else None)

    def schema_version(self) -> int:
        """The file's ``user_version``."""
        with self._read() as conn:
            return int(conn.execute("PRAGMA user_version").fetchone()[0])
