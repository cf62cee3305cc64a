"""The ``famsec reproduce`` subcommand."""

from __future__ import annotations

import argparse
import sys

from famsec_core.cli.helpers import add_workers_arguments, execution, parse_int
from famsec_core.cli.paths import output_path, store_folder
from famsec_core.extras import missing_modules

from .presets import EXPERIMENTS, PRESETS

__all__ = ["HELP", "add_parser", "run"]

HELP = "reproduce the paper's experiments: data, figures, a report and rerun traces"


def add_parser(p: argparse.ArgumentParser) -> None:
    p.add_argument("experiments", nargs="*", default=["all"], metavar="EXPERIMENT",
                   help=f"which to run: {', '.join(EXPERIMENTS)} or all (default: all)")
    p.add_argument("--preset", default="quick",
                   help=f"{' | '.join(PRESETS)} (default quick: one to two minutes; paper: the "
                   "paper's 250 episodes per setting)")
    p.add_argument("--out", default="famsec-results", type=output_path, metavar="DIR",
                   help="output folder (default: famsec-results)")
    add_workers_arguments(p, "worker processes (default: the CPU count)")
    p.add_argument("--seed", default="0", metavar="S", help="run seed (default 0)")
    p.add_argument("--rerun", default=None, type=output_path, metavar="FILE",
                   help="also write a rerun recording (open it with `rerun FILE`)")
    p.add_argument("--store", default=None, type=store_folder, metavar="DIR",
                   help="result store folder (default: $FAMSEC_STORE or the user cache)")
    p.add_argument("--surrogate", default=None, metavar="NAME",
                   help="surrogate for experiments 3 and 4 (default gp; also mlp, xgboost)")
    p.add_argument("--quiet", action="store_true", help="no progress bars, summary only")


def run(args: argparse.Namespace) -> int:
    from .experiments import check_request, reproduce
    from .tables import comparison_table

    missing = missing_modules("figures")
    if missing:
        print(f"famsec: note: no figures will be drawn: {', '.join(missing)} is not "
              "installed (pip install 'famsec[figures]')", file=sys.stderr)
    seed = parse_int(args.seed, "--seed")
    # Every value checked before a cluster is started or reached (reproduce checks again).
    check_request(args.experiments, args.preset, args.out, None, args.rerun,
                  surrogate=args.surrogate, seed=seed)
    with execution(args) as where:
        result = reproduce(args.experiments, preset_name=args.preset, out=args.out,
                           workers=where.workers, scheduler=where.client, seed=seed,
                           rerun=args.rerun, quiet=args.quiet, store=args.store,
                           surrogate=args.surrogate)
    print(comparison_table(result), file=sys.stdout)
    return 0
