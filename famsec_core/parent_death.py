"""Worker processes that die with their parent: no orphan keeps computing, or waits on a
pipe, after the process that started it is gone (killed with SIGKILL, say).

:func:`die_with_parent` is called first thing in a worker (a process pool's
initializer). On Linux the kernel does it: ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` kills the
worker the moment its parent exits, for any reason. Elsewhere (or if ``prctl`` is not
available) a daemon thread polls the parent's pid every :data:`POLL_S` seconds and ends
the worker when it changes. Either way, a parent that died before the call is caught by
comparing ``os.getppid()`` with the pid the parent passed.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os
import signal
import sys
import threading
import time

__all__ = ["die_with_parent", "POLL_S", "PR_SET_PDEATHSIG"]

#: The ``prctl`` option that asks for a signal when the parent exits (linux/prctl.h).
PR_SET_PDEATHSIG = 1
#: How often the portable watchdog checks the parent (seconds).
POLL_S = 1.0


def _prctl_deathsig() -> bool:
    if not sys.platform.startswith("linux"):
        return False
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6", use_errno=True)
        return int(libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)) == 0
    except (OSError, AttributeError):  # pragma: no cover - no libc, or no prctl in it
        return False


def _watch(parent_pid: int) -> None:
    while True:
        time.sleep(POLL_S)
        if os.getppid() != parent_pid:
            os._exit(1)


def die_with_parent(parent_pid: int) -> str:
    """Make this process end when ``parent_pid`` (its parent) ends; returns how
    (``"prctl"`` or ``"watchdog"``). Exits at once if the parent is already gone."""
    how = "prctl" if _prctl_deathsig() else "watchdog"
    if os.getppid() != parent_pid:
        os._exit(1)  # the parent died before the kernel was asked to tell us
    if how == "watchdog":
        threading.Thread(target=_watch, args=(parent_pid,), daemon=True,
                         name="famsec-parent-watchdog").start()
    return how
