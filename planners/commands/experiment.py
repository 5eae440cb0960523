"""Run a resumable grid of fit + closed-loop test cells (`surround-aug experiment CONFIG --out DIR`)."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("config", type=Path, help="grid YAML (see examples/experiments/)")
    parser.add_argument("--out", type=Path, required=True, help="experiment folder; finished cells are skipped")
    parser.add_argument("--jobs", type=int, default=1, help="cells run at once, each in its own process")
    parser.add_argument("--only", nargs="*", default=None, help="run only these cell ids")
    parser.add_argument(
        "--reuse",
        type=Path,
        nargs="*",
        default=[],
        help="experiment folders whose finished cells with the same settings and test set are copied, not rerun",
    )
    parser.add_argument("--list", action="store_true", help="list the cells and their state, run nothing")


def run(args: argparse.Namespace) -> int:
    from planners.experiments.grid import load_grid, validate_grid
    from planners.experiments.runner import is_done, run_grid
    from surround_aug.commands.usage import usage_error

    try:
        grid = load_grid(args.config)
        validate_grid(grid)  # before anything runs, --list included
    except ValueError as err:
        usage_error("experiment", str(err))
    unknown = sorted(set(args.only or ()) - {c.cell_id for c in grid.cells})
    if unknown:
        usage_error("experiment", f"--only names no cell of {args.config}: {unknown}")
    if args.list:
        for cell in grid.cells:
            state = "done" if is_done(args.out / "cells" / cell.cell_id) else "todo"
            print(f"{state:5s} {cell.cell_id}")
        return 0
    status = run_grid(grid, args.out, jobs=args.jobs, only=args.only, reuse=args.reuse)
    failed = {k: v for k, v in status.items() if v.startswith(("failed", "busy"))}
    print(
        f"{grid.name}: {sum(v == 'done' for v in status.values())} run, "
        f"{sum(v == 'skipped' for v in status.values())} skipped, "
        f"{sum(v == 'reused' for v in status.values())} reused, {len(failed)} failed or busy"
    )
    for k, v in failed.items():
        print(f"  {k}: {v}")
    return 1 if failed else 0
