"""``RecordingFile``: one rerun stream written into a hidden temporary file, renamed on finish.

The stream is the recorder's own ``rerun.RecordingStream`` (never rerun's global one). It
streams into ``.<name>.<random>.part`` beside the target; :meth:`RecordingFile.finish`
flushes it and renames it onto the target in one step, :meth:`RecordingFile.discard`
removes it, so a failed run leaves neither a half-written recording nor the temporary
file (a finaliser removes it too if the object is dropped unfinished).
"""

from __future__ import annotations

import contextlib
import os
import uuid
import warnings
import weakref
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import rerun as rr
import rerun.blueprint as rrb
from rerun.error_utils import RerunWarning

from famsec_core.errors import EvidenceError, FamsecError, ParameterError

__all__ = ["RecordingFile"]


def _remove(path: Path) -> None:
    try:
        path.unlink()
    except OSError:  # already gone, or the folder went away: nothing left to clean
        pass


class RecordingFile:
    """A rerun stream into a temporary file that becomes ``path`` on :meth:`finish`."""

    def __init__(self, rec: rr.RecordingStream, path: Path, tmp: Path) -> None:
        self.path = path
        self._rec: rr.RecordingStream | None = rec
        self._tmp: Path | None = tmp
        self._cleanup = weakref.finalize(self, _remove, tmp)

    @classmethod
    def open(cls, path: Path, application_id: str, recording_name: str | None
             ) -> RecordingFile | None:
        """Start a recording of ``path``; None if rerun itself has logging disabled.

        The temporary file is created like any new file (mode 0o666 less the umask),
        exclusively. ParameterError if it cannot be written.
        """
        tmp = path.with_name(f".{path.name}.{uuid.uuid4().hex[:12]}.part")
        try:
            os.close(os.open(tmp, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o666))
        except OSError as exc:
            raise ParameterError(f"cannot write the rerun recording {str(path)!r}: "
                                 f"{exc.strerror or exc}") from None
        try:
            rec = rr.RecordingStream(application_id, recording_id=uuid.uuid4())
            if not rec.is_enabled():  # rerun read RERUN differently: respect it
                _remove(tmp)
                return None
            out = cls(rec, path, tmp)
            rec.save(tmp)
            if recording_name:
                rec.send_recording_name(recording_name)
        except Exception as exc:
            _remove(tmp)
            raise ParameterError(
                f"cannot write the rerun recording {str(path)!r}: {exc}") from exc
        return out

    def send(self, path: str, *archetypes: Any, static: bool = False) -> None:
        """Log ``archetypes`` at entity ``path`` (static: outside every timeline)."""
        assert self._rec is not None
        for a in archetypes:
            self._rec.log(path, a, static=static, strict=True)

    def at(self, path: str, timeline: str, t: int, archetype: Any) -> None:
        """Log one row at ``t`` on ``timeline`` without touching the stream's time state."""
        assert self._rec is not None
        self._rec.set_time(timeline, sequence=t)
        try:
            self._rec.log(path, archetype, strict=True)
        finally:
            self._rec.reset_time()

    def columns(self, path: str, timeline: str, times: Iterable[int], columns: Any) -> None:
        """Send a column batch, one row per time on the sequence ``timeline``."""
        assert self._rec is not None
        self._rec.send_columns(
            path, indexes=[rr.TimeColumn(timeline, sequence=np.fromiter(times, dtype=np.int64))],
            columns=columns, strict=True)

    @staticmethod
    @contextlib.contextmanager
    def strict(path: str) -> Iterator[None]:
        """Turn rerun's warnings (rerun drops data it rejects) into a famsec error."""
        with warnings.catch_warnings():
            warnings.simplefilter("error", RerunWarning)
            try:
                yield
            except FamsecError:
                raise
            except (RerunWarning, ValueError, TypeError) as exc:
                raise EvidenceError(f"rerun rejected the data for {path!r}: {exc}") from None

    def finish(self, blueprint: rrb.Blueprint | None) -> None:
        """Send ``blueprint`` (if any), flush, and move the file onto :attr:`path`."""
        rec, tmp = self._rec, self._tmp
        if rec is None or tmp is None:
            return
        try:
            if blueprint is not None:
                rec.send_blueprint(blueprint, make_active=True, make_default=True)
            rec.flush()
            rec.disconnect()
            os.replace(tmp, self.path)
        except Exception as exc:
            self.discard()
            if isinstance(exc, FamsecError):
                raise
            raise ParameterError(
                f"cannot write the rerun recording {str(self.path)!r}: {exc}") from exc
        self._cleanup.detach()
        self._rec = None
        self._tmp = None

    def discard(self) -> None:
        """Stop the stream and remove the temporary file; :attr:`path` is left untouched."""
        rec, self._rec = self._rec, None
        if rec is not None:
            try:
                rec.disconnect()
            except Exception:
                pass
        if self._tmp is not None:
            _remove(self._tmp)
            self._tmp = None
        self._cleanup.detach()
