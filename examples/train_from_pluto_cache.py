"""A PLUTO feature cache -> SurroundAugDataset with PlutoFeatureTransform -> ``surround-aug fit``.

A PLUTO user already has a feature cache (``<cache>/<log>/<scenario type>/<token>/{feature,trajectory}.gz``, written
by PLUTO's ``cache`` step). This script shows both ways to train on it with surrounding-vehicle augmentation:

1. the drop-in: ``SurroundAugDataset(PlutoCacheDataset(cache), transform=PlutoFeatureTransform())`` yields, per
   item, the same dict of arrays PLUTO's feature builder writes (``feature.gz``'s ``data``), reframed on the drawn
   surrounding vehicle, for PLUTO's own collate and model;
2. the project's trainer on the same cache: ``surround-aug fit --data.source pluto_cache --data.paths [CACHE]``.

Without ``--cache`` it first writes a small cache from procedural scenes (one log per scene) with the project's
writer, which produces PLUTO's keys, dtypes and causal labels (docs/data.md). A cache entry is the original ego's
crop (its 48 nearest agents, 120 m of map): what a drawn vehicle sees of it is in docs/data.md.

    python examples/train_from_pluto_cache.py [--cache DIR]   # 16 scenes, 2 epochs (a few minutes on one core)
    python examples/train_from_pluto_cache.py --smoke         # 8 scenes, 1 epoch, 2 batches (CI)
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from planners.features.pluto_cache_writer import PlutoFeatureTransform, write_samples
from surround_aug import PerScene, SampleWindow, SceneSampleDataset, SurroundAugDataset
from surround_aug.io.pluto_cache import PlutoCacheDataset
from surround_aug.io.procedural import generate_scene
from surround_aug.selection import FilterConfig

CONFIG = Path(__file__).resolve().parent / "configs" / "per_scene_disp_ttc.yaml"


def write_demo_cache(root: Path, num_scenes: int) -> int:
    """``num_scenes`` procedural scenes as a PLUTO cache under ``root`` (windows of 21 + 80 steps every 2 s, one log
    per scene); returns the number of entries."""
    windows = SampleWindow(history_steps=21, future_steps=80, stride=20)
    entries = 0
    for i in range(num_scenes):
        scene = generate_scene(0, i)
        samples = SceneSampleDataset([scene], windows)
        entries += len(write_samples(root, [samples[j] for j in range(len(samples))], f"demo-log-{i}", "procedural"))
    return entries


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, default=None, help="an existing PLUTO feature cache (default: a demo)")
    parser.add_argument("--num-scenes", type=int, default=16, help="procedural scenes of the demo cache")
    parser.add_argument("--epochs", type=int, default=2)
    parser.add_argument("--smoke", action="store_true", help="8 scenes, 1 epoch, 2 training batches (CI)")
    args = parser.parse_args()
    num_scenes, epochs, batches = (8, 1, 2) if args.smoke else (args.num_scenes, args.epochs, None)
    with tempfile.TemporaryDirectory() as tmp:
        cache = args.cache
        if cache is None:
            cache = Path(tmp) / "pluto_cache"
            print(f"wrote {write_demo_cache(cache, num_scenes)} cache entries of {num_scenes} scenes to {cache}")

        # 1. The drop-in: PLUTO's feature dict per item, reframed on the drawn surrounding vehicle.
        dataset = SurroundAugDataset(
            PlutoCacheDataset(cache),
            policy=PerScene(n_s=1, tau=0.5),
            filters=FilterConfig.parse("disp,ttc"),
            seed=0,
            transform=PlutoFeatureTransform(),
        )
        print(dataset.report())
        drawn = next((i for i in range(len(dataset)) if dataset.describe(i)[1] != 0), None)
        if drawn is None:
            raise SystemExit(f"{cache}: no surrounding vehicle passed the selection and the filters")
        item = dataset[drawn]
        agents = item["agent"]["position"]
        print(
            f"item {drawn}: PLUTO's feature dict ({', '.join(sorted(item))}); agent.position {agents.shape} "
            f"{agents.dtype}, ego row at the origin: {np.allclose(agents[0, 20], 0.0, atol=1e-6)}"
        )

        # 2. The project's trainer on the same cache (CIL, the collision loss, per-scene augmentation with Disp+TTC).
        command = [
            sys.executable,
            "-m",
            "surround_aug.cli",
            "fit",
            "--config",
            str(CONFIG),
            "--data.source",
            "pluto_cache",
            "--data.paths",
            f"[{cache}]",
            "--data.val_fraction",
            "0.25",
            "--data.test_fraction",
            "0.0",
            "--trainer.max_epochs",
            str(epochs),
            "--trainer.logger",
            "false",
            "--trainer.default_root_dir",
            str(Path(tmp) / "fit"),
        ]
        if batches is not None:
            command += ["--trainer.limit_train_batches", str(batches), "--trainer.limit_val_batches", "1"]
        print("surround-aug " + " ".join(command[3:]))
        subprocess.run(command, check=True)
        print(f"trained {epochs} epoch(s) on {cache}")


if __name__ == "__main__":
    main()
