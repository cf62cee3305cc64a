"""``check_recorder``: a trace written whole on ``close()``; bad input refused; no leftovers."""

from __future__ import annotations

import tempfile
from collections.abc import Hashable, Mapping, Sequence
from pathlib import Path
from typing import Any

from ..errors import FamsecError
from ..recorder import Recorder
from ..values import EpisodeRecord, RewardDistribution
from .component_checks import component_problems
from .problems import Problems

__all__ = ["check_recorder"]


def _trace_episode() -> EpisodeRecord:
    """Two steps on the path 1 - 2 - 3, with decisions (root Q values and visits)."""
    return EpisodeRecord(index=0, reward=9.0, discounted_return=-1.0 + 0.9 * 10.0, steps=2,
                         outcome="exit", states=((1, 3), (2, 3), (3, 3)), actions=(1, 1),
                         rewards=(-1.0, 10.0),
                         decisions=({"q": [0.5, 2.0], "n": [3, 7]},
                                    {"q": [1.0, 9.0], "n": [1, 9]}))


#: What :func:`_record_trace` logs.
_TRACE_ENTITIES = ("network", "episodes/ep0", "histograms/h", "sweeps/x_q", "notes", "config")


def _record_trace(rec: Recorder) -> None:
    nodes, edges = [1, 2, 3], [(1, 2), (2, 3)]
    positions: dict[Hashable, Sequence[float]] = {1: (0.0, 0.0), 2: (1.0, 0.0),
                                                 3: (2.0, 1.0)}
    rec.log_graph("network", nodes, edges, positions, colors={3: (0, 170, 0)})
    rec.log_episode("episodes/ep0", _trace_episode(), positions,
                    lambda s: {"agent": s[0], "other": s[1]}, graph="network")
    rec.log_histogram("histograms/h", RewardDistribution.from_samples([1.0, 2.0, 2.5, 4.0]),
                      bins=3)
    rec.log_sweep("sweeps/x_q", [1, 2, 3], [0.5, float("nan"), 1.2], "x_Q")
    rec.log_text("notes", "first note")
    rec.log_text("notes", "second note")
    rec.log_document("config", "# a run\n\nits settings")


def check_recorder(recorder_cls: type[Recorder], *,
                   params: Mapping[str, Any] | None = None) -> None:
    """Check a Recorder class by recording a small synthetic trace; raise ConformanceError.

    ``params`` are passed besides ``path`` (a file in a fresh temporary folder, named with
    the class's ``suffix``). A recorder that is switched off in this environment
    (``enabled`` False) is checked for writing nothing.
    """
    label = f"recorder {getattr(recorder_cls, 'name', recorder_cls.__name__)!r}"
    p = Problems(label)
    if not p.expect(isinstance(recorder_cls, type) and issubclass(recorder_cls, Recorder),
                    f"{recorder_cls!r} is not a Recorder subclass"):
        p.raise_if_any()
    kwargs = dict(params or {})
    with tempfile.TemporaryDirectory(prefix="famsec-check-") as tmp:
        folder = Path(tmp)
        target = folder / f"trace{recorder_cls.suffix or '.trace'}"
        with p.attempt("checking paths"):
            p.expect(recorder_cls.check_path(target) == target.absolute(),
                     "check_path() must return the absolute path")
            for bad in (folder, folder / "missing" / target.name):
                try:
                    recorder_cls.check_path(bad)
                except FamsecError:
                    pass
                else:
                    p.add(f"check_path({str(bad)!r}) must raise a FamsecError")
        with p.attempt("recording a trace"):
            rec = recorder_cls(target, **kwargs)
            component_problems(rec, p, rebuild=False)
            _record_trace(rec)
            p.expect(not target.exists(), "the recording exists before close(); it must "
                     "appear whole, on close()")
            for doing, call in (
                    ("a second graph on a used entity path",
                     lambda: rec.log_graph("network", [1], [], {1: (0.0, 0.0)})),
                    ("a histogram of a summary-only distribution",
                     lambda: rec.log_histogram("histograms/summary",
                                               RewardDistribution.gaussian(0.0, 1.0))),
                    ("a sweep with more x than y values",
                     lambda: rec.log_sweep("sweeps/bad", [1, 2], [1.0], "bad"))):
                try:
                    call()
                except FamsecError:
                    pass
                else:
                    p.add(f"{doing} must raise a FamsecError")
            rec.close()
            rec.close()  # a second close is a no-op
            if rec.enabled:
                p.expect(target.is_file() and target.stat().st_size > 0,
                         "close() wrote no recording (or an empty one)")
                held = recorder_cls.entities(target)
                for entity in _TRACE_ENTITIES:
                    p.expect(any(e.strip("/") == entity or e.strip("/").startswith(entity + "/")
                                 for e in held),
                             f"entities() of the recording lacks {entity!r}: {list(held)}")
            else:
                p.expect(not target.exists(), "a recorder that is switched off wrote a file")
            left = sorted(f.name for f in folder.iterdir() if f != target)
            p.expect(not left, f"close() left other files behind: {left}")
            try:
                rec.log_text("notes", "after close")
            except Exception:  # any error: logging to a closed recorder must not pass
                pass
            else:
                p.add("logging after close() must raise")
        with p.attempt("aborting a trace"):
            aborted = folder / f"aborted{recorder_cls.suffix or '.trace'}"
            try:
                with recorder_cls(aborted, **kwargs) as rec:
                    _record_trace(rec)
                    raise KeyError("stop")
            except KeyError:
                pass
            left = sorted(f.name for f in folder.iterdir() if f != target)
            p.expect(not left, f"an aborted recording left files behind: {left}")
    p.raise_if_any()
