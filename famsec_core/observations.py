"""Observed transitions for x_M: the JSON Lines file format, checks and field simulation.

The file holds one JSON object per line, one per observed transition::

    {"state": [1, 4], "action": 0, "next_state": [2, 5]}

``state`` and ``next_state`` are the task's states (a number, a string, or a JSON array
for a tuple state such as the VIP escort's ``[u, p]``: UGV node and pursuer node),
``action`` an integer action index. Blank lines are skipped; other keys (a time stamp,
say) are allowed and ignored.

:class:`Observations` is a window of transitions with a description of where it came
from, which reports quote. :func:`simulate_observations` *simulates* a field instead: the
agent acts with its policy (planned on its model) in a world whose parameters differ from
the model's, and the transitions it sees are the window; simulated observations stand in
for field data, they are not field data. :func:`transitions_of` turns the recorded
episodes of a run into a window.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Hashable, Iterable, Sequence
from pathlib import Path
from typing import Any

import attrs
import numpy as np

from .atomic_files import atomic_write_text
from .components import Solver, Task
from .converters import item_tuple
from .episode_runner import run_episode
from .errors import EvidenceError, FamsecError, ParameterError
from .evidence import Transition
from .input_errors import InputEvidenceError
from .input_json import json_kind, load_json
from .integers import check_integer
from .tabular_model import TabularTransitionModel
from .values import RewardDistribution, to_jsonable

__all__ = [
    "OBSERVATION_STREAM",
    "Observations",
    "read_observations",
    "write_observations",
    "check_observations",
    "writable_path",
    "simulate_observations",
    "transitions_of",
]

#: Second entropy word of the field simulation's seed sequence,
#: ``SeedSequence((seed, OBSERVATION_STREAM))``, so its episodes never share a random
#: stream with the candidate's run (``SeedSequence(seed).spawn(n)``).
OBSERVATION_STREAM = 0x6F6273  # "obs"


def _transitions(value: Iterable[Any]) -> tuple[Transition, ...]:
    out = tuple(value)
    for i, t in enumerate(out):
        if not isinstance(t, Transition):
            raise EvidenceError(f"observation {i + 1} is {type(t).__name__} {t!r}; expected "
                                "a famsec Transition(state, action, next_state)")
    return out


@attrs.frozen
class Observations:
    """A window of observed transitions and where it came from.

    ``locations`` (optional, one per transition) names each transition in error
    messages, e.g. ``field.jsonl:12``. A window read from a file also keeps the file
    (``path``) and each transition's line (``lines``), so that a transition the task
    does not have is refused as an
    :class:`~famsec_core.input_errors.InputEvidenceError` naming them.
    """

    transitions: tuple[Transition, ...] = attrs.field(converter=_transitions)
    source: str = "given"
    locations: tuple[str, ...] = attrs.field(default=(), converter=item_tuple)
    path: str | None = None
    lines: tuple[int, ...] = attrs.field(default=(), converter=item_tuple)

    def __attrs_post_init__(self) -> None:
        if self.locations and len(self.locations) != len(self.transitions):
            raise ValueError("Observations needs one location per transition (or none)")
        if self.lines and len(self.lines) != len(self.transitions):
            raise ValueError("Observations needs one line per transition (or none)")

    def __len__(self) -> int:
        return len(self.transitions)

    def location(self, i: int) -> str:
        """How an error message names transition ``i`` (0-based)."""
        return self.locations[i] if self.locations else f"observation {i + 1}"


# --------------------------------------------------------------------------- the file


_EXAMPLE = '{"state": [1, 4], "action": 0, "next_state": [2, 5]}'
_STATE = "a state: an integer, a string, or an array of them such as [1, 4]"


def _state_item(value: Any, path: Path, line: int, key: str) -> Hashable:
    if isinstance(value, float):
        if math.isfinite(value) and value.is_integer():
            return int(value)
        raise InputEvidenceError(path, f"{value!r} is not an integer", line=line, field=key,
                                 expected=_STATE)
    if isinstance(value, bool) or not isinstance(value, (int, str)):
        raise InputEvidenceError(path, f"{json.dumps(value)[:40]} is {json_kind(value)}",
                                 line=line, field=key, expected=_STATE)
    return value


def _state(value: Any, path: Path, line: int, key: str) -> Hashable:
    if isinstance(value, list):
        if not value:
            raise InputEvidenceError(path, "an empty array", line=line, field=key,
                                     expected=_STATE)
        return tuple(_state_item(v, path, line, f"{key}[{i}]") for i, v in enumerate(value))
    return _state_item(value, path, line, key)


def _action(value: Any, path: Path, line: int) -> int:
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        value = int(value)
    if isinstance(value, bool) or not isinstance(value, int):
        raise InputEvidenceError(path, f"{json.dumps(value)[:40]} is {json_kind(value)}",
                                 line=line, field="action",
                                 expected="an integer action index")
    return value


def read_observations(path: str | os.PathLike[str]) -> Observations:
    """Read a JSON Lines file of transitions (see the module docstring for the format).

    The whole file is checked before it is returned; the first problem is an
    :class:`~famsec_core.input_errors.InputEvidenceError` naming the file, the line and
    the field: a missing file, a line that is not one JSON object, a key given twice, a
    missing key, a state that is not an integer, a string or an array of them, an
    action that is not an integer, an empty file.
    """
    p = Path(path)
    if not p.exists():
        raise FamsecError(f"observations file {str(p)!r} does not exist")
    if p.is_dir():
        raise FamsecError(f"observations {str(p)!r} is a folder; expected a JSON Lines file "
                          "of transitions")
    try:
        text = p.read_text(encoding="utf-8-sig")
    except UnicodeDecodeError as exc:
        raise InputEvidenceError(p, f"not UTF-8 text (byte {exc.start})",
                                 expected="JSON Lines") from None
    out: list[Transition] = []
    where_list: list[str] = []
    line_list: list[int] = []
    for lineno, line in enumerate(text.splitlines(), start=1):
        if not line.strip():
            continue
        obj = load_json(line, p, f"one JSON object per line, e.g. {_EXAMPLE}",
                        error=InputEvidenceError, line=lineno)
        if not isinstance(obj, dict):
            raise InputEvidenceError(p, f"{line.strip()[:40]!r} is {json_kind(obj)}, not a JSON "
                                     "object",
                                     line=lineno, expected=f"one per line, e.g. {_EXAMPLE}")
        missing = [k for k in ("state", "action", "next_state") if k not in obj]
        if missing:
            raise InputEvidenceError(p, "missing", line=lineno, field=missing[0],
                                     expected="'state', 'action' and 'next_state' on each "
                                              f"line, e.g. {_EXAMPLE}")
        out.append(Transition(_state(obj["state"], p, lineno, "state"),
                              _action(obj["action"], p, lineno),
                              _state(obj["next_state"], p, lineno, "next_state")))
        where_list.append(f"{p}:{lineno}")
        line_list.append(lineno)
    if not out:
        raise InputEvidenceError(p, "holds no transitions",
                                 expected=f"one JSON object per line, e.g. {_EXAMPLE}")
    return Observations(out, source=f"file {str(p)!r}", locations=where_list, path=str(p),
                        lines=line_list)


def _json_state(state: Hashable) -> Any:
    return list(to_jsonable(state)) if isinstance(state, tuple) else to_jsonable(state)


def write_observations(path: str | os.PathLike[str],
                       observations: Observations | Sequence[Transition]) -> Path:
    """Write transitions as JSON Lines (atomically: the file is whole or unchanged)."""
    items = observations.transitions if isinstance(observations, Observations) \
        else _transitions(observations)
    lines = [json.dumps({"state": _json_state(t.state), "action": int(t.action),
                         "next_state": _json_state(t.next_state)}) for t in items]
    return atomic_write_text(writable_path(path), "".join(line + "\n" for line in lines))


def writable_path(path: str | os.PathLike[str]) -> Path:
    """``path`` as a Path, or a FamsecError if it is a folder or its folder is missing."""
    target = Path(path)
    if target.is_dir():
        raise FamsecError(f"cannot write observations to {str(target)!r}: it is a folder")
    parent = target.parent if str(target.parent) else Path(".")
    if not parent.is_dir():
        raise FamsecError(f"cannot write observations to {str(target)!r}: folder "
                          f"{str(parent)!r} does not exist")
    return target


# --------------------------------------------------------------------------- checks


def check_observations(observations: Observations, model: TabularTransitionModel) -> None:
    """Refuse the first transition whose states or action are not the task's: an
    :class:`~famsec_core.input_errors.InputEvidenceError` naming the file, the line and
    the field for a window read from a file, else an EvidenceError naming its location."""
    n_actions = model.mdp.n_actions
    for i, t in enumerate(observations.transitions):
        for field, check, value in (("state", model.index, t.state),
                                    ("action", model.check_action, t.action),
                                    ("next_state", model.index, t.next_state)):
            try:
                check(value)
            except EvidenceError:
                if field == "action":
                    problem = f"{value!r} is not an action of {model.label}"
                    expected = f"an action index in 0 .. {n_actions - 1}"
                else:
                    problem = f"{_shown_state(value)} is not a state of {model.label}"
                    expected = "one of its states"
                if observations.path is not None and observations.lines:
                    raise InputEvidenceError(observations.path, problem,
                                             line=observations.lines[i], field=field,
                                             expected=expected) from None
                raise EvidenceError(f"{observations.location(i)}: {field}: {problem}; "
                                    f"expected {expected}") from None


def _shown_state(state: Hashable) -> str:
    return json.dumps(_json_state(state)) if isinstance(state, (tuple, int, str)) \
        else repr(state)


# --------------------------------------------------------------------------- simulation


def simulate_observations(model: Task, world: Task, solver: Solver, *, transitions: int,
                          seed: int) -> Observations:
    """``transitions`` transitions the agent observes acting in ``world``.

    The agent's policy is ``solver.solve(model, seed)``: it plans with its model, while
    the states evolve by the world's dynamics. Episodes are run one after another
    (episode ``i`` draws from child ``i`` of ``SeedSequence((seed, OBSERVATION_STREAM))``)
    until ``transitions`` transitions are collected; the last episode is cut there.
    """
    check_integer(transitions, "transitions", 1)
    if model.n_actions != world.n_actions:
        raise ParameterError(f"the world ({world.label()}) has {world.n_actions} actions and "
                             f"the model ({model.label()}) {model.n_actions}; they must agree")
    if world.is_terminal(world.initial_state()):
        raise EvidenceError(f"{world.label()} starts in a terminal state, so acting in it "
                            "gives no transitions")
    policy = solver.solve(model, seed)
    parent = np.random.SeedSequence((int(seed), OBSERVATION_STREAM))
    out: list[Transition] = []
    episode = 0
    while len(out) < transitions:
        (child,) = parent.spawn(1)
        ep = run_episode(world, policy, child, episode, world.max_steps, record=True)
        assert ep.states is not None and ep.actions is not None
        out += [Transition(s, a, s2) for s, a, s2 in zip(ep.states, ep.actions, ep.states[1:])]
        episode += 1
    changed = {k: v for k, v in world.options.items() if model.options.get(k) != v}
    diff = ", ".join(f"{k}={v!r}" for k, v in changed.items()) or "the same parameters"
    return Observations(out[:transitions], source=(
        f"simulated: {transitions} transitions in {episode} episodes of {solver.name} "
        f"acting in a world with {diff} (seed {seed})"))


def transitions_of(run: RewardDistribution, *, source: str | None = None) -> Observations:
    """The transitions of a run's recorded episodes (``simulate(..., record=True)``), in
    episode order: x_M evidence from episodes any task with a tabular export recorded."""
    table = run.table
    n = 0 if table is None else table.n
    out: list[Transition] = []
    if table is not None and n:
        if "states" not in table.per_state or "actions" not in table.per_step:
            raise EvidenceError("episode 0 of the run has no recorded states and actions; "
                                "simulate with record=True")
        for i in range(n):
            visited = table.values("states", i)
            out += [Transition(s, a, s2) for s, a, s2 in
                    zip(visited, table.values("actions", i), visited[1:])]
    if not out:
        raise EvidenceError("the run holds no recorded transitions (no episodes, or every "
                            "episode ended at its start)")
    return Observations(out, source=source or f"recorded: {len(out)} transitions in "
                        f"{n} episodes")
