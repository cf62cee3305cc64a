"""The history store: round trip, append-only, schema version, bad files, concurrency, kills."""

from __future__ import annotations

import multiprocessing as mp
import os
import pickle
import signal
import sqlite3
import time
from pathlib import Path

import numpy as np
import pytest

import famsec_core as fc
from famsec_core import EvidenceError, HistoryRecord, HistoryStore, StoreError
from famsec_core.history import APPLICATION_ID, SCHEMA_VERSION
from famsec_core.input_errors import InputStoreError

SOLVER = {"kind": "solver", "name": "mcts", "version": "1", "params": {"depth": 3}}


def record(i: int = 0, n: int = 5, writer: int = 0) -> HistoryRecord:
    rng = np.random.default_rng(i + 1000 * writer)
    return HistoryRecord(feature_names=("p_trans", "n_nodes"),
                         features=(0.5 + 0.01 * i, 13.0), solver=SOLVER,
                         outcomes=rng.normal(size=n), time=1.7e9 + i,
                         task={"name": "vip-escort", "writer": writer, "i": i})


def test_round_trip(tmp_path: Path) -> None:
    store = HistoryStore(tmp_path / "h.db")
    recs = [record(i, n=3 + i) for i in range(4)]
    ids = store.append_many(recs)
    assert ids == [1, 2, 3, 4] and len(store) == 4
    back = HistoryStore(tmp_path / "h.db", create=False).records()
    assert back == tuple(recs)
    assert back[2].outcomes.tolist() == recs[2].outcomes.tolist()  # bit for bit
    assert store.records(solver=SOLVER) == tuple(recs)
    assert store.records(solver={**SOLVER, "params": {"depth": 4}}) == ()
    assert len(store.records(solver_name="mcts", task_name="vip-escort")) == 4
    assert store.schema_version() == SCHEMA_VERSION
    conn = sqlite3.connect(tmp_path / "h.db")
    assert conn.execute("PRAGMA journal_mode").fetchone()[0] == "wal"
    assert conn.execute("PRAGMA application_id").fetchone()[0] == APPLICATION_ID


def test_append_only(tmp_path: Path) -> None:
    store = HistoryStore(tmp_path / "h.db")
    store.append(record())
    conn = sqlite3.connect(tmp_path / "h.db")
    for sql in ("UPDATE runs SET time = 0", "DELETE FROM runs"):
        with pytest.raises(sqlite3.DatabaseError, match="append-only"):
            conn.execute(sql)
    assert len(store) == 1


def test_bad_record_rolls_back_the_whole_batch(tmp_path: Path) -> None:
    store = HistoryStore(tmp_path / "h.db")
    store.append(record(0))

    def batch():
        yield record(1)
        yield record(2)
        yield "not a record"

    with pytest.raises(EvidenceError, match="HistoryRecord"):
        store.append_many(batch())
    assert len(store) == 1
    bad_solver = HistoryRecord(("a",), (1.0,), {"params": {}}, (1.0,), 0.0, {"name": "t"})
    with pytest.raises(EvidenceError, match="'name'"):
        store.append(bad_solver)
    with pytest.raises(EvidenceError, match="task name"):
        store.append(HistoryRecord(("a",), (1.0,), SOLVER, (1.0,)))
    with pytest.raises(EvidenceError, match="feature names"):
        HistoryRecord(("a", "b"), (1.0,), SOLVER, (1.0,))
    assert len(store) == 1


def test_newer_schema_is_refused(tmp_path: Path) -> None:
    p = tmp_path / "h.db"
    HistoryStore(p).append(record())
    conn = sqlite3.connect(p)
    conn.execute(f"PRAGMA user_version = {SCHEMA_VERSION + 1}")
    conn.close()
    with pytest.raises(InputStoreError) as err:
        HistoryStore(p)
    assert (err.value.path, err.value.field) == (str(p), "user_version")


@pytest.mark.parametrize("content", [
    b"", b"\x00" * 5000, b"SQLite format 3\x00" + os.urandom(3000), b"x_P history, honest",
])
def test_bad_files(tmp_path: Path, content: bytes) -> None:
    p = tmp_path / "h.db"
    p.write_bytes(content)
    with pytest.raises(InputStoreError) as err:
        HistoryStore(p)
    assert (err.value.path, err.value.line, err.value.field) == (str(p), None, None)


def test_truncated_and_foreign_files(tmp_path: Path) -> None:
    p = tmp_path / "h.db"
    store = HistoryStore(p)
    store.append_many([record(i, n=400) for i in range(30)])
    store.close()
    data = p.read_bytes()
    cut = tmp_path / "cut.db"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(StoreError, match="corrupt|unreadable"):
        HistoryStore(cut).records()
    other = tmp_path / "other.db"
    sqlite3.connect(other).execute("CREATE TABLE t (x)")
    with pytest.raises(InputStoreError) as err:
        HistoryStore(other)
    assert (err.value.path, err.value.field) == (str(other), "application_id")
    with pytest.raises(StoreError, match="does not exist"):
        HistoryStore(tmp_path / "missing.db", create=False)
    with pytest.raises(StoreError, match="folder"):
        HistoryStore(tmp_path)
    with pytest.raises(StoreError, match="folder .* does not exist"):
        HistoryStore(tmp_path / "no" / "h.db")


def test_pickles_by_path(tmp_path: Path) -> None:
    store = HistoryStore(tmp_path / "h.db", timeout=5.0)
    store.append(record())
    copy = pickle.loads(pickle.dumps(store))
    assert copy.path == store.path and copy.timeout == 5.0 and len(copy) == 1


def test_threads_share_one_store(tmp_path: Path) -> None:
    from concurrent.futures import ThreadPoolExecutor

    store = HistoryStore(tmp_path / "h.db")
    with ThreadPoolExecutor(4) as pool:
        list(pool.map(lambda w: [store.append(record(i, writer=w)) for i in range(10)],
                      range(4)))
    assert len(store) == 40


# -- several processes -----------------------------------------------------------------
def _writer(path: str, writer: int, count: int) -> None:
    store = HistoryStore(path, timeout=60.0)
    for i in range(count):
        store.append(record(i, n=20, writer=writer))


def test_concurrent_writers(tmp_path: Path) -> None:
    """Four processes create (racing) and append to one file at once."""
    path = str(tmp_path / "h.db")
    ctx = mp.get_context("spawn")
    procs = [ctx.Process(target=_writer, args=(path, w, 40)) for w in range(4)]
    for p in procs:
        p.start()
    for p in procs:
        p.join(120)
        assert p.exitcode == 0
    recs = HistoryStore(path, create=False).records()
    assert len(recs) == 160
    for w in range(4):
        mine = [r for r in recs if r.task["writer"] == w]
        assert [r.task["i"] for r in mine] == list(range(40))  # each writer's order kept
        assert all(r == record(r.task["i"], n=20, writer=w) for r in mine)


def _stalled_writer(path: str, marker: str) -> None:
    store = HistoryStore(path)
    store.append_many([record(i, writer=1) for i in range(3)])  # committed

    def batch():
        for i in range(3, 10):
            yield record(i, writer=1)
        Path(marker).write_text("inside the transaction")
        time.sleep(600)
        yield record(99, writer=1)

    store.append_many(batch())


def test_writer_killed_mid_transaction(tmp_path: Path) -> None:
    path, marker = str(tmp_path / "h.db"), tmp_path / "marker"
    proc = mp.get_context("spawn").Process(target=_stalled_writer, args=(path, str(marker)))
    proc.start()
    deadline = time.monotonic() + 60
    while not marker.exists():
        assert time.monotonic() < deadline and proc.is_alive()
        time.sleep(0.02)
    os.kill(proc.pid, signal.SIGKILL)
    proc.join(10)
    store = HistoryStore(path, create=False)
    recs = store.records()
    assert [r.task["i"] for r in recs] == [0, 1, 2]  # nothing of the open transaction
    store.append(record(50))  # the lock died with the writer
    assert len(store) == 4
    assert sqlite3.connect(path).execute("PRAGMA integrity_check").fetchone()[0] == "ok"


def _busy_writer(path: str) -> None:
    store = HistoryStore(path)
    i = 0
    while True:
        store.append_many([record(i, n=50, writer=2), record(i + 1, n=50, writer=2)])
        i += 2


def test_writer_killed_at_a_random_moment(tmp_path: Path) -> None:
    path = str(tmp_path / "h.db")
    HistoryStore(path).append(record(0))
    proc = mp.get_context("spawn").Process(target=_busy_writer, args=(path,))
    proc.start()
    store = HistoryStore(path)
    deadline = time.monotonic() + 60
    while len(store) < 40:
        assert time.monotonic() < deadline and proc.is_alive()
        time.sleep(0.01)
    os.kill(proc.pid, signal.SIGKILL)
    proc.join(10)
    recs = HistoryStore(path).records()
    assert len(recs) % 2 == 1  # whole pairs only, plus the first record
    assert sqlite3.connect(path).execute("PRAGMA integrity_check").fetchone()[0] == "ok"


# -- the engine's sink -----------------------------------------------------------------
class _Stay(fc.Policy):
    def act(self, state, rng):
        return int(rng.integers(4))


class RandomSolver(fc.Solver):
    name = "random-walk-test"
    summary = "uniformly random actions (test only)"

    def solve(self, task, seed):
        return _Stay()


def test_engine_appends_every_run(tmp_path: Path) -> None:
    from famsec_core.engine import RunSink, simulate

    store = HistoryStore(tmp_path / "h.db")
    assert isinstance(store, RunSink)
    task = fc.create("task", "vip-escort", p_trans=0.8)
    dist = simulate(task, RandomSolver(), episodes=20, seed=3, workers=1, sink=store,
                    progress=False)
    (rec,) = store.records()
    assert rec.outcomes.tolist() == dist.samples.tolist()
    assert rec.feature_names == task.features().names
    assert rec.features.tolist() == task.features().values.tolist()
    assert rec.solver == RandomSolver().config() and rec.task == task.config()
    ev = store.evidence(task, RandomSolver())
    assert len(ev.history) == 1 and ev.solver == RandomSolver().config()
    with pytest.raises(StoreError, match="without outcome samples"):
        store.record_run(task, RandomSolver(), fc.RewardDistribution.gaussian(0.0, 1.0))
