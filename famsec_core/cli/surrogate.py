"""``famsec surrogate``: build training data, fit a surrogate, inspect a model file.

    famsec surrogate dataset --task vip-escort -t rwd_sense=-100 --solver mcts -s depth=8 \\
        --vary p_trans=0:1 --points 64 --episodes 250 --seed 0 --out exp3.npz
    famsec surrogate fit --surrogate mlp --dataset exp3.npz --out exp3-mlp.json
    famsec surrogate show exp3-mlp.json
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path
from typing import Any

import numpy as np

from ..datasets import Dataset, build_dataset
from ..designs import DESIGNS, Axis
from ..engine import MAX_EPISODES
from ..plugins import get_registry
from ..surrogates import SurrogateTemplate, load_surrogate
from .helpers import (
    add_component_arguments,
    add_store_arguments,
    add_workers_arguments,
    check_out_path,
    execution,
    parse_int,
    parse_workers,
    print_json,
    result_store,
)
from .paths import input_path, output_path

__all__ = ["NAME", "HELP", "add_parser", "run"]

#: The subcommand's name: ``famsec NAME``.
NAME = "surrogate"
#: Its one-line help, shown by ``famsec --help``.
HELP = "build a surrogate's training data, fit a surrogate of the trusted solver, show one"


def add_parser(p: argparse.ArgumentParser) -> None:
    """Add the subcommand's arguments to its argparse subparser ``p``."""
    sub = p.add_subparsers(dest="surrogate_command", metavar="ACTION")
    sub.required = True

    d = sub.add_parser("dataset", help="simulate the trusted solver over a design of task "
                       "(and solver) parameters and save the training data (NPZ)",
                       description="Simulate the trusted solver at each point of a design "
                       "and save the training data as one NPZ file.")
    add_component_arguments(d)
    d.add_argument("--vary", action="append", default=[], required=True, metavar="AXIS",
                   help="a varied parameter [task.|solver.]NAME=LOW:HIGH[:log] (repeatable; "
                        "a bare NAME is a task parameter), e.g. p_trans=0:1")
    d.add_argument("--points", required=True, metavar="N",
                   help="design points (for --design grid: points per axis)")
    d.add_argument("--design", default="sobol", choices=DESIGNS,
                   help="space-filling design (default sobol, scrambled and seeded)")
    d.add_argument("--episodes", required=True, metavar="E", help="episodes per point (>= 2)")
    d.add_argument("--seed", default="0", metavar="S",
                   help="seed of the design and of every point's simulation (default 0)")
    add_workers_arguments(d, "worker processes per simulation")
    d.add_argument("--out", required=True, type=output_path, metavar="FILE",
                   help="the dataset file to write")
    add_store_arguments(d)
    d.add_argument("--json", action="store_true", help="print the dataset summary as JSON")
    d.set_defaults(_action=_dataset)

    f = sub.add_parser("fit", help="fit a surrogate on a dataset and save it (JSON, no pickle)",
                       description="Fit a surrogate of the trusted solver's reward mean and "
                       "std on a dataset written by `famsec surrogate dataset`.")
    f.add_argument("--surrogate", required=True, metavar="NAME",
                   help="the surrogate (xgboost, gp, mlp, or another installed one)")
    f.add_argument("--dataset", required=True, type=input_path, metavar="FILE",
                   help="the training data (NPZ)")
    f.add_argument("--out", required=True, type=output_path, metavar="MODEL",
                   help="the model file to write")
    f.add_argument("--param", "-p", action="append", default=[], metavar="KEY=VALUE",
                   help="a surrogate parameter (repeatable); see --describe")
    f.add_argument("--json", action="store_true", help="print the fit summary as JSON")
    f.set_defaults(_action=_fit)

    s = sub.add_parser("show", help="print a model file's metadata",
                       description="Print what a surrogate model file holds.")
    s.add_argument("model", type=input_path, metavar="MODEL", help="the model file")
    s.add_argument("--json", action="store_true", help="print the metadata as JSON")
    s.set_defaults(_action=_show)

    ds = sub.add_parser("describe", help="print a surrogate's parameters",
                        description="Print a surrogate's parameters as a table.")
    ds.add_argument("surrogate", metavar="NAME", help="the surrogate")
    ds.set_defaults(_action=_describe)


def run(args: argparse.Namespace) -> int:
    """Run the subcommand on parsed ``args``; return its exit status."""
    return int(args._action(args) or 0)


def _dataset(args: argparse.Namespace) -> int:
    points = parse_int(args.points, "--points", low=1)
    episodes = parse_int(args.episodes, "--episodes", low=2, high=MAX_EPISODES)
    seed = parse_int(args.seed, "--seed", low=0)
    parse_workers(args.workers)
    out = check_out_path(args.out)
    reg = get_registry()
    task_cls = reg.get("task", args.task)
    solver_cls = reg.get("solver", args.solver)
    task_params = task_cls.params.parse_assignments(args.task_param, owner=task_cls.label())
    solver_params = solver_cls.params.parse_assignments(args.solver_param,
                                                         owner=solver_cls.label())
    axes = [Axis.parse(a) for a in args.vary]
    store = result_store(args)
    t0 = time.perf_counter()
    with execution(args) as where:
        ds = build_dataset(task_cls, solver_cls, axes, points=points, episodes=episodes,
                           seed=seed, method=args.design, task_params=task_params,
                           solver_params=solver_params, store=store, workers=where.workers,
                           scheduler=where.client)
    ds.save(out)
    elapsed = time.perf_counter() - t0
    if args.json:
        print_json({"file": str(out), "n": ds.n, "episodes": ds.episodes,
                    "feature_names": list(ds.feature_names),
                    "reward_range": ds.reward_range.to_json(), "seconds": elapsed,
                    "mean": ds.mean.tolist(), "std": ds.std.tolist(),
                    "design": ds.design.tolist()})
    else:
        print(ds.summary())
        print(f"wrote {out} ({elapsed:.1f} s)")
    return 0


def _r2(y: np.ndarray, pred: np.ndarray) -> float:
    ss = float(np.sum((y - y.mean()) ** 2))
    return 1.0 - float(np.sum((y - pred) ** 2)) / ss if ss > 0 else float("nan")


def _fit(args: argparse.Namespace) -> int:
    cls = get_registry().get("surrogate", args.surrogate)
    params = cls.params.parse_assignments(args.param, owner=cls.label())
    surrogate = cls(**params)
    out = check_out_path(args.out)
    path = Path(args.dataset)  # --out over --dataset: refused by famsec_core.cli.paths
    ds = Dataset.load(path)
    t0 = time.perf_counter()
    ds.fit(surrogate, path=str(path))
    fit_s = time.perf_counter() - t0
    surrogate.save(str(out))
    pred = surrogate.predict(ds.X)
    summary: dict[str, Any] = {
        "surrogate": surrogate.name, "file": str(out), "dataset": str(path), "n_train": ds.n,
        "feature_names": list(ds.feature_names), "reward_range": ds.reward_range.to_json(),
        "fit_seconds": fit_s, "train_r2_mean": _r2(ds.mean, pred.mean),
        "train_r2_std": _r2(ds.std, pred.std),
        "params": surrogate.params.to_json(surrogate.options),
        "fit_notes": list(surrogate.metadata.fit_notes)
        if isinstance(surrogate, SurrogateTemplate) else []}
    if args.json:
        print_json(summary)
    else:
        rr = ds.reward_range
        print(f"fitted {surrogate.name} on {ds.n} tasks ({', '.join(ds.feature_names)}) in "
              f"{fit_s:.2f} s")
        print(f"  training R^2: mean {summary['train_r2_mean']:.4f}, std "
              f"{summary['train_r2_std']:.4f}   reward range r_L = {rr.low:g}, "
              f"r_H = {rr.high:g}")
        for note in summary["fit_notes"]:
            print(f"  note: {note}")
        print(f"wrote {out}")
    return 0


def _show(args: argparse.Namespace) -> int:
    s = load_surrogate(args.model)
    meta = s.metadata
    if args.json:
        print_json({"surrogate": s.name, "version": s.version,
                    "params": s.params.to_json(s.options), "metadata": meta.to_json()})
        return 0
    print(f"{s.name} surrogate (version {s.version}), {meta.n_train} training tasks")
    print("  inputs:")
    for name, lo, hi in zip(meta.feature_names, meta.feature_low, meta.feature_high,
                            strict=True):
        print(f"    {name:<28} [{lo:.6g}, {hi:.6g}]")
    if meta.reward_range is not None:
        print(f"  reward range: r_L = {meta.reward_range.low:g}, r_H = "
              f"{meta.reward_range.high:g}")
    if meta.trusted_solver:
        ts = meta.trusted_solver
        print(f"  trusted solver: {ts.get('name')} {ts.get('params')}")
    print(f"  parameters: {s.params.to_json(s.options)}")
    print(f"  versions: {dict(meta.versions)}")
    return 0


def _describe(args: argparse.Namespace) -> int:
    entry = get_registry().entry("surrogate", args.surrogate)
    print(f"{entry.name}: {entry.component.summary}\n")
    print(entry.component.params.markdown())
    return 0

