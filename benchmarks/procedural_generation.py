"""Procedural generation speed: scenes/s of ``generate_scene`` on one core, median of several runs.

Wall-clock and CPU time (CPU time is the robust number on a shared machine). Default config, the same with
sensor-like noise, and the held-out closed-loop split's config (every situation, 17.5 s scenes, 1 m shoulders:
``docs/procedural.md``), side by side in one run (map variants are cached after the warm-up, so a run measures
placement, simulation and assembly).
Run: ``python benchmarks/procedural_generation.py [--scenes 200] [--runs 5] [--duration 12] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import time
from pathlib import Path

import numpy as np

from surround_aug.io.procedural import NoiseConfig, ProceduralConfig, generate_scene
from surround_aug.io.procedural.manifest import split_generator

SPLIT = Path(__file__).resolve().parents[1] / "examples" / "splits" / "procedural_hard.yaml"


def time_run(n: int, seed: int, config: ProceduralConfig) -> tuple[float, float]:
    """Wall-clock and CPU (process) seconds to generate scenes ``0 .. n - 1`` of ``seed``."""
    wall, cpu = time.perf_counter(), time.process_time()
    for i in range(n):
        generate_scene(seed, i, config)
    return time.perf_counter() - wall, time.process_time() - cpu


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=200, help="scenes per run")
    parser.add_argument("--runs", type=int, default=5, help="timed runs (median reported)")
    parser.add_argument("--duration", type=float, default=12.0, help="scene length (s)")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "procedural_generation.json"))
    args = parser.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    results = {}
    for label, config in (
        ("default", ProceduralConfig(duration_s=args.duration)),
        ("noise", ProceduralConfig(duration_s=args.duration, noise=NoiseConfig.sensor_like())),
        ("split", split_generator(SPLIT)[2]),  # the config in the shipped hard split's meta.generator
    ):
        time_run(20, 1000, config)  # warm the map cache
        runs = [time_run(args.scenes, run, config) for run in range(args.runs)]
        wall = np.median([w for w, _ in runs])
        cpu = np.median([c for _, c in runs])
        results[label] = {
            "scenes_per_s_median": float(args.scenes / wall),
            "cpu_scenes_per_s_median": float(args.scenes / cpu),
            "scenes_per_s_runs": [args.scenes / w for w, _ in runs],
            "ms_per_scene_median": float(1e3 * wall / args.scenes),
        }
        print(
            f"{label:8s} {args.scenes / wall:7.1f} scenes/s wall, {args.scenes / cpu:7.1f} scenes/s CPU "
            f"(median of {args.runs} runs x {args.scenes} scenes, {1e3 * wall / args.scenes:.2f} ms/scene, "
            f"{config.duration_s:g} s scenes)"
        )
    ratio = results["default"]["scenes_per_s_median"] / results["noise"]["scenes_per_s_median"]
    print(f"default / noise speed ratio: {ratio:.2f}")
    payload = {
        "benchmark": "procedural_generation",
        "scenes": args.scenes,
        "runs": args.runs,
        "duration_s": args.duration,
        "machine": platform.processor() or platform.machine(),
        "load_average_1min": os.getloadavg()[0],
        "results": results,
        "default_over_noise": ratio,
    }
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(payload, indent=2))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
