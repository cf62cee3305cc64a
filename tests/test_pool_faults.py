"""A local pool that breaks while this process takes chunks back from it never leaves a
run waiting for ever (``famsec_core.chunk_runner``)."""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import sys
import threading
import time
from concurrent.futures.process import BrokenProcessPool
from pathlib import Path
from typing import Any

import pytest

from famsec_core import chunk_runner


def _sleep(seconds: float) -> float:
    time.sleep(seconds)
    return seconds


def test_guard_ignores_the_error_only_for_a_cancelled_future() -> None:
    cancelled: cf.Future[Any] = cf.Future()
    chunk_runner._tolerate_cancel(cancelled)
    assert cancelled.cancel()
    cancelled.set_exception(BrokenProcessPool("a worker died"))  # ignored: no error
    assert cancelled.cancelled()

    pending: cf.Future[Any] = cf.Future()
    chunk_runner._tolerate_cancel(pending)
    pending.set_exception(BrokenProcessPool("a worker died"))
    assert isinstance(pending.exception(), BrokenProcessPool)
    if sys.version_info < (3, 12):  # a finished future still refuses a second result
        with pytest.raises(cf.InvalidStateError):
            pending.set_exception(BrokenProcessPool("again"))


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses fork and SIGKILL")
def test_a_pool_broken_with_a_cancelled_future_pending_fails_every_other_future() -> None:
    """The race the guard closes, made certain: one worker, so most chunks wait in the
    pool's pending table; one of them is cancelled (this process took it back), then the
    worker is killed. The pool fails every pending future; without the guard its manager
    thread died on the cancelled one (Python 3.11) and the others never finished."""
    pool = cf.ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("fork"))
    try:
        futures = [pool.submit(_sleep, 5.0) for _ in range(8)]
        for fut in futures:
            chunk_runner._tolerate_cancel(fut)
        assert futures[3].cancel()  # still pending: the pool holds at most two queued
        deadline = time.monotonic() + 10
        while not getattr(pool, "_processes", None) and time.monotonic() < deadline:
            time.sleep(0.01)
        for pid in list(pool._processes):  # type: ignore[attr-defined]
            os.kill(pid, signal.SIGKILL)
        others = futures[:3] + futures[4:]
        done, not_done = cf.wait(others, timeout=20)
        assert not not_done, "futures left waiting: the pool's manager thread died"
        assert all(isinstance(f.exception(), BrokenProcessPool) for f in done)
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


class _DeadManagerExecutor(cf.Executor):
    """An executor whose futures never finish and whose manager thread has ended."""

    def __init__(self) -> None:
        self._executor_manager_thread = threading.Thread(target=lambda: None)
        self._executor_manager_thread.start()
        self._executor_manager_thread.join()

    def submit(self, fn: Any, /, *args: Any, **kwargs: Any) -> cf.Future[Any]:
        return cf.Future()


def test_a_pool_whose_manager_ended_is_a_broken_pool_not_a_wait_for_ever(
        monkeypatch: pytest.MonkeyPatch) -> None:
    from famsec_core import pool_start
    from famsec_core.progress import Progress
    from famsec_core.testing.toy_solvers import ConstantSolver
    from famsec_core.testing.toy_tasks import ChainTask

    monkeypatch.setattr(pool_start, "POOL_CHECK_S", 0.05)
    task, solver = ChainTask(), ConstantSolver()
    job = chunk_runner._Job(run_id="r", seed=0, max_steps=10, record=False)
    runner = chunk_runner._Runner(task, solver, job, 4, Progress(4, False))
    t0 = time.monotonic()
    with pytest.raises(BrokenProcessPool):
        runner.submit_all(_DeadManagerExecutor(), job, [(0, 2), (2, 4)])
    assert time.monotonic() - t0 < 5



# -- the system refusing a pool's processes or threads ----------------------------------

def test_process_room_under_rlimit_nproc(monkeypatch: pytest.MonkeyPatch) -> None:
    import resource

    from famsec_core import process_limits

    monkeypatch.setattr(resource, "getrlimit", lambda which: (50, 50))
    monkeypatch.setattr(os, "getuid", lambda: 54321)  # a user with no process here
    room = process_limits._rlimit_room()
    assert room is not None and room.free == 50 and "RLIMIT_NPROC 50" in room.limit
    monkeypatch.setattr(os, "getuid", lambda: 0)  # root is exempt from RLIMIT_NPROC
    assert process_limits._rlimit_room() is None


@pytest.mark.parametrize("line, folder", [("0::/jobs/a", "jobs/a"),
                                          ("8:pids:/jobs/b", "pids/jobs/b"),
                                          ("4:cpu,pids:/c", "pids/c")])
def test_cgroup_room_reads_pids_max(tmp_path: Path, line: str, folder: str) -> None:
    from famsec_core.process_limits import cgroup_room

    (tmp_path / folder).mkdir(parents=True)
    (tmp_path / folder / "pids.max").write_text("40\n")
    (tmp_path / folder / "pids.current").write_text("35\n")
    room = cgroup_room(tmp_path, ["9:name=systemd:/", line])
    assert room is not None and room.free == 5 and "pids.max 40" in room.limit
    (tmp_path / folder / "pids.max").write_text("max\n")
    assert cgroup_room(tmp_path, [line]) is None
    assert cgroup_room(tmp_path, ["1:cpu:/"]) is None


def test_workers_are_bounded_by_the_room_for_processes(monkeypatch: pytest.MonkeyPatch
                                                       ) -> None:
    from famsec_core import resources
    from famsec_core.errors import ParameterError
    from famsec_core.process_limits import ProcessRoom

    monkeypatch.setattr(resources, "usable_cpus", lambda: 8)
    monkeypatch.setattr(resources, "process_room",
                        lambda: ProcessRoom(5, "RLIMIT_NPROC 9 for this user, 4 in use"))
    # 5 free: 3 threads of the pool, so this process and 2 children
    assert resources.worker_limit()[0] == 3
    with pytest.raises(ParameterError) as info:
        resources.check_workers(4)
    assert "RLIMIT_NPROC 9" in str(info.value) and "--workers 4" in str(info.value)


def _toy_simulate(workers: int) -> Any:
    from famsec_core.engine import simulate
    from famsec_core.testing.toy_solvers import ConstantSolver
    from famsec_core.testing.toy_tasks import ChainTask

    return simulate(ChainTask(), ConstantSolver(), episodes=60, seed=3, workers=workers,
                    store=None)


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forks its workers")
def test_a_refused_fork_is_one_worker_start_error(monkeypatch: pytest.MonkeyPatch) -> None:
    import errno

    from famsec_core import chunk_runner as cr
    from famsec_core.errors import WorkerStartError

    monkeypatch.setattr(cr, "start_method", lambda: "fork")

    def refuse() -> int:
        raise BlockingIOError(errno.EAGAIN, "Resource temporarily unavailable")

    monkeypatch.setattr(os, "fork", refuse)
    with pytest.raises(WorkerStartError) as info:
        _toy_simulate(2)
    assert "--workers 2" in str(info.value) and "worker process" in str(info.value)
    monkeypatch.undo()
    assert _toy_simulate(2).n == 60  # the next pool starts as usual


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="forks its workers")
def test_a_refused_pool_thread_is_one_worker_start_error_and_no_traceback(
        monkeypatch: pytest.MonkeyPatch, capfd: pytest.CaptureFixture[str]) -> None:
    """The pool's manager thread starts its queue's feeder thread; when the system
    refuses it, the manager thread dies: famsec keeps its exception (no traceback on
    stderr) and reports the refusal instead of waiting for the chunks."""
    import multiprocessing.queues

    from famsec_core import chunk_runner as cr
    from famsec_core import pool_start
    from famsec_core.errors import WorkerStartError

    monkeypatch.setattr(cr, "start_method", lambda: "fork")
    monkeypatch.setattr(pool_start, "POOL_CHECK_S", 0.05)

    def refuse(self: Any) -> None:
        raise RuntimeError("can't start new thread")

    monkeypatch.setattr(multiprocessing.queues.Queue, "_start_thread", refuse)
    with pytest.raises(WorkerStartError) as info:
        _toy_simulate(2)
    assert "--workers 2" in str(info.value) and "a thread" in str(info.value)
    assert "Traceback" not in capfd.readouterr().err
