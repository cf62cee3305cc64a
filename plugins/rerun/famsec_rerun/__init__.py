"""famsec visual traces: rerun recordings of episodes, MCTS decisions and factor sweeps.

The plugin registers :class:`TraceRecorder` as the recorder ``rerun``; whoever traces a run
creates it from the registry without importing this package::

    import famsec_core as fc

    with fc.create("recorder", "rerun", path="traces.rrd") as rec:   # written on a clean exit
        rec.log_graph("network", nodes, edges, positions)
        rec.log_episode("episodes/ep0", episode, positions, lambda s: {"ugv": s[0],
                        "pursuer": s[1]})
        rec.log_histogram("histograms/depth9", distribution, bins=30)
        rec.log_sweep("sweeps/exp1", depths, xq_values, "x_Q vs depth 9")

Then ``rerun traces.rrd``. ``RERUN=off`` turns recording off (calls are still checked).
Importing this package does not import rerun; a recorder loads it when it starts writing,
the reader when it reads.
"""

from __future__ import annotations

from .paths import RECORDING_SUFFIX, check_recording_path, recording_enabled
from .reading import RecordingContents, component_rows, read_recording
from .recorder import TraceRecorder

__all__ = ["TraceRecorder", "RecordingContents", "read_recording", "component_rows",
           "check_recording_path", "recording_enabled", "RECORDING_SUFFIX"]
