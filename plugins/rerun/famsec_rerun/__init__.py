"""famsec visual traces: rerun recordings of episodes, MCTS decisions and factor sweeps.

Quick use::

    from famsec_rerun import TraceRecorder

    with TraceRecorder("traces.rrd") as rec:      # written atomically on a clean exit
        rec.log_graph("network", nodes, edges, positions)
        rec.log_episode("episodes/ep0", episode, positions, lambda s: {"ugv": s[0],
                        "pursuer": s[1]})
        rec.log_histogram("histograms/depth9", distribution, bins=30)
        rec.log_sweep("sweeps/exp1", depths, xq_values, "x_Q vs depth 9")

Then ``rerun traces.rrd``. ``RERUN=off`` turns recording off (calls are still checked).
Importing this package does not import rerun; the recorder and reader load it on first use.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from .paths import RECORDING_SUFFIX, check_recording_path, recording_enabled

if TYPE_CHECKING:
    from .reading import RecordingContents, component_rows, read_recording
    from .recorder import TraceRecorder

__all__ = ["TraceRecorder", "RecordingContents", "read_recording", "component_rows",
           "check_recording_path", "recording_enabled", "RECORDING_SUFFIX"]

_LAZY = {"TraceRecorder": "recorder", "RecordingContents": "reading",
         "read_recording": "reading", "component_rows": "reading"}


def __getattr__(name: str) -> Any:
    module = _LAZY.get(name)
    if module is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    from importlib import import_module

    value = getattr(import_module(f".{module}", __name__), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(__all__)
