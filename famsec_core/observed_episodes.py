"""Observed episodes of a partially observed tabular task: the file format and its checks.

What an agent with a sensor field sees of an episode, enough to rebuild its beliefs: the
actions it took, the observed (controlled) part's index before the first step and after
every step, and the sensor bits after every step that did not end the episode. Indices
are the tabular export's, 0-based: the controlled part of its
:class:`~famsec_core.tabular.FactoredLayout` (the escort's UGV node ``u`` is index
``u - 1``) and the action index. The hidden part (the escort's pursuer) never appears.

The file is one JSON object::

    {"format": "famsec-observed-episodes", "version": 1,
     "task": {"name": "vip-escort-sensors", "params": {"tp": 0.85}},      (optional)
     "source": "field trial 3",                                           (optional)
     "episodes": [
       {"actions": [1, 0, 2], "controlled": [0, 1, 4, 5], "ended": false,
        "bits": ["010000000", "000100000", "000000001"]},
       ...]}

Per episode: ``actions`` (``T`` integers, ``T >= 0``), ``controlled`` (``T + 1``
integers: the start, then one after each step), ``ended`` (whether the last step ended
the episode: it then gave no observation) and ``bits`` (one entry per step that did not
end the episode, ``T - ended`` of them; each a string of ``0``/``1`` characters or a list
of 0/1 integers, one per sensor in ascending sensor order). ``ended`` is needed because
whether a step ended the episode may depend on the hidden part (the escort's capture).
Other keys are ignored.

:func:`read_observed_episodes` checks the whole file before anything uses it; an error is
one line naming the file, the episode (0-based), the step and the field.
:meth:`ObservedEpisodes.check_against` refuses observations a task's model cannot
produce. :func:`observed_episodes_of` converts the recorded episodes of a run (their
``observations`` column) into this form.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Hashable, Mapping, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from .atomic_files import atomic_write_text
from .converters import item_tuple
from .errors import EvidenceError, FamsecError
from .observation_model import SensorObservationModel
from .tabular import FactoredLayout, TabularMDP
from .values import FrozenMapping, to_jsonable

__all__ = ["OBSERVED_EPISODES_FORMAT", "OBSERVED_EPISODES_VERSION", "ObservedEpisode",
           "ObservedEpisodes", "read_observed_episodes", "write_observed_episodes",
           "observed_episodes_from_json", "observed_episodes_of", "split_by_state"]

#: The ``format`` tag of an observed-episodes file.
OBSERVED_EPISODES_FORMAT = "famsec-observed-episodes"
#: The version this module reads and writes.
OBSERVED_EPISODES_VERSION = 1


def _ro(values: Any, dtype: Any) -> np.ndarray:
    arr = np.array(values, dtype=dtype)
    arr.setflags(write=False)
    return arr


def _ints(values: Any) -> np.ndarray:
    return _ro(values, np.int64).reshape(-1)


def _bits(values: Any) -> np.ndarray:
    raw = np.asarray(values)
    if raw.size and not np.isin(raw, (0, 1)).all():
        raise EvidenceError("'bits' holds a value other than 0 and 1")
    arr = _ro(raw, np.uint8)
    return arr.reshape(0, 0) if arr.size == 0 and arr.ndim < 2 else arr


_arr_eq = attrs.cmp_using(eq=np.array_equal)


def _mapping(value: Mapping[str, Any] | None) -> FrozenMapping:
    return value if isinstance(value, FrozenMapping) else FrozenMapping(dict(value or {}))


@attrs.frozen
class ObservedEpisode:
    """One episode as the agent observed it (see the module docstring).

    ``controlled`` has ``len(actions) + 1`` entries; ``bits`` is a ``uint8`` array of
    shape ``(len(actions) - ended, n_sensors)``.
    """

    actions: np.ndarray = attrs.field(converter=_ints, eq=_arr_eq)
    controlled: np.ndarray = attrs.field(converter=_ints, eq=_arr_eq)
    bits: np.ndarray = attrs.field(converter=_bits, eq=_arr_eq)
    ended: bool = False

    def __attrs_post_init__(self) -> None:
        t = self.actions.size
        if self.controlled.size != t + 1:
            raise EvidenceError(f"'controlled' has {self.controlled.size} entries for {t} "
                                f"actions; expected {t + 1} (the start, then one per step)")
        if self.ended and t == 0:
            raise EvidenceError("'ended' is true but the episode has no step")
        want = t - int(self.ended)
        if self.bits.ndim != 2 or self.bits.shape[0] != want:
            raise EvidenceError(f"'bits' has {self.bits.shape[0] if self.bits.ndim else 0} "
                                f"entries; expected {want} (one per step that did not end "
                                "the episode)")

    @property
    def steps(self) -> int:
        return int(self.actions.size)

    @property
    def n_observations(self) -> int:
        """Steps that gave sensor bits."""
        return int(self.bits.shape[0])


@attrs.frozen
class ObservedEpisodes:
    """Observed episodes and where they came from (``source``, quoted by reports and
    errors; ``task`` optionally names the task they were observed on)."""

    episodes: tuple[ObservedEpisode, ...] = attrs.field(converter=item_tuple)
    source: str = "given"
    task: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_mapping)

    def __attrs_post_init__(self) -> None:
        if not self.episodes:
            raise EvidenceError(f"{self.source}: no episodes; at least one is needed")
        widths = {e.bits.shape[1] for e in self.episodes if e.n_observations}
        if len(widths) > 1:
            first = next(i for i, e in enumerate(self.episodes)
                         if e.n_observations and e.bits.shape[1] != self._width())
            raise EvidenceError(f"{self.source}: episode {first}: 'bits' has "
                                f"{self.episodes[first].bits.shape[1]} sensors per step; "
                                f"episode 0's have {self._width()} (one count for all)")

    def _width(self) -> int:
        return next((e.bits.shape[1] for e in self.episodes if e.n_observations), 0)

    def __len__(self) -> int:
        return len(self.episodes)

    @property
    def n_sensors(self) -> int | None:
        """Bits per observation (None when no episode has an observation)."""
        return next((int(e.bits.shape[1]) for e in self.episodes if e.n_observations), None)

    @property
    def n_observations(self) -> int:
        """Steps with sensor bits, over every episode."""
        return sum(e.n_observations for e in self.episodes)

    def check_against(self, layout: FactoredLayout, sensors: SensorObservationModel) -> None:
        """EvidenceError (one line) for the first observation the model cannot produce.

        Refused: an action outside ``0 .. n_actions - 1``; a controlled index outside the
        layout; a controlled move ``u -> u'`` outside the support of ``K_a(u, .)``; a start
        or a step that did not end the episode at a ``u'`` where every hidden node is
        terminal; bits that are not one per sensor of ``sensors``.
        """
        n_a, n_c = layout.n_actions, layout.n_controlled
        if sensors.n_nodes != layout.n_uncontrolled:
            raise EvidenceError(f"{self.source}: the sensor field covers {sensors.n_nodes} "
                                f"nodes; the task's hidden part has {layout.n_uncontrolled}")
        support = _support(layout)
        ends: np.ndarray = np.asarray(layout.terminal.all(axis=1), dtype=bool)
        for i, ep in enumerate(self.episodes):
            where = f"{self.source}: episode {i}"
            bad = np.flatnonzero((ep.controlled < 0) | (ep.controlled >= n_c))
            if bad.size:
                raise EvidenceError(f"{where}, step {int(bad[0])}: 'controlled' "
                                    f"{int(ep.controlled[bad[0]])} is outside the task's "
                                    f"controlled indices 0 .. {n_c - 1}")
            bad = np.flatnonzero((ep.actions < 0) | (ep.actions >= n_a))
            if bad.size:
                raise EvidenceError(f"{where}, step {int(bad[0])}: 'actions' "
                                    f"{int(ep.actions[bad[0]])} is outside the task's "
                                    f"actions 0 .. {n_a - 1}")
            if ends[ep.controlled[0]]:
                raise EvidenceError(f"{where}, step 0: 'controlled' {int(ep.controlled[0])} "
                                    "ends the episode whatever the hidden part is; an "
                                    "episode cannot start there")
            u, a, u2 = ep.controlled[:-1], ep.actions, ep.controlled[1:]
            ok = support[u * n_a + a, u2] if ep.steps else np.zeros(0, bool)
            if not ok.all():
                t = int(np.flatnonzero(~ok)[0])
                raise EvidenceError(f"{where}, step {t + 1}: 'controlled' {int(u2[t])} after "
                                    f"{int(u[t])} under action {int(a[t])} is a move the "
                                    "task's model cannot make")
            going_on = u2[:ep.n_observations]
            if going_on.size and ends[going_on].any():
                t = int(np.flatnonzero(ends[going_on])[0])
                raise EvidenceError(f"{where}, step {t + 1}: 'controlled' {int(going_on[t])} "
                                    "ends the episode whatever the hidden part is, but the "
                                    "step gave an observation (or the episode went on)")
            if ep.n_observations and ep.bits.shape[1] != sensors.n_sensors:
                raise EvidenceError(f"{where}, step 1: 'bits' has {ep.bits.shape[1]} sensors; "
                                    f"the task's field has {sensors.n_sensors}")

    def to_json(self) -> dict[str, Any]:
        """The file's JSON object (bits as strings of 0/1 characters)."""
        out: dict[str, Any] = {"format": OBSERVED_EPISODES_FORMAT,
                               "version": OBSERVED_EPISODES_VERSION}
        if self.task:
            out["task"] = to_jsonable(dict(self.task))
        out["source"] = self.source
        out["episodes"] = [
            {"actions": e.actions.tolist(), "controlled": e.controlled.tolist(),
             "ended": bool(e.ended),
             "bits": ["".join("1" if b else "0" for b in row) for row in e.bits.tolist()]}
            for e in self.episodes]
        return out


def _support(layout: FactoredLayout) -> np.ndarray:
    """``support[u * n_actions + a, u']``: whether ``K_a(u, u') > 0``."""
    ptr, nxt, prob = layout.controlled_ptr, layout.controlled_next, layout.controlled_prob
    rows = np.repeat(np.arange(ptr.size - 1), np.diff(ptr))
    out = np.zeros((ptr.size - 1, layout.n_controlled), dtype=bool)
    keep = prob > 0
    out[rows[keep], nxt[keep]] = True
    return out


# --------------------------------------------------------------------------- reading


def _int_list(value: Any, where: str, key: str) -> list[int]:
    if not isinstance(value, list):
        raise EvidenceError(f"{where}: {key!r} = {_short(value)}; expected a list of integers")
    for t, v in enumerate(value):
        if isinstance(v, bool) or not isinstance(v, int):
            raise EvidenceError(f"{where}, step {t}: {key!r} holds {v!r}; expected an "
                                "integer index")
    return value


def _bit_rows(value: Any, where: str) -> list[list[int]]:
    if not isinstance(value, list):
        raise EvidenceError(f"{where}: 'bits' = {_short(value)}; expected a list with one "
                            "entry per observed step")
    rows = []
    for t, row in enumerate(value):
        at = f"{where}, step {t + 1}: 'bits'"
        if isinstance(row, str):
            if row.strip("01"):
                raise EvidenceError(f"{at} {row!r} holds a character other than 0 and 1")
            rows.append([int(c) for c in row])
        elif isinstance(row, list) and all(not isinstance(b, bool) and b in (0, 1)
                                           for b in row):
            rows.append([int(b) for b in row])
        else:
            raise EvidenceError(f"{at} {_short(row)} is not 0/1 bits; expected a string "
                                "such as \"010\" or a list such as [0, 1, 0]")
        if rows and len(rows[-1]) != len(rows[0]):
            raise EvidenceError(f"{at} has {len(rows[-1])} sensors; step 1's has "
                                f"{len(rows[0])} (one per sensor at every step)")
    return rows


def _short(value: Any) -> str:
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def observed_episodes_from_json(data: Any, source: str = "observed episodes"
                                ) -> ObservedEpisodes:
    """Observed episodes from the file's JSON object (checked whole; errors name
    ``source``, the episode, the step and the field)."""
    if not isinstance(data, dict):
        raise EvidenceError(f"{source}: the file holds {type(data).__name__}; expected a JSON "
                            f"object with \"format\": \"{OBSERVED_EPISODES_FORMAT}\"")
    if data.get("format") != OBSERVED_EPISODES_FORMAT:
        raise EvidenceError(f"{source}: 'format' is {data.get('format')!r}; expected "
                            f"{OBSERVED_EPISODES_FORMAT!r}")
    if data.get("version") != OBSERVED_EPISODES_VERSION:
        raise EvidenceError(f"{source}: 'version' is {data.get('version')!r}; this famsec "
                            f"reads version {OBSERVED_EPISODES_VERSION}")
    task = data.get("task", {})
    if not isinstance(task, dict):
        raise EvidenceError(f"{source}: 'task' = {_short(task)}; expected an object such as "
                            '{"name": "vip-escort-sensors", "params": {}}')
    label = data.get("source", source)
    if not isinstance(label, str):
        raise EvidenceError(f"{source}: 'source' = {_short(label)}; expected a string")
    episodes = data.get("episodes")
    if not isinstance(episodes, list) or not episodes:
        raise EvidenceError(f"{source}: 'episodes' = {_short(episodes)}; expected a non-empty "
                            "list of episodes")
    out = []
    width: int | None = None
    for i, ep in enumerate(episodes):
        where = f"{source}: episode {i}"
        if not isinstance(ep, dict):
            raise EvidenceError(f"{where} is {_short(ep)}; expected an object with 'actions', "
                                "'controlled', 'ended' and 'bits'")
        missing = [k for k in ("actions", "controlled", "ended", "bits") if k not in ep]
        if missing:
            raise EvidenceError(f"{where}: missing {', '.join(map(repr, missing))}")
        if not isinstance(ep["ended"], bool):
            raise EvidenceError(f"{where}: 'ended' = {_short(ep['ended'])}; expected true or "
                                "false")
        actions = _int_list(ep["actions"], where, "actions")
        controlled = _int_list(ep["controlled"], where, "controlled")
        rows = _bit_rows(ep["bits"], where)
        if rows:
            if width is not None and len(rows[0]) != width:
                raise EvidenceError(f"{where}, step 1: 'bits' has {len(rows[0])} sensors; "
                                    f"earlier episodes have {width}")
            width = len(rows[0])
        try:
            out.append(ObservedEpisode(actions, controlled,
                                       np.array(rows, dtype=np.uint8).reshape(len(rows), -1)
                                       if rows else np.zeros((0, width or 0), np.uint8),
                                       ep["ended"]))
        except EvidenceError as exc:
            raise EvidenceError(f"{where}: {exc}") from None
    return ObservedEpisodes(out, source=label, task=task)


def read_observed_episodes(path: str | os.PathLike[str]) -> ObservedEpisodes:
    """Read and check an observed-episodes file (see the module docstring)."""
    p = Path(path)
    if not p.exists():
        raise FamsecError(f"observed-episodes file {str(p)!r} does not exist")
    if p.is_dir():
        raise FamsecError(f"observed episodes {str(p)!r} is a folder; expected a JSON file")
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except UnicodeDecodeError:
        raise EvidenceError(f"observed-episodes file {str(p)!r} is not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise EvidenceError(f"observed-episodes file {str(p)!r}: not valid JSON ({exc.msg} at "
                            f"line {exc.lineno})") from None
    episodes = observed_episodes_from_json(data, f"observed-episodes file {str(p)!r}")
    if episodes.source == f"observed-episodes file {str(p)!r}":
        return episodes
    return attrs.evolve(episodes, source=f"{episodes.source} (file {str(p)!r})")


def write_observed_episodes(path: str | os.PathLike[str], episodes: ObservedEpisodes) -> Path:
    """Write ``episodes`` as an observed-episodes file (atomically)."""
    target = Path(path)
    if target.is_dir():
        raise FamsecError(f"cannot write observed episodes to {str(target)!r}: it is a folder")
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise FamsecError(f"cannot write observed episodes to {str(target)!r}: folder "
                          f"{str(parent)!r} does not exist")
    return atomic_write_text(target, json.dumps(episodes.to_json()) + "\n")


# --------------------------------------------------------------------------- conversion

#: ``split(observation, state) -> (controlled index, bits or None)``: how a task's
#: recorded observation (and the recorded state it was made in) reads as this format.
#: After a step that ended the episode the observation is None; the split still gives
#: the controlled index (from the state).
Split = Callable[[Hashable, Hashable], tuple[int, Sequence[int] | None]]


def split_by_state(mdp: TabularMDP) -> Split:
    """The split of observations ``(anything, bits)`` (the escort's ``(u, bits)``) that
    takes the controlled index from the recorded state through the tabular export:
    ``encode(state) // n_uncontrolled``; the bits are the observation's second item."""
    if mdp.factored is None:
        raise EvidenceError("the task's tabular export has no factored layout, so its "
                            "observed part is not defined")
    n_u = mdp.factored.n_uncontrolled

    def split(observation: Hashable, state: Hashable) -> tuple[int, Sequence[int] | None]:
        if observation is None:
            return int(mdp.encode(state)) // n_u, None
        if not isinstance(observation, tuple) or len(observation) != 2:
            raise EvidenceError(f"observation {_short(observation)} is not a pair "
                                "(observed part, bits)")
        bits = observation[1]
        return int(mdp.encode(state)) // n_u, None if bits is None else list(bits)

    return split


def observed_episodes_of(run: Any, split: Split, *, source: str | None = None,
                         task: Mapping[str, Any] | None = None) -> ObservedEpisodes:
    """The observed episodes of a recorded run (a :class:`~famsec_core.RewardDistribution`
    or an :class:`~famsec_core.EpisodeTable` with ``states``, ``actions`` and
    ``observations`` columns), in episode order.

    ``split`` reads each recorded observation with the state it was made in (see
    :func:`split_by_state`). The initial observation gives the start's controlled index
    (its bits, if any, are ignored); after each step, an observation of None marks a
    step that ended the episode (it must be the last; ``split(None, state)`` gives its
    controlled index).
    """
    table = getattr(run, "table", run)
    if table is None or not getattr(table, "n", 0):
        raise EvidenceError("the run holds no episodes")
    for col in ("states", "observations"):
        if col not in table.per_state:
            raise EvidenceError(f"the run has no recorded {col!r}; record the run (with "
                                "record=True) on a task that observes")
    if "actions" not in table.per_step:
        raise EvidenceError("the run has no recorded 'actions'; record it with record=True")
    out = []
    for i in range(table.n):
        states = table.values("states", i)
        obs = table.values("observations", i)
        actions = [int(a) for a in table.values("actions", i)]
        controlled, rows = [], []
        ended = False
        for t, (o, s) in enumerate(zip(obs, states, strict=True)):
            if o is None:
                if t != len(obs) - 1 or t == 0:
                    raise EvidenceError(f"episode {i}, step {t}: no observation, which only "
                                        "a last step that ended the episode may have")
                ended = True
            try:
                u, bits = split(o, s)
            except (EvidenceError, TypeError, ValueError, KeyError) as exc:
                raise EvidenceError(f"episode {i}, step {t}: {exc}") from None
            controlled.append(int(u))
            if t > 0 and not ended:
                if bits is None:
                    raise EvidenceError(f"episode {i}, step {t}: the observation has no bits")
                rows.append([int(b) for b in bits])
        width = len(rows[0]) if rows else 0
        try:
            out.append(ObservedEpisode(actions, controlled,
                                       np.array(rows, np.uint8).reshape(len(rows), width),
                                       ended))
        except (EvidenceError, ValueError) as exc:
            raise EvidenceError(f"episode {i}: {exc}") from None
    return ObservedEpisodes(out, source=source or f"recorded: {len(out)} episodes",
                            task=task or {})
