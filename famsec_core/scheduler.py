"""Where simulations run beyond this machine: a dask.distributed scheduler.

A ``scheduler`` argument (of :func:`famsec_core.engine.simulate`,
:func:`famsec_core.engine.simulate_many`, ``run_assessment``, ``build_dataset``, ...; the
``--scheduler`` option of the commands) is one of

- a ``distributed.Client``: used as it is and left open;
- an address that ``distributed.Client`` accepts (``tcp://host:8786``, ``host:8786``):
  connected for the call (at most :data:`CONNECT_TIMEOUT_S` seconds of waiting) and closed
  after;
- ``local:N``: a ``LocalCluster`` of N worker processes (one thread each, no dashboard)
  started for the call and shut down after.

It is an argument of running, never part of what is declared (an assessment file, a
dataset, a store key): the numbers do not depend on it. dask is famsec's ``dask`` extra;
without it a scheduler stops before any work with one line naming the extra.
"""

from __future__ import annotations

import contextlib
import logging
from collections.abc import Iterator
from typing import Any

import attrs

from .errors import FamsecError, ParameterError
from .extras import require_extra

__all__ = ["SCHEDULER_ENV", "CONNECT_TIMEOUT_S", "LOCAL_PREFIX", "SchedulerError",
           "SchedulerAddress", "Execution", "check_scheduler", "connect", "is_client",
           "cluster_slots", "local_cluster"]

#: Environment variable read by the commands when neither ``--scheduler`` nor
#: ``--workers`` is given.
SCHEDULER_ENV = "FAMSEC_SCHEDULER"
#: Seconds to wait for a scheduler to answer, and for it to have a worker.
CONNECT_TIMEOUT_S = 10.0
#: ``local:N`` starts a LocalCluster of N worker processes.
LOCAL_PREFIX = "local:"


class SchedulerError(FamsecError):
    """A dask scheduler is unusable: it does not answer, has no workers, or its workers
    run other code than this process (exit status 2, like bad input)."""


@attrs.frozen
class SchedulerAddress:
    """A scheduler named by text: an address, or ``local:N`` (``local_workers`` = N)."""

    text: str
    local_workers: int | None = None

    @classmethod
    def parse(cls, text: str, option: str = "scheduler") -> SchedulerAddress:
        """``local:N`` (N >= 1) or a non-empty address; errors name ``option``."""
        value = str(text).strip()
        if value.startswith(LOCAL_PREFIX):
            count = value[len(LOCAL_PREFIX):].strip()
            if not count.isdigit() or int(count) < 1:
                raise ParameterError(f"{option} {text!r}: expected local:N with N an integer "
                                     ">= 1 (worker processes), or a scheduler address such "
                                     "as tcp://host:8786")
            return cls(value, int(count))
        if not value or any(c.isspace() for c in value):
            raise ParameterError(f"{option} {text!r} is not a scheduler address; expected "
                                 "e.g. tcp://host:8786, or local:N for N local worker "
                                 "processes")
        return cls(value)


@attrs.frozen
class Execution:
    """Where one command's simulations run: ``workers`` local processes (None: the
    engine's choice), or the dask ``client`` (a connected ``distributed.Client``)."""

    workers: int | None = None
    client: Any = None


def is_client(value: Any) -> bool:
    """Whether ``value`` is a ``distributed.Client`` (without importing dask)."""
    cls = type(value)
    return cls.__name__ == "Client" and cls.__module__.startswith("distributed")


def check_scheduler(scheduler: Any, option: str = "scheduler") -> Any:
    """``scheduler`` checked: None, a Client, or a :class:`SchedulerAddress` (parsed from
    text); the dask extra is required for anything but None."""
    if scheduler is None:
        return None
    if is_client(scheduler):
        return scheduler
    if isinstance(scheduler, str):
        scheduler = SchedulerAddress.parse(scheduler, option)
    if not isinstance(scheduler, SchedulerAddress):
        raise ParameterError(f"{option} {scheduler!r} must be a distributed.Client, a "
                             "scheduler address or local:N")
    require_extra("dask", option)
    return scheduler


@contextlib.contextmanager
def connect(scheduler: Any, option: str = "scheduler") -> Iterator[Any]:
    """A connected ``distributed.Client`` for ``scheduler`` (see the module), closed (and a
    ``local:N`` cluster shut down) on leaving unless it was given as a Client."""
    checked = check_scheduler(scheduler, option)
    if checked is None:
        raise ParameterError(f"{option}: no scheduler given")
    if is_client(checked):
        yield checked
        return
    from distributed import Client

    with contextlib.ExitStack() as stack:
        if checked.local_workers is not None:
            cluster = stack.enter_context(local_cluster(checked.local_workers))
            client = stack.enter_context(Client(cluster))
        else:
            try:
                client = Client(checked.text, timeout=CONNECT_TIMEOUT_S)
            except (OSError, TimeoutError, ValueError) as exc:
                raise SchedulerError(
                    f"{option} {checked.text!r}: no dask scheduler answered within "
                    f"{CONNECT_TIMEOUT_S:g} s ({type(exc).__name__}); start one with "
                    "`dask scheduler` and workers with `dask worker ADDRESS`") from None
            stack.enter_context(client)
            _wait_for_workers(client, checked.text, option)
        yield client


def local_cluster(workers: int) -> Any:
    """The ``LocalCluster`` of ``local:N``: ``workers`` processes of one thread each, no
    dashboard (the scheduler's small HTTP server on a free port of this host only)."""
    require_extra("dask", "a local dask cluster")
    from distributed import LocalCluster

    return LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                        dashboard_address=None, silence_logs=logging.ERROR,
                        scheduler_kwargs={"dashboard_address": "127.0.0.1:0"})


def _wait_for_workers(client: Any, address: str, option: str) -> None:
    try:
        client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
    except (OSError, TimeoutError):
        raise SchedulerError(f"{option} {address!r}: the scheduler has no workers (waited "
                             f"{CONNECT_TIMEOUT_S:g} s); start some with `dask worker "
                             f"{address}`") from None


def cluster_slots(client: Any) -> int:
    """Worker threads on the cluster now (at least 1): how many tasks run at once."""
    return max(1, sum(int(n) for n in client.nthreads().values()))
