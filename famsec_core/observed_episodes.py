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

:func:`read_observed_episodes` checks the whole file before anything uses it; the first bad
value is an :class:`~famsec_core.input_errors.InputEvidenceError` naming the file and the
key path of the value (``episodes[3].bits[12]``: episode 3's thirteenth bits entry, made
after step 13; indices from 0) and what is allowed.
:meth:`ObservedEpisodes.check_against` refuses observations a task's model cannot
produce, the same way when the episodes came from a file (``path``); episodes built in
Python are refused with an :class:`~famsec_core.errors.EvidenceError` naming ``source``
and the same key path. :func:`observed_episodes_of` converts the recorded episodes of a
run (their ``observations`` column) into this form.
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
from .input_errors import InputEvidenceError
from .input_json import json_kind, load_json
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
        raise EvidenceError("bits: a value other than 0 and 1; expected 0/1 bits")
    arr = _ro(raw, np.uint8)
    return arr.reshape(0, 0) if arr.size == 0 and arr.ndim < 2 else arr


_arr_eq = attrs.cmp_using(eq=np.array_equal)


def _mapping(value: Mapping[str, Any] | None) -> FrozenMapping:
    return value if isinstance(value, FrozenMapping) else FrozenMapping(dict(value or {}))


#: What the bits of different episodes must share.
_ONE_WIDTH = "one bit per sensor, the same count in every episode"


def _refusal(path: str | os.PathLike[str] | None, source: str, field: str | None,
             problem: str, expected: str | None = None) -> EvidenceError:
    """The error for a bad value of observed episodes: an
    :class:`~famsec_core.input_errors.InputEvidenceError` naming the file when ``path``
    is given, else an EvidenceError ``SOURCE: FIELD: PROBLEM; expected ...``."""
    if path is not None:
        return InputEvidenceError(path, problem, field=field, expected=expected)
    text = f"{source}: {field}: {problem}" if field else f"{source}: {problem}"
    return EvidenceError(f"{text}; expected {expected}" if expected else text)


def _shape_problem(steps: int, n_controlled: int, n_bits: int, ended: bool
                   ) -> tuple[str, str, str] | None:
    """(field, problem, expected) for counts that do not fit together, else None."""
    if n_controlled != steps + 1:
        return ("controlled", f"{n_controlled} entries for {steps} actions",
                f"{steps + 1} (the start, then one per step)")
    if ended and steps == 0:
        return ("ended", "true but the episode has no step", "false for an episode of no step")
    want = steps - int(ended)
    if n_bits != want:
        return ("bits", f"{n_bits} entries for {steps} actions with 'ended' "
                f"{'true' if ended else 'false'}",
                f"{want} (one per step that did not end the episode)")
    return None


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
        if self.bits.ndim != 2:
            raise EvidenceError(f"bits: an array of {self.bits.ndim} dimension(s); expected "
                                "one row of 0/1 bits per observed step")
        bad = _shape_problem(self.steps, self.controlled.size, self.bits.shape[0], self.ended)
        if bad is not None:
            raise EvidenceError(f"{bad[0]}: {bad[1]}; expected {bad[2]}")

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
    errors; ``task`` optionally names the task they were observed on; ``path`` is the
    file they were read from, None for episodes built in Python: refusals then name the
    file as :class:`~famsec_core.input_errors.InputEvidenceError`)."""

    episodes: tuple[ObservedEpisode, ...] = attrs.field(converter=item_tuple)
    source: str = "given"
    task: Mapping[str, Any] = attrs.field(factory=FrozenMapping, converter=_mapping)
    path: str | None = None

    def __attrs_post_init__(self) -> None:
        if not self.episodes:
            raise self.error("episodes", "no episodes", "at least one")
        first = next((i for i, e in enumerate(self.episodes) if e.n_observations), 0)
        width = self._width()
        for i, e in enumerate(self.episodes):
            if e.n_observations and e.bits.shape[1] != width:
                raise self.error(f"episodes[{i}].bits[0]", f"{e.bits.shape[1]} sensors; "
                                 f"episodes[{first}].bits[0] has {width}", _ONE_WIDTH)

    def error(self, field: str | None, problem: str, expected: str | None = None
              ) -> EvidenceError:
        """The error for the value at key path ``field`` (see :func:`_refusal`)."""
        return _refusal(self.path, self.source, field, problem, expected)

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
        """Refuse (one line) the first observation the model cannot produce.

        Refused: an action outside ``0 .. n_actions - 1``; a controlled index outside the
        layout; a controlled move ``u -> u'`` outside the support of ``K_a(u, .)``; a start
        or a step that did not end the episode at a ``u'`` where every hidden node is
        terminal; bits that are not one per sensor of ``sensors``. The error is an
        InputEvidenceError naming the file and the key path when the episodes came from
        a file, else an EvidenceError (:meth:`error`).
        """
        n_a, n_c = layout.n_actions, layout.n_controlled
        if sensors.n_nodes != layout.n_uncontrolled:
            raise EvidenceError(f"{self.source}: the sensor field covers {sensors.n_nodes} "
                                f"nodes; the task's hidden part has {layout.n_uncontrolled}")
        support = _support(layout)
        ends: np.ndarray = np.asarray(layout.terminal.all(axis=1), dtype=bool)
        for i, ep in enumerate(self.episodes):
            at = f"episodes[{i}]"
            bad = np.flatnonzero((ep.controlled < 0) | (ep.controlled >= n_c))
            if bad.size:
                raise self.error(f"{at}.controlled[{int(bad[0])}]",
                                 f"{int(ep.controlled[bad[0]])} is not a controlled index "
                                 "of the task", f"an index in 0 .. {n_c - 1}")
            bad = np.flatnonzero((ep.actions < 0) | (ep.actions >= n_a))
            if bad.size:
                raise self.error(f"{at}.actions[{int(bad[0])}]",
                                 f"{int(ep.actions[bad[0]])} is not an action of the task",
                                 f"an action index in 0 .. {n_a - 1}")
            if ends[ep.controlled[0]]:
                raise self.error(f"{at}.controlled[0]",
                                 f"{int(ep.controlled[0])} ends the episode whatever the "
                                 "hidden part is", "a start where the episode can go on")
            u, a, u2 = ep.controlled[:-1], ep.actions, ep.controlled[1:]
            ok = support[u * n_a + a, u2] if ep.steps else np.zeros(0, bool)
            if not ok.all():
                t = int(np.flatnonzero(~ok)[0])
                nxt = np.flatnonzero(support[u[t] * n_a + a[t]])
                raise self.error(f"{at}.controlled[{t + 1}]",
                                 f"{int(u2[t])} cannot follow {int(u[t])} under action "
                                 f"{int(a[t])} (the task's model gives that move "
                                 "probability 0)", "one of " + ", ".join(map(str, nxt)))
            going_on = u2[:ep.n_observations]
            if going_on.size and ends[going_on].any():
                t = int(np.flatnonzero(ends[going_on])[0])
                raise self.error(f"{at}.controlled[{t + 1}]",
                                 f"{int(going_on[t])} ends the episode whatever the hidden "
                                 "part is, but the step gave an observation (or the "
                                 "episode went on)",
                                 "the last entry of an episode with 'ended' true")
            if ep.n_observations and ep.bits.shape[1] != sensors.n_sensors:
                raise self.error(f"{at}.bits[0]", f"{ep.bits.shape[1]} sensors",
                                 f"{sensors.n_sensors}, one bit per sensor of the task's "
                                 "field")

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

#: The largest index the file may hold (indices are stored as int64).
_MAX_INDEX = 2**63 - 1


class _Check:
    """Raises the refusals of one document (``path``: its file, or None)."""

    def __init__(self, path: str | None, source: str) -> None:
        self.path, self.source = path, source

    def fail(self, field: str | None, problem: str, expected: str | None = None
             ) -> EvidenceError:
        return _refusal(self.path, self.source, field, problem, expected)

    def int_list(self, value: Any, field: str) -> list[int]:
        if not isinstance(value, list):
            raise self.fail(field, f"got {json_kind(value)} {_short(value)}",
                            "an array of integer indices")
        for t, v in enumerate(value):
            if isinstance(v, bool) or not isinstance(v, int) or not 0 <= v <= _MAX_INDEX:
                raise self.fail(f"{field}[{t}]", f"got {json_kind(v)} {_short(v)}",
                                "an integer index >= 0")
        return value

    def bit_rows(self, value: Any, field: str) -> list[list[int]]:
        if not isinstance(value, list):
            raise self.fail(field, f"got {json_kind(value)} {_short(value)}",
                            "an array with one entry per step that did not end the episode")
        rows = []
        for t, row in enumerate(value):
            at = f"{field}[{t}]"
            if isinstance(row, str) and not row.strip("01"):
                rows.append([int(c) for c in row])
            elif isinstance(row, list) and all(not isinstance(b, bool) and isinstance(b, int)
                                               and b in (0, 1) for b in row):
                rows.append([int(b) for b in row])
            else:
                raise self.fail(at, f"{_short(row)} is not 0/1 bits",
                                'a string of 0 and 1 such as "010" or an array such as '
                                "[0, 1, 0]")
            if len(rows[-1]) != len(rows[0]):
                raise self.fail(at, f"{len(rows[-1])} sensors; {field}[0] has "
                                f"{len(rows[0])}", "one bit per sensor at every step")
        return rows


def _short(value: Any) -> str:
    """``value`` as the file spells it (JSON; repr for what JSON cannot say), cut to 60."""
    try:
        text = json.dumps(value)
    except (TypeError, ValueError):
        text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def observed_episodes_from_json(data: Any, source: str = "observed episodes",
                                path: str | os.PathLike[str] | None = None
                                ) -> ObservedEpisodes:
    """Observed episodes from the file's JSON object, checked whole.

    ``path`` is the file it was read from: errors are then InputEvidenceErrors naming it
    and the key path of the bad value (``episodes[3].bits[12]``), and the episodes keep
    it for :meth:`ObservedEpisodes.check_against`; without a path errors are
    EvidenceErrors naming ``source`` and the key path.
    """
    c = _Check(None if path is None else os.fspath(path), source)
    if not isinstance(data, dict):
        raise c.fail(None, f"the document is {json_kind(data)}",
                     f'a JSON object with "format": "{OBSERVED_EPISODES_FORMAT}"')
    if data.get("format") != OBSERVED_EPISODES_FORMAT:
        raise c.fail("format", "missing" if "format" not in data else
                     f"{_short(data['format'])} is not this format's tag",
                     f'"{OBSERVED_EPISODES_FORMAT}"')
    version = data.get("version")
    if isinstance(version, bool) or version != OBSERVED_EPISODES_VERSION:
        raise c.fail("version", "missing" if "version" not in data else
                     f"{_short(version)} is not a version this famsec reads",
                     f"{OBSERVED_EPISODES_VERSION}")
    task = data.get("task", {})
    if not isinstance(task, dict):
        raise c.fail("task", f"got {json_kind(task)} {_short(task)}",
                     'an object such as {"name": "vip-escort-sensors", "params": {}}')
    label = data.get("source", source)
    if not isinstance(label, str):
        raise c.fail("source", f"got {json_kind(label)} {_short(label)}", "a string")
    episodes = data.get("episodes")
    if not isinstance(episodes, list) or not episodes:
        raise c.fail("episodes", "missing" if "episodes" not in data else
                     f"got {json_kind(episodes)} {_short(episodes)}",
                     "a non-empty array of episodes")
    out = []
    width: tuple[int, str] | None = None  # (sensors per step, where first seen)
    for i, ep in enumerate(episodes):
        at = f"episodes[{i}]"
        if not isinstance(ep, dict):
            raise c.fail(at, f"got {json_kind(ep)} {_short(ep)}",
                         "an object with 'actions', 'controlled', 'ended' and 'bits'")
        missing = [k for k in ("actions", "controlled", "ended", "bits") if k not in ep]
        if missing:
            raise c.fail(f"{at}.{missing[0]}", "missing",
                         "'actions', 'controlled', 'ended' and 'bits' in every episode")
        if not isinstance(ep["ended"], bool):
            raise c.fail(f"{at}.ended", f"got {json_kind(ep['ended'])} "
                         f"{_short(ep['ended'])}", "true or false")
        actions = c.int_list(ep["actions"], f"{at}.actions")
        controlled = c.int_list(ep["controlled"], f"{at}.controlled")
        rows = c.bit_rows(ep["bits"], f"{at}.bits")
        bad = _shape_problem(len(actions), len(controlled), len(rows), ep["ended"])
        if bad is not None:
            raise c.fail(f"{at}.{bad[0]}", bad[1], bad[2])
        if rows:
            if width is not None and len(rows[0]) != width[0]:
                raise c.fail(f"{at}.bits[0]", f"{len(rows[0])} sensors; {width[1]} has "
                             f"{width[0]}", _ONE_WIDTH)
            width = width or (len(rows[0]), f"{at}.bits[0]")
        out.append(ObservedEpisode(actions, controlled,
                                   np.array(rows, dtype=np.uint8).reshape(len(rows), -1)
                                   if rows else np.zeros((0, width[0] if width else 0),
                                                         np.uint8),
                                   ep["ended"]))
    return ObservedEpisodes(out, source=label, task=task, path=c.path)


def read_observed_episodes(path: str | os.PathLike[str]) -> ObservedEpisodes:
    """Read and check an observed-episodes file (see the module docstring); a bad value
    is an :class:`~famsec_core.input_errors.InputEvidenceError` naming the file and its
    key path, and the episodes keep ``path`` so that the task's check names it too."""
    p = Path(path)
    if not p.exists():
        raise FamsecError(f"observed-episodes file {str(p)!r} does not exist")
    if p.is_dir():
        raise FamsecError(f"observed episodes {str(p)!r} is a folder; expected a JSON file")
    raw = p.read_bytes()
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputEvidenceError(p, f"not UTF-8 text (byte {exc.start} is "
                                 f"{raw[exc.start:exc.start + 1]!r})",
                                 expected="a JSON object") from None
    data = load_json(text, p, f'a JSON object with "format": "{OBSERVED_EPISODES_FORMAT}"',
                     error=InputEvidenceError)
    default = f"observed-episodes file {str(p)!r}"
    episodes = observed_episodes_from_json(data, default, path=p)
    if episodes.source == default:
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
        where = f"{source or 'the run'}: episodes[{i}]"
        ragged = next((t for t, r in enumerate(rows) if len(r) != width), None)
        if ragged is not None:
            raise EvidenceError(f"{where}.bits[{ragged}]: {len(rows[ragged])} sensors; "
                                f"bits[0] has {width}; expected one bit per sensor at "
                                "every step")
        bad = [b for b in np.ravel(rows) if b not in (0, 1)] if rows else []
        if bad:
            raise EvidenceError(f"{where}.bits: the bit {bad[0]}; expected 0/1 bits")
        shape = _shape_problem(len(actions), len(controlled), len(rows), ended)
        if shape is not None:
            raise EvidenceError(f"{where}.{shape[0]}: {shape[1]}; expected {shape[2]}")
        out.append(ObservedEpisode(actions, controlled,
                                   np.array(rows, np.uint8).reshape(len(rows), width), ended))
    return ObservedEpisodes(out, source=source or f"recorded: {len(out)} episodes",
                            task=task or {})
