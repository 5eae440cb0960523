"""Monte Carlo precision of the report's paired bootstrap CI: the spread of a CI bound over generators.

For one comparison of a finished experiment folder (a variant against the baseline at one size), the 95 % CI's
lower and upper bounds are recomputed with ``--generators`` different generators at 2,000 and at 20,000
resamples (the report's default); the script prints each bound's standard deviation over the generators (score
points, x100) and their ratio, and writes JSON. Run::

    python benchmarks/bootstrap_precision.py runs/table1 --variant per_scene_disp_ttc --size 1000
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from planners.experiments.report import load_cells
from planners.experiments.statistics import paired_bootstrap


def bound_spread(variant: dict, baseline: dict, resamples: int, generators: int) -> dict[str, float]:
    """Standard deviation (x100) of the CI's low and high bound over ``generators`` seeds."""
    diffs = [
        paired_bootstrap(variant, baseline, num_resamples=resamples, rng=np.random.default_rng(k))
        for k in range(generators)
    ]
    low = np.asarray([d.low for d in diffs]) * 100
    high = np.asarray([d.high for d in diffs]) * 100
    return {"low_mean": float(low.mean()), "low_sd": float(low.std()), "high_sd": float(high.std())}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folder", type=Path, help="an experiment folder with finished cells")
    p.add_argument("--variant", required=True)
    p.add_argument("--baseline", default="baseline")
    p.add_argument("--size", type=int, default=None, help="the size axis to compare at (if the grid has one)")
    p.add_argument("--generators", type=int, default=20)
    p.add_argument("--out", type=Path, default=Path("benchmarks/results/bootstrap_precision.json"))
    args = p.parse_args(argv)
    if not args.folder.is_dir():
        print(f"skipped: {args.folder} does not exist (run its grid first)")
        return 0
    cells = [c for c in load_cells(args.folder) if args.size is None or c["axes"].get("size") == args.size]

    def by_seed(name: str) -> dict:
        return {c["axes"].get("seed", 0): c["scenario_scores"] for c in cells if c["variant"] == name}

    variant, baseline = by_seed(args.variant), by_seed(args.baseline)
    if not variant or not baseline:
        print(f"{args.folder}: no finished cells of {args.variant!r} and {args.baseline!r}", file=sys.stderr)
        return 1
    spread = {n: bound_spread(variant, baseline, n, args.generators) for n in (2_000, 20_000)}
    ratio = spread[2_000]["low_sd"] / spread[20_000]["low_sd"]
    for n, s in spread.items():
        print(
            f"{n:>6} resamples: low bound {s['low_mean']:+.2f}, SD {s['low_sd']:.3f}; high bound SD {s['high_sd']:.3f}"
        )
    print(f"SD ratio 2,000 / 20,000 resamples (low bound): {ratio:.2f} (sqrt(10) = 3.16 expected)")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(
        json.dumps(
            {
                "folder": str(args.folder),
                "variant": args.variant,
                "baseline": args.baseline,
                "size": args.size,
                "generators": args.generators,
                "seeds": len(variant),
                "spread": {str(k): v for k, v in spread.items()},
                "low_sd_ratio": ratio,
            },
            indent=1,
        )
        + "\n"
    )
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
