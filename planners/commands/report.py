"""`surround-aug report DIR`: tables and figures from an experiment folder."""

from __future__ import annotations

import argparse
from pathlib import Path


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", type=Path, help="an experiment folder written by `surround-aug experiment`")
    parser.add_argument("--baseline", default="baseline", help="the variant others are compared with")
    parser.add_argument("--out", type=Path, default=None, help="where the report goes (default: the folder itself)")


def run(args: argparse.Namespace) -> int:
    from planners.experiments.report import build_report

    path = build_report(args.folder, args.baseline, args.out)
    print(path.read_text())
    print(f"wrote {path}")
    return 0
