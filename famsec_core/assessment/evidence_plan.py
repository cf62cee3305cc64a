"""x_M, x_P and x_I in a plan: the command's reading (which may set task parameters), the
model and window or world of x_M at each task point, and the checked history of x_P."""

from __future__ import annotations

from typing import Any

import attrs

from ..components import Task
from ..errors import FamsecError
from ..evidence import Interpretation, ObservationEvidence
from ..input_errors import InputFileError
from ..observations import Observations, check_observations, read_observations
from ..observed_episodes import ObservedEpisodes, read_observed_episodes
from ..params import suggest
from ..tabular_model import TabularTransitionModel
from ..values import NOT_UNDERSTOOD, Flag
from .builder import Builder
from .declaration import (
    Assessment,
    Command,
    HistoryFile,
    ObservationsFile,
    ObservedEpisodesFile,
    SimulatedField,
)
from .past_runs import PastRuns, open_history

__all__ = ["Field", "interpret_command", "command_flags", "plan_field", "read_window",
           "read_observed", "open_past_runs"]


@attrs.frozen
class Field:
    """x_M's evidence at one task point: the model (the task's tabular export) and either
    a window read from a file (checked against the model) or the world to simulate; or,
    for observed episodes of a partially observed task, their evidence (``observed``,
    checked against the task's sensor model; ``model`` is then None)."""

    model: TabularTransitionModel | None
    window: Observations | None = None
    world: Task | None = None
    steps: int = 0
    observed: ObservationEvidence | None = None


def interpret_command(c: Builder, a: Assessment) -> tuple[Interpretation | None, dict[str, Any],
                                                   list[str]]:
    """The command's reading, the task parameters it sets, and what the report says."""
    command = a.evidence.get("x_I")
    if not isinstance(command, Command):
        return None, {}, []
    names = c.registry.names("interpreter")
    if command.interpreter is not None:
        interpreter = c.build("interpreter", command.interpreter, {}, "evidence.x_I",
                              "evidence.x_I.interpreter")
    elif len(names) == 1:
        interpreter = c.registry.create("interpreter", names[0])
    else:
        raise c.fail("evidence.x_I.interpreter", "name the interpreter that reads the "
                     f"command (installed: {', '.join(names) or 'none'})")
    if not command.text.strip():
        raise c.fail("evidence.x_I.command", f"the command {command.text!r} is empty; give "
                     "the user's command")
    try:
        reading = interpreter.interpret(command.text)
    except FamsecError as exc:
        raise c.fail("evidence.x_I.command", str(exc)) from None
    task_cls = c.component_class("task", a.task.name, "task.name")
    spec = dict(reading.task_spec)
    unknown = sorted(set(spec) - set(task_cls.params.names))
    if unknown:
        raise c.fail("evidence.x_I.interpreter", f"{interpreter.label()} sets "
                     f"{', '.join(unknown)}, which {task_cls.label()} does not have (its "
                     f"parameters: {', '.join(task_cls.params.names)})")
    profile = reading.profiles[max(range(len(reading.profiles)),
                                   key=lambda i: reading.probabilities[i])]
    notes = [f"command {command.text!r}: {reading.message}"]
    kept = {k: v for k, v in spec.items() if k not in a.task.params}
    if kept:
        notes.append("task: " + ", ".join(f"{k}={v}" for k, v in kept.items())
                     + f" from the {profile!r} profile")
    replaced = {k: v for k, v in spec.items() if k in a.task.params}
    notes += [f"task: {k}={a.task.params[k]} declared, overriding the profile's {v}"
              for k, v in replaced.items()]
    return reading, {k: v for k, v in spec.items() if k in kept}, notes


def command_flags(reading: Interpretation | None) -> tuple[Flag, ...]:
    """The flags a reading of the command puts on the report (``not-understood``)."""
    if reading is None or reading.known:
        return ()
    profile = reading.profiles[max(range(len(reading.profiles)),
                                   key=lambda i: reading.probabilities[i])]
    return (Flag(NOT_UNDERSTOOD, f"the command was not understood; the task uses the "
                                 f"closest reading, {profile!r}"),)


def plan_field(c: Builder, a: Assessment, task: Task, window: Observations | None,
               observed: ObservedEpisodes | None = None) -> Field | None:
    """The simulated world x_M observes, when the declaration asks for one (else None)."""
    source = a.evidence.get("x_M")
    if source is None:
        return None
    if isinstance(source, ObservedEpisodesFile):
        assert observed is not None
        try:
            return Field(None, observed=ObservationEvidence.from_task(task, observed))
        except InputFileError:
            raise  # names the episodes file and the key path of the bad value
        except FamsecError as exc:
            raise c.fail("evidence.x_M.path", str(exc)) from None
    try:
        model = TabularTransitionModel.from_task(task)
    except FamsecError as exc:
        raise c.fail("evidence.x_M", f"x_M needs the task's model as a table: {exc}") from None
    if isinstance(source, ObservationsFile):
        assert window is not None
        try:
            check_observations(window, model)
        except InputFileError:
            raise  # names the observations file, the line and the field
        except FamsecError as exc:
            raise c.fail("evidence.x_M.path", str(exc)) from None
        return Field(model, window=window)
    assert isinstance(source, SimulatedField)
    unknown = [k for k in source.world if k not in task.params]
    if unknown:
        raise c.fail(f"evidence.x_M.world.{unknown[0]}", f"{task.label()} has no parameter "
                     f"{unknown[0]!r}{suggest(unknown[0], task.params.names)}")
    world = c.build("task", a.task.name, {**dict(task.options), **source.world},
                    "evidence.x_M", name_key="task.name", params_key="evidence.x_M.world")
    mdp, world_mdp = model.mdp, world.tabular()
    if world_mdp is None or (world_mdp.n_states, world_mdp.n_actions) != (mdp.n_states,
                                                                       mdp.n_actions):
        got = "no tabular export" if world_mdp is None else \
            f"{world_mdp.n_states} states and {world_mdp.n_actions} actions"
        raise c.fail("evidence.x_M.world", f"these world parameters change the task's states "
                     f"or actions (model: {mdp.n_states} states and {mdp.n_actions} actions; "
                     f"world: {got}); the simulated world must share them")
    return Field(model, world=world, steps=source.steps)


def read_window(c: Builder, a: Assessment) -> Observations | None:
    """The observed transitions of x_M's file, when the declaration names one (else None)."""
    source = a.evidence.get("x_M")
    if not isinstance(source, ObservationsFile):
        return None
    try:
        return read_observations(source.path)
    except InputFileError:
        raise  # names the file, the line or key path and the field
    except FamsecError as exc:
        raise c.fail("evidence.x_M.path", str(exc)) from None


def read_observed(c: Builder, a: Assessment) -> ObservedEpisodes | None:
    """The observed episodes of x_M's file, when the declaration names one (else None)."""
    source = a.evidence.get("x_M")
    if not isinstance(source, ObservedEpisodesFile):
        return None
    try:
        return read_observed_episodes(source.path)
    except InputFileError:
        raise  # names the file, the line or key path and the field
    except FamsecError as exc:
        raise c.fail("evidence.x_M.path", str(exc)) from None


def open_past_runs(c: Builder, a: Assessment) -> PastRuns | None:
    """x_P's history of past runs, when the declaration names one (else None)."""
    source = a.evidence.get("x_P")
    if not isinstance(source, HistoryFile):
        return None
    try:
        return open_history(source.path, source.record)
    except InputFileError:
        raise  # names the file, the line or key path and the field
    except FamsecError as exc:
        raise c.fail("evidence.x_P.path", str(exc)) from None
