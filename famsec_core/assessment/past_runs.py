"""x_P's evidence in an assessment: the history file, read before the runs, and the
assessment's own runs recorded into it afterwards.

A run is not its own past: records identical to one of the assessment's runs (same
canonical task and solver configuration and the same outcome samples) are left out of
x_P's evidence, and a run already recorded is not appended again. A history that does
not exist yet is created only when a run is recorded into it, so an assessment that fails
or is interrupted before then leaves no file behind.
"""

from __future__ import annotations

import os
from pathlib import Path

import attrs
import numpy as np

from ..components import Solver, Task
from ..errors import StoreError
from ..evidence import HistoryEvidence, HistoryRecord
from ..history import HistoryStore
from ..keys import canonical_json
from ..values import RewardDistribution

__all__ = ["PastRuns", "open_history"]


@attrs.frozen
class PastRuns:
    """A checked history: its store, or ``None`` for a new file not created yet."""

    path: Path
    store: HistoryStore | None
    record: bool

    @property
    def new(self) -> bool:
        return self.store is None

    def evidence(self, task: Task, solver: Solver) -> HistoryEvidence:
        """x_P evidence from the history as it is now (empty for a new file)."""
        if self.store is not None:
            return self.store.evidence(task, solver)
        feats = task.features()
        return HistoryEvidence(history=(), feature_names=feats.names, features=feats.values,
                               solver=solver.config())

    def without_run(self, evidence: HistoryEvidence, task: Task, solver: Solver,
                    run: RewardDistribution) -> tuple[HistoryEvidence, int]:
        """``evidence`` without the records identical to ``run``, and how many there were."""
        keys = _keys(task, solver)
        kept = tuple(r for r in evidence.history if not _same_run(r, *keys, run))
        return attrs.evolve(evidence, history=kept), len(evidence.history) - len(kept)

    def append(self, task: Task, solver: Solver, run: RewardDistribution) -> str:
        """Record ``run`` (unless the identical run is there); return what the note says."""
        store = self.store if self.store is not None else HistoryStore(self.path, create=True)
        try:
            keys = _keys(task, solver)
            if any(_same_run(r, *keys, run)
                   for r in store.records(task_name=task.name, solver=solver.config())):
                return "already recorded (same task, solver and outcomes); not appended again"
            store.record_run(task, solver, run)
            return f"appended ({run.n} episodes); the history now holds {len(store)} run(s)"
        finally:
            if self.store is None:
                store.close()

    def close(self) -> None:
        if self.store is not None:
            self.store.close()


def _keys(task: Task, solver: Solver) -> tuple[str, str]:
    return canonical_json(task.config(), ascii=True), canonical_json(solver.config(), ascii=True)


def _same_run(record: HistoryRecord, task_key: str, solver_key: str,
              run: RewardDistribution) -> bool:
    return (canonical_json(record.task, ascii=True) == task_key
            and canonical_json(record.solver, ascii=True) == solver_key
            and run.samples is not None and np.array_equal(record.outcomes, run.samples))


def open_history(path: Path, record: bool) -> PastRuns:
    """The history at ``path``, checked: it must exist unless runs are recorded into it,
    in which case its folder must be writable (the file is created on the first record)."""
    if path.is_dir():
        raise StoreError(f"history {str(path)!r} is a folder; expected a history file")
    if path.exists():
        store = HistoryStore(path, create=False)
        try:
            store.check()  # every row, also those of other tasks, before any run
        except BaseException:
            store.close()
            raise
        return PastRuns(path, store, record)
    if not record:
        raise StoreError(f"history file {str(path)!r} does not exist; to start a new history, "
                         "record into it (record = true)")
    parent = path.parent if str(path.parent) else Path(".")
    if not parent.is_dir():
        raise StoreError(f"cannot create history {str(path)!r}: folder {str(parent)!r} does "
                         "not exist")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise StoreError(f"cannot create history {str(path)!r}: folder {str(parent)!r} is not "
                         "writable")
    return PastRuns(path, None, record)
