"""Procedural generation speed: scenes/s of ``generate_scene`` on one core, median of several runs.

Wall-clock and CPU time (CPU time is the robust number on a shared machine). Default config, the same with
sensor-like noise, and the held-out closed-loop split's config (every situation, 17.5 s scenes, 1 m shoulders:
``docs/procedural.md``), side by side in one run (map variants are cached after the warm-up, so a run measures
placement, simulation and assembly).
``--against REV [REV ...]`` also times the default config at other commits (each checked out in a temporary git
worktree, run in its own process) interleaved with this tree, round by round, so a regression is a ratio measured
side by side on one machine, not two numbers from two sessions (which may not run on the same hardware).
Run: ``python benchmarks/procedural_generation.py [--scenes 200] [--runs 5] [--duration 12] [--against REV ...]
[--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from surround_aug.io.procedural import NoiseConfig, ProceduralConfig, generate_scene
from surround_aug.io.procedural.manifest import split_generator

ROOT = Path(__file__).resolve().parents[1]
SPLIT = ROOT / "examples" / "splits" / "procedural_hard.yaml"
#: One timed run in a tree given as argv[1]: CPU seconds for scenes 0 .. n - 1 of seed ``run`` (default config).
_TIMED_RUN = """
import sys, time
sys.path.insert(0, sys.argv[1])
from surround_aug.io.procedural import ProceduralConfig, generate_scene
n, duration, run = int(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4])
config = ProceduralConfig(duration_s=duration)
for i in range(20):
    generate_scene(1000, i, config)  # warm the map cache
start = time.process_time()
for i in range(n):
    generate_scene(run, i, config)
print(time.process_time() - start)
"""


def against_commits(revs: list[str], n: int, runs: int, duration: float) -> dict[str, dict]:
    """CPU scenes/s of the default config in this tree and at each of ``revs``, interleaved run by run."""
    trees = {"this tree": ROOT}
    with tempfile.TemporaryDirectory() as tmp:
        for rev in revs:
            path = Path(tmp) / rev.replace("/", "_")
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(path), rev], check=True)
            trees[rev] = path
        try:
            seconds: dict[str, list[float]] = {name: [] for name in trees}
            for run in range(runs):
                for name, tree in trees.items():
                    out = subprocess.run(
                        [sys.executable, "-c", _TIMED_RUN, str(tree), str(n), str(duration), str(run)],
                        check=True,
                        capture_output=True,
                        text=True,
                        env={**os.environ, "OMP_NUM_THREADS": "1"},
                    )
                    seconds[name].append(float(out.stdout.split()[-1]))
        finally:
            for rev in revs:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(trees[rev])], check=False)
    base = float(np.median(seconds["this tree"]))
    return {
        name: {
            "cpu_scenes_per_s_median": float(n / np.median(s)),
            "cpu_s_runs": s,
            "this_tree_over_it": float(np.median(s) / base),
        }
        for name, s in seconds.items()
    }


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
    parser.add_argument("--against", nargs="*", default=[], help="commits to time side by side (default config)")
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
    if args.against:
        payload["against"] = against_commits(args.against, args.scenes, args.runs, args.duration)
        for name, row in payload["against"].items():
            print(
                f"{name:10s} {row['cpu_scenes_per_s_median']:7.1f} CPU scenes/s (default config, interleaved); "
                f"this tree {row['this_tree_over_it']:.2f}x as fast"
            )
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(payload, indent=2))
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
