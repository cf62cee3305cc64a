"""Helpers for ``famsec`` subcommands, the built-in ones and those plugins register.

A plugin's command (``famsec_register_commands``) should parse and report the way the
built-in commands do; these are the pieces they share (docs/plugin-guide.md):

- output: :func:`fail` (the one-line error), :func:`print_json`;
- arguments: :func:`add_component_arguments` (``--task``/``-t``, ``--solver``/``-s``),
  :func:`add_store_arguments` (``--store``/``--no-store``), :func:`add_workers_arguments`
  (``--workers`` or ``--scheduler``, read by :func:`execution`);
- parsing: :func:`parse_int`, :func:`parse_workers` (``--workers``, bounded by the
  machine), :func:`parse_assignments` (``KEY=VALUE``),
  :func:`parse_number_assignments` (``KEY=NUMBER``), :func:`parse_factor_params`
  (``NAME:KEY=VALUE``), :func:`read_rewards` (a file of episode rewards),
  :func:`check_out_path` (a file to write);
- building: :func:`build_component` (a registered component from ``KEY=VALUE`` strings),
  :func:`parse_component_params` (its parameters only), :func:`result_store` (the store
  that ``--store``/``--no-store`` ask for), :func:`plan_from_options` (an assessment built
  from options, checked, its errors naming the options).

Bad input raises a :class:`~famsec_core.FamsecError` naming the option and what is allowed;
``famsec`` prints it as one line and exits with status 2.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, overload

from ..components import Component, Factor, Interpreter, Solver, Surrogate, Task
from ..errors import FamsecError, ParameterError, StoreError
from ..integers import allowed_integers, check_integer
from ..json_arrays import iter_json
from ..resources import check_workers
from ..scheduler import SCHEDULER_ENV, Execution, SchedulerAddress, connect
from ..store import ResultStore, default_root
from ..values import to_jsonable
from .paths import store_folder
from .reward_files import read_rewards

if TYPE_CHECKING:
    from ..assessment import Assessment
    from ..assessment.plan import Plan
    from ..values import SelfConfidenceReport

__all__ = ["fail", "print_json", "add_component_arguments", "add_store_arguments",
           "parse_int", "parse_workers", "parse_assignments", "parse_number_assignments",
           "parse_factor_params",
           "read_rewards", "check_out_path", "build_component", "parse_component_params",
           "result_store", "plan_from_options", "add_report_arguments", "run_one_candidate",
           "add_workers_arguments", "execution"]


def fail(message: str, code: int = 2) -> int:
    """Print ``famsec: error: message`` to stderr and return ``code``."""
    print(f"famsec: error: {message}", file=sys.stderr)
    return code


def print_json(obj: Any) -> None:
    """Print ``obj`` as indented JSON (numpy values converted; NaN refused), written as it
    is encoded: a numpy array of millions of samples is never one string in memory."""
    out = sys.stdout
    for piece in iter_json(to_jsonable(obj, arrays=True), indent=2):
        out.write(piece)
    out.write("\n")


def add_component_arguments(p: argparse.ArgumentParser) -> None:
    """``--task NAME -t KEY=VALUE ... --solver NAME -s KEY=VALUE ...``."""
    p.add_argument("--task", required=True, metavar="NAME", help="the task (see famsec plugins)")
    p.add_argument("-t", "--task-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a task parameter (repeatable)")
    p.add_argument("--solver", required=True, metavar="NAME", help="the solver")
    p.add_argument("-s", "--solver-param", action="append", default=[], metavar="KEY=VALUE",
                   help="a solver parameter (repeatable)")


def add_store_arguments(p: argparse.ArgumentParser) -> None:
    """``--store DIR`` or ``--no-store`` (read by :func:`result_store`)."""
    where = p.add_mutually_exclusive_group()
    where.add_argument("--store", type=store_folder, metavar="DIR",
                       help=f"the result store folder (default: $FAMSEC_STORE or "
                            f"{default_root()})")
    where.add_argument("--no-store", action="store_true",
                       help="neither read nor write the result store")


def add_workers_arguments(p: argparse.ArgumentParser,
                          workers_help: str = "worker processes (default: the CPUs, "
                                              "in-process for small runs)") -> None:
    """``--workers W`` or ``--scheduler ADDRESS`` (read by :func:`execution`)."""
    where = p.add_mutually_exclusive_group()
    where.add_argument("--workers", metavar="W", help=workers_help)
    where.add_argument("--scheduler", metavar="ADDRESS",
                       help="run the simulations on a dask cluster: its scheduler's address "
                            "(tcp://host:8786), or local:N to start N local worker processes "
                            f"for this run (default: ${SCHEDULER_ENV}; needs famsec[dask]); "
                            "the numbers are the same")


@contextlib.contextmanager
def execution(args: argparse.Namespace) -> Iterator[Execution]:
    """Where the command's simulations run (:func:`add_workers_arguments`): ``--workers``,
    or a client of ``--scheduler`` (else ``$FAMSEC_SCHEDULER`` when ``--workers`` is not
    given) connected for the command and closed after; a ``local:N`` cluster is shut
    down after."""
    workers = getattr(args, "workers", None)
    text = getattr(args, "scheduler", None)
    option = "--scheduler"
    if workers is not None:
        yield Execution(workers=parse_workers(workers))
        return
    if text is None and os.environ.get(SCHEDULER_ENV, "").strip():
        text, option = os.environ[SCHEDULER_ENV], f"${SCHEDULER_ENV}"
    if text is None:
        yield Execution()
        return
    with connect(SchedulerAddress.parse(text, option), option) as client:
        yield Execution(client=client)


def parse_int(text: str, option: str, low: int | None = 0, high: int | None = None) -> int:
    """An integer option's value, or a one-line ParameterError naming the option."""
    try:
        value = int(str(text).strip())
    except ValueError:
        raise ParameterError(f"{option} {text!r} is not an integer; expected "
                             f"{allowed_integers(low, high)}") from None
    return check_integer(value, option, low, high)


def parse_workers(text: str | None, option: str = "--workers") -> int | None:
    """A ``--workers`` value: None when not given, else an integer from 1 up to this
    machine's limit (:func:`famsec_core.resources.worker_limit`), or one ParameterError
    line naming the option and the limit."""
    if text is None:
        return None
    return check_workers(parse_int(text, option, low=1), option)


def parse_assignments(items: Sequence[str], option: str) -> dict[str, str]:
    """``KEY=VALUE`` items of a repeatable option -> ``{key: value}`` (later ones win)."""
    out: dict[str, str] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.strip():
            raise ParameterError(f"{option} {item!r}: expected KEY=VALUE")
        out[key.strip()] = value.strip()
    return out


def parse_number_assignments(items: Sequence[str], option: str) -> dict[str, float]:
    """``KEY=NUMBER`` items (e.g. ``--solver-input exploration=100``) -> ``{key: number}``."""
    out: dict[str, float] = {}
    for key, text in parse_assignments(items, option).items():
        try:
            out[key] = float(text)
        except ValueError:
            raise ParameterError(f"{option} {key}={text}: {text!r} is not a number") from None
    return out


def parse_factor_params(items: Sequence[str], known: Mapping[str, str], *,
                        what: str = "NAME") -> dict[str, dict[str, Any]]:
    """``--factor-param WHAT:KEY=VALUE`` items -> ``{WHAT: {key: value}}``.

    ``known`` maps each accepted ``WHAT`` (a factor name or kind) to the factor whose
    parameter declaration parses its values.
    """
    from ..plugins import get_registry

    reg = get_registry()
    out: dict[str, dict[str, Any]] = {}
    for item in items:
        name, sep, assignment = item.partition(":")
        if not sep:
            raise FamsecError(f"--factor-param {item!r}: expected {what}:KEY=VALUE, e.g. "
                              "x_Q:resamples=2000")
        if name not in known:
            raise FamsecError(f"--factor-param {item!r}: {name!r} is not one of "
                              f"{', '.join(known)}")
        cls = reg.get("factor", known[name])
        out.setdefault(name, {}).update(cls.params.parse_assignments([assignment],
                                                                     owner=cls.label()))
    return out


def check_out_path(path: str, option: str = "--out") -> Path:
    """``path`` as a file to write: not a folder, in a folder that exists."""
    out = Path(path)
    if out.is_dir():
        raise FamsecError(f"{option} {path!r} is a folder; expected a file path")
    parent = out.parent if str(out.parent) else Path(".")
    if not parent.is_dir():
        raise FamsecError(f"{option} {path!r}: folder {str(parent)!r} does not exist")
    return out


@overload
def build_component(kind: Literal["task"], name: str, assignments: Sequence[str]) -> Task: ...
@overload
def build_component(kind: Literal["solver"], name: str, assignments: Sequence[str]
                    ) -> Solver: ...
@overload
def build_component(kind: Literal["surrogate"], name: str, assignments: Sequence[str]
                    ) -> Surrogate: ...
@overload
def build_component(kind: Literal["factor"], name: str, assignments: Sequence[str]
                    ) -> Factor: ...
@overload
def build_component(kind: Literal["interpreter"], name: str, assignments: Sequence[str]
                    ) -> Interpreter: ...
@overload
def build_component(kind: str, name: str, assignments: Sequence[str]) -> Component: ...


def build_component(kind: str, name: str, assignments: Sequence[str]) -> Component:
    """Instantiate ``kind`` ``name`` from ``KEY=VALUE`` strings parsed by its ParamSpec."""
    from ..plugins import get_registry

    cls = get_registry().get(kind, name)
    values = cls.params.parse_assignments(assignments, owner=cls.label())
    return cls(**values)


def parse_component_params(kind: str, name: str, assignments: Sequence[str]
                           ) -> dict[str, Any]:
    """``KEY=VALUE`` strings -> the typed parameters of ``kind`` ``name`` (parsed and
    checked by its ParamSpec; nothing is built)."""
    from ..plugins import get_registry

    cls = get_registry().get(kind, name)
    return cls.params.parse_assignments(assignments, owner=cls.label())


def plan_from_options(assessment: Assessment, options: Mapping[str, str]) -> Plan:
    """Plan ``assessment`` built from command-line options; a bad value is one line naming
    the option that gave it. ``options`` maps a key path of the assessment (or its start,
    e.g. ``candidates[0].params``) to the option (``-s/--solver-param``)."""
    from ..assessment import AssessmentFileError
    from ..assessment.plan import build_plan

    try:
        return build_plan(assessment, source="options")
    except AssessmentFileError as exc:
        prefixes = [k for k in options if exc.key == k or exc.key.startswith(k + ".")]
        if not prefixes:
            raise ParameterError(f"{exc.key}: {exc.detail}" if exc.key else exc.detail
                                 ) from None
        raise ParameterError(f"{options[max(prefixes, key=len)]}: {exc.detail}") from None


def add_report_arguments(p: argparse.ArgumentParser) -> None:
    """``--json`` (the report as JSON) or ``--toml`` (the declared assessment as a file for
    ``famsec run``, running nothing): the outputs of a one-candidate assessment command."""
    out = p.add_mutually_exclusive_group()
    out.add_argument("--json", action="store_true",
                     help="print the full report (every factor's drill-down) as JSON")
    out.add_argument("--toml", action="store_true",
                     help="print the assessment these options declare, as a file for "
                          "`famsec run`, and run nothing")


def run_one_candidate(args: argparse.Namespace, assessment: Assessment,
                      options: Mapping[str, str]) -> SelfConfidenceReport | None:
    """Plan an assessment of one candidate built from ``options`` (errors name the option),
    then either print its TOML (``--toml``; None is returned) or run it (``--workers`` or
    ``--scheduler``, ``--store``/``--no-store``) and return the candidate's report with the
    run's notes."""
    from ..assessment.run import run_assessment

    parse_workers(args.workers)
    plan = plan_from_options(assessment, options)
    if args.toml:
        plan.close()
        print(assessment.to_toml(), end="")
        return None
    store = result_store(args)
    with execution(args) as where:
        result = run_assessment(plan, workers=where.workers, scheduler=where.client,
                                store=store)
    return result.annotated_report()


def result_store(args: argparse.Namespace) -> ResultStore | None:
    """The store of ``--store``/``--no-store`` (:func:`add_store_arguments`): none with
    ``--no-store``; ``--store DIR`` must be writable; the default store is optional (a
    warning, and no store, when it is unusable)."""
    if args.no_store:
        return None
    if args.store is not None:
        store = ResultStore(args.store)
        store.ensure_writable()
        return store
    try:
        store = ResultStore()
        store.ensure_writable()
    except StoreError as exc:
        print(f"famsec: warning: {exc}; running without the result store", file=sys.stderr)
        return None
    return store
