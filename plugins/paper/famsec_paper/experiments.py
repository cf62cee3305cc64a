"""``famsec reproduce``: run the paper's experiments, write data, figures and a report.

Every experiment is a Python function returning its result (``experiment_1`` ...
``experiment_classes``, ``experiment_pomdp``): experiments 1, 2 and classes run their
shipped assessment files at the preset's size, 3 and 4 fit a surrogate and run assessments
against it, and pomdp runs its two shipped files (the solver comparison and the sensor
sweep).
:func:`reproduce` runs a selection, writes each experiment's folder (CSV data, a JSON
summary, the assessment file it ran, PNG figures), the report (HTML and Markdown) and,
optionally, a rerun recording. Each simulated setting is kept in the result store, so an
interrupted run resumes where it stopped and a repeated run is near-instant.
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import attrs

from famsec_core.atomic_files import atomic_write_text
from famsec_core.errors import ParameterError, UnknownComponentError
from famsec_core.extras import require_extra
from famsec_core.integers import check_integer
from famsec_core.params import suggest
from famsec_core.plugins import get_registry
from famsec_core.progress import Progress, ProgressSpec
from famsec_core.scheduler import check_scheduler, cluster_slots, connect
from famsec_core.store import ResultStore
from famsec_core.values import Flag

from .outputs import draw_figures, package_versions, write_csv, write_json
from .paper_claims import claims_for
from .pomdp import PomdpResult, pomdp_section, run_pomdp
from .pomdp import planned_runs as pomdp_runs
from .presets import (
    EXPERIMENTS,
    DirectExperiment,
    PomdpExperiment,
    Preset,
    SurrogateConfig,
    preset,
)
from .report import Section, result_flags, write_report
from .shipped import ASSESSMENT_FILES
from .surrogate_experiments import SurrogateResult, planned_runs, run_surrogate_experiment
from .sweeps import SweepResult, run_sweep
from .traces import RECORDER

__all__ = ["experiment_1", "experiment_2", "experiment_3", "experiment_4",
           "experiment_classes", "experiment_pomdp", "run_experiment", "reproduce", "Reproduction",
           "check_request", "sweep_notes", "sweep_flags", "TIMEOUTS"]

Result = SweepResult | SurrogateResult | PomdpResult

#: Flag code of a sweep in which some episodes timed out after max_steps.
TIMEOUTS = "timeouts"


def run_experiment(key: str, preset_name: str = "quick", *, seed: int = 0,
                   workers: int | None = None, store: ResultStore | None = None,
                   surrogate: str | None = None, out: str | os.PathLike[str] | None = None,
                   progress: ProgressSpec = False, scheduler: Any = None) -> Result:
    """Run experiment ``key`` (``1``-``4``, ``classes`` or ``pomdp``) of a preset and
    return it.

    ``workers`` (local processes) or ``scheduler`` (a dask ``distributed.Client``, an
    address or ``local:N``; each sweep, and each design, runs at once on the cluster) say
    where the simulations run; the numbers are the same.

    ``surrogate`` replaces the preset's surrogate (``gp``) in experiments 3 and 4, which
    save the fitted surrogate in ``out``/experiment-<key>/ (default: a temporary folder).
    ``progress`` counts the experiment's simulations (a bar, or a callback ``f(done,
    total)``; ``False``: silent).
    """
    config = _config(preset(preset_name), key)
    if scheduler is not None:
        with connect(scheduler) as client:
            return _run_experiment(key, config, seed, workers, store, surrogate, out,
                                   progress, client)
    return _run_experiment(key, config, seed, workers, store, surrogate, out, progress, None)


def _run_experiment(key: str, config: DirectExperiment | SurrogateConfig | PomdpExperiment,
                    seed: int,
                    workers: int | None, store: ResultStore | None, surrogate: str | None,
                    out: str | os.PathLike[str] | None, progress: ProgressSpec,
                    scheduler: Any) -> Result:
    if isinstance(config, PomdpExperiment):
        with Progress(pomdp_runs(config, seed), progress, desc=f"experiment {key}",
                      unit="run") as bar:
            return run_pomdp(config, seed=seed, workers=workers, store=store,
                             scheduler=scheduler, on_run=lambda _label: bar.update(1))
    if isinstance(config, DirectExperiment):
        plan = config.assessment(seed).plan(source=config.file)
        with Progress(plan.runs, progress, desc=f"experiment {key}", unit="run") as bar:
            return run_sweep(key, plan, workers=workers, store=store, scheduler=scheduler,
                             on_run=lambda _label: bar.update(1))
    if surrogate is not None:
        config = attrs.evolve(config, surrogate=surrogate)
    folder = None if out is None else Path(out) / f"experiment-{key}"
    with Progress(planned_runs(config), progress, desc=f"experiment {key}",
                  unit="run") as bar:
        return run_surrogate_experiment(config, seed=seed, workers=workers, store=store,
                                        folder=folder, on_run=lambda _label: bar.update(1),
                                        scheduler=scheduler)


def experiment_1(preset_name: str = "quick", **kw: Any) -> SweepResult:
    """Experiment 1: MCTS depths 1-10 against depth 9 on the original network."""
    return run_experiment("1", preset_name, **kw)  # type: ignore[return-value]


def experiment_2(preset_name: str = "quick", **kw: Any) -> SweepResult:
    """Experiment 2: MCTS depths 1, 4, ..., 28 against depth 25 on the medium network."""
    return run_experiment("2", preset_name, **kw)  # type: ignore[return-value]


def experiment_3(preset_name: str = "quick", **kw: Any) -> SurrogateResult:
    """Experiment 3: a surrogate of depth-8 MCTS over p_trans; depths 3 and 1 at 0.25, 0.75."""
    return run_experiment("3", preset_name, **kw)  # type: ignore[return-value]


def experiment_4(preset_name: str = "quick", **kw: Any) -> SurrogateResult:
    """Experiment 4: a surrogate over (p_trans, exploration); depths 3 and 1 at A and B."""
    return run_experiment("4", preset_name, **kw)  # type: ignore[return-value]


def experiment_classes(preset_name: str = "quick", **kw: Any) -> SweepResult:
    """Solver classes: MCTS depths 1-30 against value iteration (trusted)."""
    return run_experiment("classes", preset_name, **kw)  # type: ignore[return-value]


def experiment_pomdp(preset_name: str = "quick", **kw: Any) -> PomdpResult:
    """The escort with ground sensors: POMCP depths and budgets and QMDP against QMDP
    (trusted), the clairvoyant reference, and QMDP's x_O as the sensors improve."""
    return run_experiment("pomdp", preset_name, **kw)  # type: ignore[return-value]


def _config(p: Preset, key: str) -> DirectExperiment | SurrogateConfig | PomdpExperiment:
    if key not in p.experiments:
        raise ParameterError(f"unknown experiment {key!r}{suggest(key, EXPERIMENTS)}; "
                             f"expected one of {', '.join(EXPERIMENTS)} or all")
    return p.experiments[key]


@attrs.frozen
class Reproduction:
    """What :func:`reproduce` produced: results per experiment and the files written."""

    results: dict[str, Result]
    sections: tuple[Section, ...]
    out: Path
    report_html: Path
    report_md: Path
    rerun: Path | None
    seconds: float


def check_request(which: str | Sequence[str], preset_name: str, out: str | os.PathLike[str],
                  workers: int | None, rerun: str | os.PathLike[str] | None,
                  surrogate: str | None = None, seed: int = 0, scheduler: Any = None
                  ) -> tuple[list[str], Path, Path | None]:
    """Validate a request before any work; return the experiments, out folder, rerun path."""
    if check_scheduler(scheduler) is not None and workers is not None:
        raise ParameterError("scheduler goes without workers: the cluster's workers run the "
                             "simulations")
    if surrogate is not None:
        get_registry().entry("surrogate", surrogate)
    names = [which] if isinstance(which, str) else list(which)
    keys: list[str] = []
    for name in names:
        if name == "all":
            keys += [k for k in EXPERIMENTS if k not in keys]
        elif name in EXPERIMENTS:
            keys += [name] if name not in keys else []
        else:
            raise ParameterError(f"unknown experiment {name!r}"
                                 f"{suggest(name, (*EXPERIMENTS, 'all'))}; expected one of "
                                 f"{', '.join(EXPERIMENTS)} or all")
    preset(preset_name)
    check_integer(seed, "seed")
    if workers is not None:
        check_integer(workers, "workers", 1)
    out_path = Path(out)
    if out_path.exists() and not out_path.is_dir():
        raise ParameterError(f"output folder {str(out_path)!r} is a file; expected a folder")
    probe = out_path if out_path.exists() else _existing_parent(out_path)
    if not probe.is_dir():
        raise ParameterError(f"output folder {str(out_path)!r}: {str(probe)!r} is a file; "
                             "expected a folder")
    if not os.access(probe, os.W_OK | os.X_OK):
        raise ParameterError(f"output folder {str(out_path)!r} is not writable")
    rerun_path = None
    if rerun is not None:
        require_extra("traces", "--rerun")
        rerun_path = Path(rerun)
        if not rerun_path.parent.is_dir():
            what = "is a file" if rerun_path.parent.exists() else "does not exist"
            raise ParameterError(f"rerun file {str(rerun_path)!r}: folder "
                                 f"{str(rerun_path.parent)!r} {what}")
        if rerun_path.is_dir():
            raise ParameterError(f"rerun file {str(rerun_path)!r} is a folder; expected a "
                                 "file path such as traces.rrd")
        if not os.access(rerun_path.parent, os.W_OK):
            raise ParameterError(f"rerun folder {str(rerun_path.parent)!r} is not writable")
        try:
            recorder = get_registry().entry("recorder", RECORDER).component
        except UnknownComponentError as exc:
            raise ParameterError(f"--rerun needs the recorder {RECORDER!r} (the rerun "
                                 f"plugin, extra 'traces'): {exc}") from None
        recorder.check_path(rerun_path)
    return keys, out_path, rerun_path


def _existing_parent(path: Path) -> Path:
    path = path.absolute()
    while not path.exists():
        path = path.parent
    return path


def reproduce(which: str | Sequence[str] = "all", *, preset_name: str = "quick",
              out: str | os.PathLike[str] = "famsec-results", workers: int | None = None,
              seed: int = 0, rerun: str | os.PathLike[str] | None = None,
              quiet: bool = False, store: ResultStore | str | None = None,
              surrogate: str | None = None, scheduler: Any = None) -> Reproduction:
    """Run experiments, write their data, figures and the report; return everything.

    ``scheduler`` (a dask ``distributed.Client``, an address or ``local:N``, connected
    once for the whole run) runs the simulations on a cluster instead of ``workers``
    local processes; the numbers are the same."""
    keys, out_path, rerun_path = check_request(which, preset_name, out, workers, rerun,
                                               surrogate, seed, scheduler)
    if scheduler is not None:
        with connect(scheduler) as client:
            return _reproduce(keys, out_path, rerun_path, preset_name, workers, seed, quiet,
                              store, surrogate, client)
    return _reproduce(keys, out_path, rerun_path, preset_name, workers, seed, quiet, store,
                      surrogate, None)


def _reproduce(keys: list[str], out_path: Path, rerun_path: Path | None, preset_name: str,
               workers: int | None, seed: int, quiet: bool,
               store: ResultStore | str | None, surrogate: str | None, client: Any
               ) -> Reproduction:
    store = store if isinstance(store, ResultStore) else ResultStore(store)
    store.ensure_writable()
    t0 = time.perf_counter()
    progress: ProgressSpec = False if quiet else None
    results: dict[str, Result] = {}
    sections: list[Section] = []
    outer = Progress(len(keys), progress, desc="experiments", unit="exp")
    for key in keys:
        t1 = time.perf_counter()
        result = run_experiment(key, preset_name, seed=seed, workers=workers, store=store,
                                surrogate=surrogate, out=out_path, progress=progress,
                                scheduler=client)
        results[key] = result
        sections.append(write_experiment(out_path / f"experiment-{key}", result, seed,
                                         time.perf_counter() - t1, out_path))
        outer.update(1)
    outer.close()
    seconds = time.perf_counter() - t0
    header = {"preset": preset_name, "seed": seed,
              "workers": cluster_slots(client) if client is not None
              else workers or os.cpu_count(),
              "seconds": seconds, "versions": package_versions()}
    if client is not None:
        header["scheduler"] = str(client.scheduler.address)
    md, page = write_report(out_path, sections, header)
    if rerun_path is not None:
        from .traces import write_traces

        write_traces(rerun_path, results, seed=seed, store=store)
    return Reproduction(results, tuple(sections), out_path, page, md, rerun_path, seconds)


def write_experiment(folder: Path, result: Result, seed: int, seconds: float,
                     root: Path) -> Section:
    """Write one experiment's CSV data, JSON summary and figures; return its section."""
    folder.mkdir(parents=True, exist_ok=True)
    if isinstance(result, PomdpResult):
        return pomdp_section(folder, result, seed, seconds, _summary,
                             sweep_notes(result.comparison), sweep_flags(result.comparison))
    if isinstance(result, SweepResult):
        return _write_sweep(folder, result, seed, seconds)
    return _write_surrogate(folder, result, seed, seconds)


def _summary(config: Any, seed: int, seconds: float, **extra: Any) -> dict[str, Any]:
    return {"experiment": config.key, "title": config.title,
            "config": attrs.asdict(config), "seed": seed, "seconds": seconds,
            "versions": package_versions(), **extra}


def _write_sweep(folder: Path, result: SweepResult, seed: int, seconds: float) -> Section:
    rows = result.rows()
    write_csv(folder / "results.csv", rows)
    atomic_write_text(folder / "assessment.toml", result.assessment.to_toml())
    write_csv(folder / "samples.csv",
              [{"setting": s.label, "episode": i, "reward": r, "outcome": o}
               for s in result.settings
               for i, (r, o) in enumerate(zip(s.distribution.samples.tolist(),
                                              _outcomes(s.distribution), strict=True))])
    claims = claims_for(result.config.key, {s.label: s.x_q for s in result.settings})
    rr = result.reward_range
    write_json(folder / "summary.json", _summary(
        result.config, seed, seconds, reward_range=rr.to_json(), trusted=result.config.trusted,
        results=rows, claims=[attrs.asdict(c) for c in claims]))
    figs = draw_figures(lambda figures: [
        figures.save(figures.sweep_xq_figure(result), folder / "xq.png"),
        figures.save(figures.sweep_distribution_figure(result), folder / "distributions.png")])
    task = ", ".join(f"{k}={v}" for k, v in result.config.task.items())
    intro = (f"Declared by the shipped assessment file {ASSESSMENT_FILES[result.config.key]} "
             f"(as run here: assessment.toml). Task: {result.config.task_name} ({task}); "
             f"{result.config.episodes} episodes per setting; "
             f"trusted solver: {result.config.trusted}. Reward range used for x_Q: "
             f"r = {rr.high:g} - ({rr.low:g}) = {rr.width:g} ({rr.source}).")
    cols = ["setting", "mean", "std", "p_exit", "p_caught", "p_timeout", "x_q", "x_q_low",
            "x_q_high", "x_q_label", "x_o", "x_o_label"]
    return Section(result.config.key, result.config.title, intro, rows, cols, figs, claims,
                   notes=sweep_notes(result), seconds=seconds, flags=sweep_flags(result))


def _outcomes(dist: Any) -> list[str]:
    """Each episode's outcome label ("" for a distribution without an episode table)."""
    return dist.table.outcomes() if dist.table is not None else [""] * dist.n


def sweep_notes(result: SweepResult) -> list[str]:
    """What the data say about the verdicts: where r_L comes from, P(exit)."""
    tables = [(s.label, s.distribution.table) for s in result.settings
              if s.distribution.table is not None and s.distribution.table.n]
    if not tables:
        return []
    label, table = min(tables, key=lambda item: float(item[1].reward.min()))
    low = table.record(int(table.reward.argmin()))
    exits = ", ".join(f"{s.label} {s.outcome_rate('exit'):.2f}" for s in result.settings)
    return [f"r_L = {low.reward:g} comes from a {low.outcome} episode of {low.steps} steps "
            f"({label}). A wide r pulls every x_Q toward 1.",
            f"P(exit) per setting: {exits}."]


def sweep_flags(result: SweepResult) -> list[Flag]:
    """The sweep's warnings: episodes that timed out, and every factor result's flags."""
    counts = [s.distribution.outcome_counts() for s in result.settings
              if s.distribution.table is not None]
    episodes = sum(sum(c.values()) for c in counts)
    timeouts = sum(c.get("timeout", 0) for c in counts)
    out = [Flag(TIMEOUTS, f"{timeouts} of {episodes} episodes ({timeouts / episodes:.0%}) "
                "timed out after max_steps")] if timeouts else []
    for s in result.settings:
        out += result_flags(s.label, s.x_q, s.x_o)
    return out


def _write_surrogate(folder: Path, result: SurrogateResult, seed: int, seconds: float
                     ) -> Section:
    from .surrogate_experiments import surrogate_section

    return surrogate_section(folder, result, seed, seconds, _summary)
