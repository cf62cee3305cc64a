"""The exceptions famsec raises: one base class, so callers can catch them all."""

from __future__ import annotations

from collections.abc import Sequence

__all__ = [
    "FamsecError",
    "ParameterError",
    "UnsupportedTaskError",
    "EvidenceError",
    "UnknownComponentError",
    "DuplicateComponentError",
    "PluginError",
    "StoreError",
    "WorkerLostError",
    "WorkerStartError",
    "ConformanceError",
]


class FamsecError(ValueError):
    """Base class of every error famsec raises on bad input or bad configuration.

    The message always names the offending value and what is allowed; the CLI prints
    it as one line.
    """


class ParameterError(FamsecError):
    """A component parameter is unknown, unparsable or outside its allowed range."""


class UnsupportedTaskError(ParameterError):
    """A solver cannot solve a task (``Solver.refusal``); the message says why."""


class EvidenceError(FamsecError):
    """The evidence handed to a factor is malformed (NaN rewards, empty samples, ...)."""


class UnknownComponentError(FamsecError, LookupError):
    """No component of that kind has that name."""


class DuplicateComponentError(FamsecError):
    """Two plugins registered components of the same kind under one name."""


class PluginError(FamsecError):
    """A plugin is broken: it failed to import or register, implements an unknown hook, or
    one of its components broke its contract (returned the wrong type, raised an
    unexpected exception). The CLI exits with status 3 (docs/cli.md).

    ``plugin`` and ``distribution`` name the plugin when known (None otherwise);
    ``component`` is e.g. ``"solver 'mcts'"``.
    """

    def __init__(self, message: str, *, plugin: str | None = None,
                 distribution: str | None = None, component: str | None = None) -> None:
        super().__init__(message)
        self.plugin, self.distribution, self.component = plugin, distribution, component


class StoreError(FamsecError):
    """The result store or a history file is unusable (corrupt, newer schema, ...)."""


class WorkerLostError(FamsecError):
    """Local worker processes kept dying (killed, or out of memory) and the run stopped;
    nothing of it was stored. The CLI exits with status 2, as for other resource limits."""


class WorkerStartError(ParameterError):
    """The system refused to start a local worker pool's process or thread (a limit on
    processes, threads or memory was reached) before any of its work ran; the message
    names ``--workers`` and the limit when known. The CLI exits with status 2."""


class ConformanceError(AssertionError):
    """A component does not conform to its interface; ``problems`` lists what is wrong.

    Raised by the testing kit (:mod:`famsec_core.testing`); an ``AssertionError``, not a
    FamsecError, so pytest reports it as a failed test with every problem listed.
    """

    def __init__(self, component: str, problems: Sequence[str]) -> None:
        self.component = component
        self.problems = tuple(problems)
        lines = "\n".join(f"  - {p}" for p in self.problems)
        super().__init__(f"{component} fails {len(self.problems)} conformance "
                         f"check{'s' if len(self.problems) != 1 else ''}:\n{lines}")
