"""The ``rerun`` plugin's entry point: registers the recorder ``rerun``.

It stays import-light: registering :class:`~famsec_rerun.TraceRecorder` imports no rerun;
rerun loads only when a recorder starts writing a recording.
"""

from __future__ import annotations

from famsec_core import Registrar, hookimpl

from .recorder import TraceRecorder

__all__ = ["famsec_register_recorders"]


@hookimpl
def famsec_register_recorders(registry: Registrar) -> None:
    """Register the recorder ``rerun`` (:class:`~famsec_rerun.TraceRecorder`)."""
    registry.add(TraceRecorder)
