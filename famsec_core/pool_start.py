"""Starting a local worker pool, and waiting on it, without a hang or a stray traceback.

A ``ProcessPoolExecutor`` forks its workers at its first submission and runs a manager
thread, which starts a feeder thread for its queue. When the system refuses one of these
(``RLIMIT_NPROC``, a control group's ``pids.max``, memory), the refusal surfaces in the
main thread (a fork's ``OSError``, a thread's ``RuntimeError``) or kills the manager
thread, whose futures then never finish and whose traceback Python prints on stderr.
:func:`start_pool` runs one no-op job through a new pool, so a refused start is known
before any work and reported as one :class:`~famsec_core.errors.WorkerStartError` line;
:func:`pool_thread_errors` keeps the exception that ends a pool's manager thread (instead
of its traceback on stderr); :func:`completed` waits on a pool's futures and treats a
manager thread that has ended as a broken pool.
"""

from __future__ import annotations

import contextlib
import threading
from collections.abc import Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Executor, Future, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any

from .errors import WorkerStartError
from .process_limits import process_room

__all__ = ["start_pool", "pool_thread_errors", "completed", "start_refused",
           "POOL_CHECK_S"]

#: How often (seconds) a run waiting on its pool checks that the pool can still answer.
POOL_CHECK_S = 1.0


def _ready() -> None:
    return None


def start_pool(pool: Executor) -> None:
    """Start ``pool``'s processes and threads by running a no-op job through it.

    ``OSError`` (a fork refused) or ``RuntimeError`` (a thread refused) from the start
    propagate; so does ``BrokenProcessPool`` when a worker dies at once."""
    for _ in completed([pool.submit(_ready)], pool):
        pass


def completed(futures: Iterable[Future[Any]], executor: Executor,
              check_s: float | None = None) -> Iterator[set[Future[Any]]]:
    """Yield sets of finished futures until none is left; raise ``BrokenProcessPool``
    when ``executor`` is a process pool whose manager thread ended with futures owed
    (they would never finish). Results are not taken: the caller calls ``result()``."""
    remaining = set(futures)
    while remaining:
        done, _ = wait(remaining, timeout=POOL_CHECK_S if check_s is None else check_s,
                       return_when=FIRST_COMPLETED)
        remaining -= done
        if done:
            yield done
        elif not _manager_alive(executor):
            raise BrokenProcessPool(f"the pool's manager thread ended with {len(remaining)} "
                                    "job(s) not returned")


def _manager_alive(executor: Executor) -> bool:
    thread = getattr(executor, "_executor_manager_thread", None)
    return thread is None or thread.is_alive()


@contextlib.contextmanager
def pool_thread_errors(pool: Executor) -> Iterator[list[BaseException]]:
    """Within the block, an exception that ends ``pool``'s manager thread is kept in the
    list yielded instead of printed with its traceback; other threads' go to the hook in
    place before."""
    caught: list[BaseException] = []
    previous = threading.excepthook

    def hook(args: threading.ExceptHookArgs) -> None:
        if args.thread is not None and \
                args.thread is getattr(pool, "_executor_manager_thread", None) and \
                args.exc_value is not None:
            caught.append(args.exc_value)
        else:
            previous(args)

    threading.excepthook = hook
    try:
        yield caught
    finally:
        threading.excepthook = previous


def start_refused(workers: int, cause: BaseException) -> WorkerStartError:
    """The one-line error for a pool of ``workers`` whose start the system refused."""
    room = process_room()
    limit = (f"a limit on processes and threads was reached ({room.limit} once the pool "
             "stopped)" if room is not None else
             "a limit on processes, threads or memory was reached")
    what = "a worker process" if isinstance(cause, OSError) else "a thread"
    return WorkerStartError(f"--workers {workers}: the system refused to start {what} for "
                            f"the worker pool ({type(cause).__name__}: {cause}): {limit}; "
                            "ask for fewer --workers")
