"""The ``Recorder`` interface: a visual trace of a run (graphs, episodes, histograms, sweeps).

A recorder writes one recording file. Whoever traces a run (``famsec reproduce --rerun``)
creates one from the registry, ``famsec_core.create("recorder", name, path=...)``, logs to
it and closes it; a plugin supplies the implementation (e.g. ``rerun``), registered with
the ``famsec_register_recorders`` hook. The caller never imports the implementing plugin.

The contract every recorder keeps:

- its arguments (path, entity paths, data) are checked before anything is written; bad
  input raises a :class:`~famsec_core.errors.FamsecError` naming the value;
- the file appears only when :meth:`Recorder.close` succeeds, whole; :meth:`Recorder.abort`
  (or an exception leaving a ``with`` block) leaves no file and no temporary file;
- each entity path holds one thing (repeated :meth:`Recorder.log_text` calls accumulate);
- a recorder may be switched off (``enabled`` False): it still checks every call but
  writes nothing;
- :meth:`Recorder.entities` reads back which entity paths a finished recording holds.
"""

from __future__ import annotations

import abc
import os
from collections.abc import Callable, Hashable, Iterable, Mapping, Sequence
from pathlib import Path
from types import TracebackType
from typing import Any, ClassVar

from .components import Component
from .errors import ParameterError
from .params import Param, ParamSpec
from .values import EpisodeRecord, RewardDistribution

__all__ = ["Recorder", "StateToAgents", "check_file_path"]

#: Maps a task's state to agent name -> the graph node it occupies.
StateToAgents = Callable[[Any], Mapping[str, Hashable]]


def _path_text(value: Any) -> str:
    """A file path given as a string or ``os.PathLike``, as a non-empty string."""
    try:
        text = os.fspath(value)
    except TypeError:
        raise ValueError(f"got {value!r} ({type(value).__name__}); expected a file "
                         "path") from None
    if isinstance(text, bytes) or not text.strip():
        raise ValueError(f"got {value!r}; expected a non-empty file path")
    return text


def check_file_path(path: str | os.PathLike[str], suffix: str, what: str) -> Path:
    """``path`` as an absolute ``Path`` to a new or existing file in a writable folder.

    ``suffix`` (e.g. ``".rrd"``), if not empty, is the ending the name must have; ``what``
    names the file in errors. Raises ParameterError; writes nothing.
    """
    try:
        p = Path(_path_text(path)).expanduser()
    except ValueError as exc:
        raise ParameterError(f"{what} path: {exc}") from None
    if suffix and p.suffix.lower() != suffix:
        raise ParameterError(f"{what} path {str(path)!r} must end in {suffix}")
    p = p.absolute()
    if p.is_dir():
        raise ParameterError(f"{what} path {str(path)!r} is a folder; give a file name"
                             + (f" ending in {suffix}" if suffix else ""))
    parent = p.parent
    if not parent.exists():
        raise ParameterError(f"the folder {str(parent)!r} of {what} path {str(path)!r} does "
                             "not exist; create it first or choose an existing folder")
    if not parent.is_dir():
        raise ParameterError(f"{str(parent)!r}, the folder of {what} path {str(path)!r}, is "
                             "not a folder")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise ParameterError(f"the folder {str(parent)!r} of {what} path {str(path)!r} is "
                             "not writable")
    return p


class Recorder(Component):
    """A recording of visual traces, written whole to the file ``path`` on :meth:`close`.

    ``Recorder(path, **params)`` or ``create("recorder", name, path=path, **params)``.
    Subclasses extend :attr:`params` (which declares ``path``), set :attr:`suffix` to the
    file ending they write, check the path in ``__init__`` (:meth:`check_path`) and
    implement the ``log_*`` methods, :meth:`close` and :meth:`abort`. Used as a context
    manager, a recorder closes on a normal exit and aborts when an exception leaves the
    block (the exception still propagates).
    """

    kind = "recorder"
    #: The file-name ending this recorder writes (``""``: any).
    suffix: ClassVar[str] = ""
    params = ParamSpec((
        Param("path", object, None, "the recording file to write (a string or path-like)",
              validator=_path_text),
    ))

    def __init__(self, path: str | os.PathLike[str] | None = None, **values: Any) -> None:
        if path is not None:
            values["path"] = path
        super().__init__(**values)

    @classmethod
    def check_path(cls, path: str | os.PathLike[str]) -> Path:
        """The absolute path of a recording this recorder could write; ParameterError if it
        could not (wrong ending, a folder, a missing or unwritable folder). Writes nothing,
        so a command can refuse a bad path before any work starts."""
        return check_file_path(path, cls.suffix, f"{cls.name} recording")

    @property
    def enabled(self) -> bool:
        """Whether anything is written (False: calls are checked, nothing is written)."""
        return True

    def __enter__(self) -> Recorder:
        return self

    def __exit__(self, exc_type: type[BaseException] | None, exc: BaseException | None,
                 tb: TracebackType | None) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()

    def __reduce__(self) -> tuple[Any, ...]:
        raise TypeError(f"{self.label()} writes a file; it cannot be pickled or copied")

    @classmethod
    @abc.abstractmethod
    def entities(cls, path: str | os.PathLike[str]) -> tuple[str, ...]:
        """The entity paths the finished recording at ``path`` holds, sorted (the parts an
        entity was drawn as may add paths below it); a FamsecError if it cannot be read."""

    @abc.abstractmethod
    def close(self) -> None:
        """Finish the recording and put it at ``path`` (a no-op when already closed)."""

    @abc.abstractmethod
    def abort(self) -> None:
        """Drop everything logged; ``path`` is left untouched and no temporary file stays."""

    @abc.abstractmethod
    def log_graph(self, entity: str, nodes: Sequence[Hashable],
                  edges: Iterable[tuple[Hashable, Hashable]],
                  positions: Mapping[Hashable, Sequence[float]],
                  labels: Mapping[Hashable, str] | None = None, *,
                  colors: Mapping[Hashable, Sequence[int]] | None = None) -> None:
        """A network: ``nodes`` at ``positions`` (x, y with y up), undirected ``edges``,
        optional node ``labels`` and RGB(A) ``colors`` (0..255)."""

    @abc.abstractmethod
    def log_episode(self, entity: str, episode: EpisodeRecord,
                    positions: Mapping[Hashable, Sequence[float]],
                    state_to_agents: StateToAgents, *, graph: str | None = None) -> None:
        """One episode recorded with ``record=True``, step by step: where each agent is
        (``state_to_agents(state)`` -> agent -> node, placed at ``positions``), the rewards
        and, if the episode has decisions, each decision's root Q values and visits."""

    @abc.abstractmethod
    def log_histogram(self, entity: str, samples: RewardDistribution | Iterable[float],
                      bins: int | Sequence[float] = 20) -> None:
        """A histogram of reward samples: a bin count, or ascending bin edges."""

    @abc.abstractmethod
    def log_sweep(self, entity: str, xs: Iterable[int], ys: Iterable[float], label: str, *,
                  timeline: str = "depth") -> None:
        """A series ``ys`` over integer ``xs`` on the named ``timeline`` (NaN: a gap)."""

    @abc.abstractmethod
    def log_text(self, entity: str, text: str, *, level: str = "INFO") -> None:
        """A note; repeated calls on one entity accumulate."""

    @abc.abstractmethod
    def log_document(self, entity: str, markdown: str) -> None:
        """A Markdown document."""
