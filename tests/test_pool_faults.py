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
    from famsec_core.progress import Progress
    from famsec_core.testing.toy_solvers import ConstantSolver
    from famsec_core.testing.toy_tasks import ChainTask

    monkeypatch.setattr(chunk_runner, "_POOL_CHECK_S", 0.05)
    task, solver = ChainTask(), ConstantSolver()
    job = chunk_runner._Job(run_id="r", seed=0, max_steps=10, record=False)
    runner = chunk_runner._Runner(task, solver, job, 4, Progress(4, False))
    t0 = time.monotonic()
    with pytest.raises(BrokenProcessPool):
        runner.submit_all(_DeadManagerExecutor(), job, [(0, 2), (2, 4)])
    assert time.monotonic() - t0 < 5

