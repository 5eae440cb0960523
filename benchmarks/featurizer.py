"""Featurizer speed: median ms per sample of ``PlutoFeaturizer`` (and of a contrastive item, and of collate).

Samples: procedural scenes (2 s + 8 s windows, expert ego) and, when ``--data`` holds them, CommonRoad NGSIM
scenes (2 s + 3 s windows: most NGSIM scenes are shorter than 10 s). Samples are re-centred on the ego before
timing (the dataset does that in its workers), so the numbers are the featurizer alone.
The drivable-area SDF (cost map of the collision loss) is timed alone, at 100 x 100 px / 1 m (the default)
and at PLUTO's 600 x 600 px / 0.2 m, and the featurizer and the contrastive item are timed again with the 100 px
cost map on (the training default): the ratio of a contrastive item to one featurization is CIL's loader cost.
Run: ``python benchmarks/featurizer.py [--scenes 12] [--repeats 5] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

from planners.collate import collate
from planners.features import NoReferenceLineError, PlutoFeatureConfig, PlutoFeaturizer
from planners.features.cost_map import drivable_sdf
from planners.features.pluto import ego_centred
from planners.pluto.contrastive import ContrastiveAugmenter, contrastive_features
from surround_aug.datatypes import SampleWindow
from surround_aug.io.commonroad import load_commonroad
from surround_aug.io.procedural.generator import generate_scene
from surround_aug.windows import make_sample, sample_steps


def samples_of(scenes, window: SampleWindow, per_scene: int):
    out = []
    for scene in scenes:
        steps = sample_steps(scene, window)
        for step in steps[:: max(1, len(steps) // per_scene)][:per_scene]:
            out.append(ego_centred(make_sample(scene, int(step), window)))
    return out


def median_ms(fn, items, repeats: int) -> tuple[float, int]:
    times, skipped = [], 0
    for item in items:
        for _ in range(repeats):
            t0 = time.perf_counter()
            try:
                fn(item)
            except NoReferenceLineError:
                skipped += 1
                break
            times.append(time.perf_counter() - t0)
    return float(np.median(times) * 1e3), skipped


def measure(name: str, samples, repeats: int) -> dict:
    featurizer, augmenter = PlutoFeaturizer(), ContrastiveAugmenter()
    feat_ms, skipped = median_ms(featurizer, samples, repeats)
    rng = np.random.default_rng(0)
    contrastive_ms, _ = median_ms(lambda s: contrastive_features(s, featurizer, augmenter, rng), samples, 1)
    items = []
    for s in samples:
        try:
            items.append(featurizer(s))
        except NoReferenceLineError:
            continue
    batch = (items * 32)[:32]
    t0 = time.perf_counter()
    for _ in range(repeats):
        collate(batch)
    collate_ms = (time.perf_counter() - t0) / repeats * 1e3
    sdf_100_ms, _ = median_ms(lambda s: drivable_sdf(s.map, 100, 1.0), samples, repeats)
    sdf_600_ms, _ = median_ms(lambda s: drivable_sdf(s.map, 600, 0.2), samples[: max(1, len(samples) // 3)], 1)
    with_map = PlutoFeaturizer(PlutoFeatureConfig(cost_map_size=100, cost_map_resolution=1.0))
    feat_map_ms, _ = median_ms(with_map, samples, repeats)
    rng = np.random.default_rng(0)
    contrastive_map_ms, _ = median_ms(lambda s: contrastive_features(s, with_map, augmenter, rng), samples, 1)
    sizes = np.asarray([(f.num_agents, f.num_polygons, f.num_reference_lines) for f in items])
    row = {
        "samples": len(samples),
        "skipped_no_reference_line": skipped,
        "featurize_median_ms": round(feat_ms, 3),
        "contrastive_item_median_ms": round(contrastive_ms, 3),
        "collate_batch32_ms": round(collate_ms, 3),
        "cost_map_100px_1m_median_ms": round(sdf_100_ms, 3),
        "cost_map_600px_0.2m_median_ms": round(sdf_600_ms, 3),
        "featurize_with_cost_map_median_ms": round(feat_map_ms, 3),
        "contrastive_item_with_cost_map_median_ms": round(contrastive_map_ms, 3),
        "median_agents": float(np.median(sizes[:, 0])),
        "median_polygons": float(np.median(sizes[:, 1])),
        "median_reference_lines": float(np.median(sizes[:, 2])),
    }
    print(f"{name:>10}: {row}")
    return row


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=12, help="scenes per source")
    parser.add_argument("--per-scene", type=int, default=3, help="samples per scene")
    parser.add_argument("--repeats", type=int, default=5, help="timed runs per sample")
    parser.add_argument("--data", type=Path, default=Path(__file__).resolve().parents[1] / ".." / "shared" / "data")
    parser.add_argument("--out", type=Path, default=Path(__file__).resolve().parent / "results" / "featurizer.json")
    args = parser.parse_args(argv)
    results = {}
    procedural = [generate_scene(0, i) for i in range(args.scenes)]
    results["procedural"] = measure(
        "procedural", samples_of(procedural, SampleWindow(21, 80), args.per_scene), args.repeats
    )
    files = sorted((args.data / "commonroad_ngsim").glob("*/*.xml.gz"))
    if files:
        pick = files[:: max(1, len(files) // args.scenes)][: args.scenes]
        scenes = [load_commonroad(p) for p in pick]
        results["ngsim"] = measure("ngsim", samples_of(scenes, SampleWindow(21, 30), args.per_scene), args.repeats)
    else:
        print(f"no NGSIM data under {args.data}; procedural only", file=sys.stderr)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"benchmark": "featurizer", "results": results}, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
