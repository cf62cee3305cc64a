"""Every check of the kit over the installed components: what ``famsec check`` and
``pytest --famsec-conformance`` run.

:func:`installed_checks` plans one :class:`InstalledCheck` per component (per supported
solver and task pair for solvers): its conformance checker, then its kind's contract
property suites and its parameter suite when hypothesis is installed (``famsec[test]``).
Running one gives a :class:`CheckOutcome` per check, passed, failed or skipped, with
what failed. A plugin that failed to load is one failed outcome of its own.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Iterator, Sequence
from typing import cast

import attrs

from ..components import Factor, Interpreter, Solver, Surrogate, Task
from ..errors import ConformanceError
from ..extras import MissingExtraError, missing_modules
from ..recorder import Recorder
from ..registry import Entry, Registry
from .factor_checks import check_factor
from .interpreter_checks import check_interpreter
from .recorder_checks import check_recorder
from .solver_checks import check_solver
from .surrogate_checks import check_surrogate
from .task_checks import check_task

__all__ = ["CheckOutcome", "InstalledCheck", "installed_checks", "check_installed",
           "properties_available"]

PASSED, FAILED, SKIPPED = "passed", "failed", "skipped"
#: Commands the conformance check of an interpreter tries besides a gibberish one.
COMMANDS = ("reach the exit", "be very cautious")


@attrs.frozen
class CheckOutcome:
    """One check of one component: ``status`` passed, failed or skipped, and why."""

    component: str
    check: str
    status: str
    detail: str = ""
    seconds: float = 0.0


@attrs.frozen
class InstalledCheck:
    """The checks of one component (or solver-task pair), run by :meth:`run`."""

    id: str
    plugin: str
    component: str
    steps: tuple[tuple[str, Callable[[], object]], ...] = attrs.field(repr=False)

    def run(self) -> list[CheckOutcome]:
        """Run every step; a step's failure does not stop the next."""
        return [out for name, step in self.steps for out in _run_step(self.component, name,
                                                                      step)]


def _run_step(component: str, name: str, step: Callable[[], object]) -> list[CheckOutcome]:
    start = time.perf_counter()
    try:
        report = step()
    except ConformanceError as exc:
        return [CheckOutcome(component, name, FAILED, "\n".join(exc.problems),
                             time.perf_counter() - start)]
    except MissingExtraError as exc:  # an optional part not installed here: not a failure
        return [CheckOutcome(component, name, SKIPPED, str(exc), time.perf_counter() - start)]
    except Exception as exc:
        return [CheckOutcome(component, name, FAILED, f"{type(exc).__name__}: {exc}",
                             time.perf_counter() - start)]
    results = getattr(report, "results", None)
    if results is None:
        return [CheckOutcome(component, name, PASSED, "", time.perf_counter() - start)]
    return [CheckOutcome(component, f"{name}: {r.property}", r.status,
                         "" if r.status == PASSED else r.detail, r.seconds) for r in results]


def properties_available() -> bool:
    """Whether hypothesis, which the property suites need, is installed (famsec[test])."""
    return "hypothesis" not in missing_modules("test")


def _plan(entry: Entry, tasks: Sequence[Entry], properties: bool) -> Iterator[InstalledCheck]:
    cls = entry.component
    label = cls.label()
    prefix = f"{entry.kind}-{entry.name}"
    if properties:
        from .properties import (
            factor_suite,
            param_suite,
            task_suite,
        )
    params: list[tuple[str, Callable[[], object]]] = (
        [("parameter properties", lambda: param_suite(cls))] if properties else [])
    # The registry refuses a class whose base does not match its kind, so each cast holds.
    if entry.kind == "task":
        task_cls = cast("type[Task]", cls)
        steps: list[tuple[str, Callable[[], object]]] = [
            ("conformance", lambda: check_task(task_cls()))]
        if properties:
            steps.append(("task properties", lambda: task_suite(task_cls())))
        yield InstalledCheck(prefix, entry.plugin, label, tuple(steps + params))
    elif entry.kind == "solver":
        if params:
            yield InstalledCheck(f"{prefix}-parameters", entry.plugin, label, tuple(params))
        for task in tasks:
            yield _solver_on(entry, task, properties)
    elif entry.kind == "surrogate":
        surrogate_cls = cast("type[Surrogate]", cls)
        yield InstalledCheck(prefix, entry.plugin, label,
                             (("conformance", lambda: check_surrogate(surrogate_cls)), *params))
    elif entry.kind == "factor":
        factor_cls = cast("type[Factor]", cls)
        steps = [("conformance", lambda: check_factor(factor_cls()))]
        if properties:
            steps.append(("factor properties", lambda: factor_suite(factor_cls())))
        yield InstalledCheck(prefix, entry.plugin, label, tuple(steps + params))
    elif entry.kind == "recorder":  # owns a file: no parameter suite (it is not rebuilt)
        recorder_cls = cast("type[Recorder]", cls)
        yield InstalledCheck(prefix, entry.plugin, label,
                             (("conformance", lambda: check_recorder(recorder_cls)),))
    else:
        interpreter_cls = cast("type[Interpreter]", cls)
        yield InstalledCheck(prefix, entry.plugin, label, (
            ("conformance", lambda: check_interpreter(interpreter_cls(), commands=COMMANDS)),
            *params))


def _solver_on(entry: Entry, task: Entry, properties: bool) -> InstalledCheck:
    solver_cls = cast("type[Solver]", entry.component)
    task_cls = cast("type[Task]", task.component)
    label = f"{solver_cls.label()} on {task_cls.label()}"

    def conformance() -> None:
        check_solver(solver_cls(), task_cls(), episodes=2, max_steps=15)

    steps: list[tuple[str, Callable[[], object]]] = [("conformance", conformance)]
    if properties:
        from .properties import solver_suite

        steps.append(("solver properties", lambda: solver_suite(solver_cls(), task_cls())))
    return InstalledCheck(f"solver-{entry.name}-on-{task.name}", entry.plugin, label,
                          tuple(steps))


def installed_checks(registry: Registry | None = None, *, plugin: str | None = None,
                     properties: bool | None = None) -> list[InstalledCheck]:
    """The checks of every component in ``registry`` (default: the installed plugins),
    or of one plugin's (by entry-point name). Solvers are checked on every task; a pair
    the solver does not support is a passing refusal. ``properties`` (default: when
    hypothesis is installed) adds the property suites."""
    if registry is None:
        from ..plugins import get_registry

        registry = get_registry()
    with_props = properties_available() if properties is None else properties
    tasks = registry.entries("task")
    out = [InstalledCheck(f"plugin-{f.plugin}", f.plugin, f"plugin {f.plugin!r}",
                          (("loads", _failed(str(f))),))
           for f in registry.failures if plugin in (None, f.plugin)]
    for entry in registry.entries():
        if plugin in (None, entry.plugin):
            out += list(_plan(entry, tasks, with_props))
    return out


def _failed(message: str) -> Callable[[], object]:
    def step() -> object:
        raise ConformanceError("plugin", [message])
    return step


def check_installed(registry: Registry | None = None, *, plugin: str | None = None,
                    properties: bool | None = None) -> list[CheckOutcome]:
    """Run :func:`installed_checks`; every outcome, in order."""
    return [out for check in installed_checks(registry, plugin=plugin, properties=properties)
            for out in check.run()]
