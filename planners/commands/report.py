"""Build tables and figures from an experiment folder (`surround-aug report DIR`)."""

from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("folder", type=Path, help="an experiment folder written by `surround-aug experiment`")
    parser.add_argument("--baseline", default="baseline", help="the variant others are compared with")
    parser.add_argument("--out", type=Path, default=None, help="where the report goes (default: the folder itself)")
    parser.add_argument(
        "--baseline-at",
        nargs="+",
        default=None,
        metavar="AXIS=VALUE",
        help="pair every row with the baseline at these axes (same seed), e.g. size=10000",
    )


def parse_axes(pairs: list[str] | None) -> dict[str, Any] | None:
    """``["size=10000"]`` -> ``{"size": 10000}`` (values read as YAML scalars); None for None."""
    if pairs is None:
        return None
    import yaml

    axes: dict[str, Any] = {}
    for pair in pairs:
        name, sep, value = pair.partition("=")
        if not sep or not name or not value:
            raise SystemExit(f"--baseline-at: {pair!r} is not AXIS=VALUE")
        axes[name] = yaml.safe_load(value)
    return axes


def run(args: argparse.Namespace) -> int:
    from planners.experiments.report import build_report

    path = build_report(args.folder, args.baseline, args.out, parse_axes(args.baseline_at))
    print(path.read_text())
    print(f"wrote {path}")
    return 0
