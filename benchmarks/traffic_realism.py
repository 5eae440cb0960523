"""Procedural traffic against recorded traffic: NGSIM Lankershim against intersection / T-junction scenes, NGSIM
US-101 against straight-road scenes (docs/procedural.md, "Procedural traffic").

    python benchmarks/traffic_realism.py [--data ../shared/data/commonroad_ngsim] [--scenes 60] [--seed 0]
        [--driver-types cautious,normal,aggressive --out benchmarks/results/traffic_realism_driver_types.json]

Statistics (``surround_aug.traffic_statistics``, the same estimators on both): speed, longitudinal acceleration and
jerk (per vehicle-step), time headway, lane changes per vehicle-minute and the accepted gap at a lane change. For
each pair: medians (of |acceleration| and |jerk|), and the Wasserstein-1 distance between the two distributions
(``scipy.stats.wasserstein_distance``, in the statistic's unit). JSON to ``--out`` (default
``benchmarks/results/traffic_realism.json``) and one figure beside it (``traffic_realism.png``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np
from scipy.stats import wasserstein_distance

from surround_aug.io.load import load_scenes
from surround_aug.io.procedural import ProceduralConfig, generate_scene
from surround_aug.traffic_statistics import TrafficStatistics, traffic_statistics

#: (recorded folder, procedural map kinds) pairs.
PAIRS = {"lankershim": ("intersection", "tjunction"), "us101": ("straight",)}
#: statistic -> (unit, take the magnitude before the median).
STATISTICS = {
    "speed": ("m/s", False),
    "acceleration": ("m/s^2", True),
    "jerk": ("m/s^3", True),
    "headway": ("s", False),
    "accepted_gap": ("m", False),
}


def _median(values: np.ndarray, magnitude: bool) -> float | None:
    return float(np.median(np.abs(values) if magnitude else values)) if len(values) else None


def compare(recorded: TrafficStatistics, generated: TrafficStatistics) -> dict:
    """Per statistic: sample counts, medians and the Wasserstein distance; and both lane-change rates."""
    out = {}
    for name, (unit, magnitude) in STATISTICS.items():
        a, b = getattr(recorded, name), getattr(generated, name)
        out[name] = {
            "unit": unit,
            "median_of_abs" if magnitude else "median": {
                "recorded": _median(a, magnitude),
                "procedural": _median(b, magnitude),
            },
            "samples": {"recorded": len(a), "procedural": len(b)},
            "wasserstein": float(wasserstein_distance(a, b)) if len(a) and len(b) else None,
        }
    out["lane_changes_per_vehicle_minute"] = {
        "recorded": recorded.lane_change_rate,
        "procedural": generated.lane_change_rate,
        "counts": {"recorded": recorded.lane_changes, "procedural": generated.lane_changes},
    }
    return out


def _figure(pooled: dict[str, tuple[TrafficStatistics, TrafficStatistics]], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    ranges = {"speed": (0, 25), "acceleration": (-4, 4), "jerk": (-8, 8), "headway": (0, 10), "accepted_gap": (0, 100)}
    fig, axes = plt.subplots(len(pooled), len(STATISTICS), figsize=(3.0 * len(STATISTICS), 2.6 * len(pooled)))
    for r, (place, (recorded, generated)) in enumerate(pooled.items()):
        for c, (name, (unit, _)) in enumerate(STATISTICS.items()):
            ax = axes[r, c]
            bins = np.linspace(*ranges[name], 41)
            for data, label in ((getattr(recorded, name), f"NGSIM {place}"), (getattr(generated, name), "procedural")):
                if len(data):
                    ax.hist(np.clip(data, *ranges[name]), bins=bins, density=True, histtype="step", label=label)
            ax.set_xlabel(f"{name} ({unit})", fontsize=8)
            if c == 0:
                ax.set_ylabel(
                    f"{place}\nLC/veh-min {recorded.lane_change_rate:.2f} vs {generated.lane_change_rate:.2f}",
                    fontsize=8,
                )
            ax.tick_params(labelsize=7)
        axes[r, 0].legend(fontsize=7)
    fig.suptitle("traffic_realism.py: NGSIM against procedural traffic (density)", fontsize=10)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--data", type=Path, default=Path(__file__).resolve().parents[2] / "shared/data/commonroad_ngsim"
    )
    parser.add_argument("--scenes", type=int, default=60, help="procedural scenes per pair")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--duration", type=float, default=17.5, help="s per procedural scene")
    parser.add_argument(
        "--driver-types", default="", help="comma-separated driver types of the procedural cars (default: none)"
    )
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "traffic_realism.json")
    args = parser.parse_args()
    drivers = tuple(name.strip() for name in args.driver_types.split(",") if name.strip())
    if not args.data.is_dir():
        print(f"skipped: no NGSIM data at {args.data} (see ../shared/data/README.md)")
        return 0
    results, pooled = {}, {}
    for place, kinds in PAIRS.items():
        folder = args.data / place
        recorded_scenes = list(load_scenes([folder]))
        recorded = TrafficStatistics.pool([traffic_statistics(s) for s in recorded_scenes])
        config = ProceduralConfig(duration_s=args.duration, driver_types=drivers).with_kinds(kinds)
        generated = TrafficStatistics.pool(
            [traffic_statistics(generate_scene(args.seed, i, config)) for i in range(args.scenes)]
        )
        results[place] = {
            "recorded_scenes": len(recorded_scenes),
            "procedural_scenes": args.scenes,
            "procedural_kinds": list(kinds),
            **compare(recorded, generated),
        }
        pooled[place] = (recorded, generated)
    print("| pair | statistic | NGSIM median | procedural median | Wasserstein |\n|---|---|---|---|---|")
    for place, res in results.items():
        for name, (unit, magnitude) in STATISTICS.items():
            row = res[name]
            med = row["median_of_abs" if magnitude else "median"]
            fmt = lambda x: "n/a" if x is None else f"{x:.2f}"  # noqa: E731
            label = f"|{name}|" if magnitude else name
            print(
                f"| {place} | {label} ({unit}) | {fmt(med['recorded'])} | {fmt(med['procedural'])} | "
                f"{fmt(row['wasserstein'])} |"
            )
        lc = res["lane_changes_per_vehicle_minute"]
        print(f"| {place} | lane changes / vehicle-minute | {lc['recorded']:.2f} | {lc['procedural']:.2f} | |")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()}, "pairs": results}, indent=1))
    _figure(pooled, args.out.with_suffix(".png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
