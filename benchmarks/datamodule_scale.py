"""DrivingDataModule past RAM: a scene cache read lazily, against the same scenes held in memory.

    python benchmarks/datamodule_scale.py --scenes 20000 --cache runs/scale_cache   # the issue's figures
    python benchmarks/datamodule_scale.py --scenes 200 --compare-scenes 100 --batches 5  # a small check

1. Writes ``--scenes`` procedural scenes (seed 0) to a scene cache under ``--cache`` (kept: a rerun reuses it).
2. A fresh process builds ``DrivingDataModule(source="cache")`` with the augmentation on (per-scene, CIL) and an
   empty index cache, and trains on ``--batches`` batches of its loader (1 worker): the cold start (listing and
   selection index built), its peak RSS (the process and its loader worker).
3. Another fresh process does the same with the listing and the index cached: the seconds to the first batch and
   the peak RSS (the issue's goals: <= 60 s, <= 2 GiB).
4. Loader throughput on the first ``--compare-scenes`` scenes: lazy (the scene cache) against in memory
   (``source="procedural"``, the same scenes and items, in an epoch order of the same seed). **The ratio (goal
   >= 0.95)**: one fresh process holds both loaders without workers (so the time of a batch is its loading, which
   no prefetch hides) and draws ``--batches`` batches from each in alternating chunks of ``--chunk`` batches (the
   order swapped every chunk), so both sides see the same load of a shared machine; median items/s of the chunks,
   lazy / memory (and the median of the ratios of the chunks taken in pairs). Then ``--rounds`` rounds of separate
   fresh processes with the training configs' one worker per side, ``--batches`` batches after the first, as a
   training run loads them (their spread on a shared host is wide: a check that the worker adds nothing to the
   gap, not the goal's figure). ``--shuffle-scene-window K`` orders every side by the DataModule's scene window
   (runs of K scenes, each scene read once per epoch where K <= the scene cache's 8).

Writes JSON to ``--out`` (default ``benchmarks/results/datamodule_scale.json``); medians over ``--rounds``.
"""

from __future__ import annotations

import argparse
import gc
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
#: the planner grid's data settings (examples/experiments/planner.yaml), CIL and the per-scene augmentation on
DATA = dict(
    stride=100, val_fraction=0.0, test_fraction=0.0, batch_size=32, num_workers=1, augment=True, contrastive=True,
    max_agents=16, max_polygons=32, points_per_polyline=11, ref_line_spacing=2.0, max_ref_points=60, max_ref_lines=4,
    cost_map_size=100,
)  # fmt: skip


def write_cache(folder: Path, scenes: int) -> float:
    """Seconds to generate and write ``scenes`` procedural scenes (0 where the cache already holds them; a cache of
    an older format version is rewritten in place: the same scenes, read and written again)."""
    from surround_aug.io.procedural.generator import generate_scenes
    from surround_aug.io.scene_cache import FORMAT_VERSION, SUFFIX, read_scene, write_scene, write_scenes

    files = sorted(folder.glob(f"*{SUFFIX}"))
    start = time.perf_counter()
    if len(files) == scenes:
        with np.load(files[0]) as archive:
            version = json.loads(bytes(archive["__header__"]).decode("utf-8"))["version"]
        if version == FORMAT_VERSION:
            return 0.0
        for path in files:
            write_scene(read_scene(path), path)
        return time.perf_counter() - start
    folder.mkdir(parents=True, exist_ok=True)
    write_scenes(generate_scenes(scenes, 0), folder)  # scenes are generated and written one at a time
    return time.perf_counter() - start


def _peak_rss_gib() -> dict[str, float]:
    own = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 2**20  # KiB -> GiB
    children = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 2**20
    return {"process": own, "largest_worker": children}


def run_once(source: str, where: str, batches: int, index_dir: str, scene_window: int = 0) -> dict:
    """In this process: build the DataModule, time setup and the first batch, then ``batches`` more
    (``scene_window``: ``shuffle_scene_window``)."""
    import torch

    from planners.datamodule import DrivingDataModule

    torch.set_num_threads(1)
    start = time.perf_counter()
    if source == "cache":
        data = DrivingDataModule(
            source="cache", paths=[where], index_cache_dir=index_dir, shuffle_scene_window=scene_window, **DATA
        )
    else:
        data = DrivingDataModule(
            source="procedural", num_scenes=int(where), index_cache=False, shuffle_scene_window=scene_window, **DATA
        )
    data.setup("fit")
    setup_s = time.perf_counter() - start
    loader = iter(data.train_dataloader())
    next(loader)
    first_s = time.perf_counter() - start
    t0, items = time.perf_counter(), 0
    for _ in range(batches):
        batch = next(loader, None)
        if batch is None:
            break
        items += batch.batch_size
    steady = time.perf_counter() - t0
    del loader  # shuts the worker down and joins it, so its peak RSS is in RUSAGE_CHILDREN
    gc.collect()
    return {
        "setup_s": setup_s,
        "first_batch_s": first_s,
        "items_per_s": items / steady if steady > 0 else float("nan"),
        "train_items": len(data.datasets["train"]),
        "peak_rss_gib": _peak_rss_gib(),
    }


def interleaved(subset: str, scenes: int, index_dir: str, batches: int, chunk: int, scene_window: int) -> dict:
    """In this process: the lazy (``subset``, a scene cache) and the in-memory (``scenes`` procedural scenes) training
    loaders, without workers, ``batches`` batches each after a first one, in alternating chunks of ``chunk``
    batches: items/s of every chunk per side."""
    import torch

    from planners.datamodule import DrivingDataModule

    torch.set_num_threads(1)
    settings = {**DATA, "num_workers": 0, "shuffle_scene_window": scene_window}
    modules = {
        "cache": DrivingDataModule(source="cache", paths=[subset], index_cache_dir=index_dir, **settings),
        "memory": DrivingDataModule(source="procedural", num_scenes=scenes, index_cache=False, **settings),
    }
    loaders = {}
    for side, data in modules.items():
        data.setup("fit")
        loaders[side] = data.train_dataloader()
    lengths = {side: len(data.datasets["train"]) for side, data in modules.items()}
    if lengths["cache"] != lengths["memory"]:
        raise RuntimeError(f"the two sides hold different items: {lengths}")
    iterators = {side: iter(loader) for side, loader in loaders.items()}

    def draw(side: str) -> int:
        batch = next(iterators[side], None)
        if batch is None:  # the end of an epoch: the next one
            iterators[side] = iter(loaders[side])
            batch = next(iterators[side])
        return batch.batch_size

    for side in loaders:
        draw(side)  # first batches (the scene caches' and featurizer's first use) are not timed
    rates: dict[str, list[float]] = {side: [] for side in loaders}
    sides = list(loaders)
    for c in range(max(1, batches // chunk)):
        for side in sides if c % 2 == 0 else sides[::-1]:
            start, items = time.perf_counter(), 0
            for _ in range(chunk):
                items += draw(side)
            rates[side].append(items / (time.perf_counter() - start))
    return {"items_per_s": rates, "train_items": lengths["cache"]}


def _subprocess(source: str, where: str, batches: int, index_dir: str, scene_window: int = 0) -> dict:
    out = Path(tempfile.mkstemp(suffix=".json")[1])
    argv = [sys.executable, __file__, "--child", source, where, str(batches), index_dir, str(out), str(scene_window)]
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    subprocess.run(argv, check=True, env=env)
    result = json.loads(out.read_text())
    out.unlink()
    return result


def main() -> None:
    if len(sys.argv) > 1 and sys.argv[1] == "--child-interleaved":
        subset, scenes, index_dir, batches, chunk, scene_window, out = sys.argv[2:9]
        result = interleaved(subset, int(scenes), index_dir, int(batches), int(chunk), int(scene_window))
        Path(out).write_text(json.dumps(result))
        return
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        source, where, batches, index_dir, out, scene_window = sys.argv[2:8]
        Path(out).write_text(json.dumps(run_once(source, where, int(batches), index_dir, int(scene_window))))
        return
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=20000)
    parser.add_argument("--cache", type=Path, default=ROOT / "runs" / "scale_cache")
    parser.add_argument("--compare-scenes", type=int, default=1000)
    parser.add_argument("--batches", type=int, default=50)
    parser.add_argument("--chunk", type=int, default=2, help="batches per chunk of the interleaved comparison")
    parser.add_argument("--rounds", type=int, default=3, help="rounds of separate one-worker processes (0: none)")
    parser.add_argument(
        "--shuffle-scene-window",
        type=int,
        default=0,
        help="the DataModule's shuffle_scene_window on every side (0: items in a random order)",
    )
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "datamodule_scale.json")
    args = parser.parse_args()

    cache = args.cache / f"scenes{args.scenes}"
    write_s = write_cache(cache, args.scenes)
    index_dir = tempfile.mkdtemp(prefix="scale-index-")  # empty: the cold run builds listing and index
    window = args.shuffle_scene_window
    cold = _subprocess("cache", str(cache), args.batches, index_dir, window)
    warm = _subprocess("cache", str(cache), args.batches, index_dir, window)
    print(f"{args.scenes} scenes: cold first batch {cold['first_batch_s']:.1f} s, warm {warm['first_batch_s']:.1f} s;"
          f" peak RSS {warm['peak_rss_gib']}")  # fmt: skip

    # the first compare-scenes scenes in a folder of their own (links), against the same scenes in memory
    subset = Path(tempfile.mkdtemp(prefix="scale-subset-"))
    for path in sorted(cache.glob("*.scene.npz"), key=lambda p: int(p.name.split("-i")[-1].split(".")[0]))[
        : args.compare_scenes
    ]:
        (subset / path.name).symlink_to(path.resolve())
    sub_index = tempfile.mkdtemp(prefix="scale-subindex-")
    _subprocess("cache", str(subset), 1, sub_index)  # build the subset's listing and index once
    out = Path(tempfile.mkstemp(suffix=".json")[1])
    argv = [sys.executable, __file__, "--child-interleaved", str(subset), str(args.compare_scenes), sub_index]
    argv += [str(args.batches), str(args.chunk), str(window), str(out)]
    subprocess.run(argv, check=True, env={**os.environ, "PYTHONPATH": str(ROOT)})
    chunks = json.loads(out.read_text())["items_per_s"]
    out.unlink()
    ratio = statistics.median(chunks["cache"]) / statistics.median(chunks["memory"])
    paired = statistics.median(a / b for a, b in zip(chunks["cache"], chunks["memory"], strict=True))
    print(f"loader on {args.compare_scenes} scenes, interleaved in one process: lazy "
          f"{statistics.median(chunks['cache']):.1f} items/s, in memory {statistics.median(chunks['memory']):.1f}, "
          f"ratio {ratio:.3f} (paired chunks {paired:.3f}; goal >= 0.95)")  # fmt: skip
    lazy, memory = [], []
    for r in range(args.rounds):
        for side in ("cache", "memory") if r % 2 == 0 else ("memory", "cache"):
            if side == "cache":
                lazy.append(_subprocess("cache", str(subset), args.batches, sub_index, window)["items_per_s"])
            else:
                memory.append(
                    _subprocess("procedural", str(args.compare_scenes), args.batches, "", window)["items_per_s"]
                )
    rounds_ratio = statistics.median(lazy) / statistics.median(memory) if args.rounds else None
    if args.rounds:
        print(f"separate one-worker processes, {args.rounds} rounds: lazy {statistics.median(lazy):.1f} items/s, in "
              f"memory {statistics.median(memory):.1f} items/s, ratio {rounds_ratio:.3f}")  # fmt: skip
    payload = {
        "command": "python benchmarks/datamodule_scale.py " + " ".join(sys.argv[1:]),
        "scenes": args.scenes,
        "shuffle_scene_window": window,
        "write_s": write_s,
        "cold": cold,
        "warm": warm,
        "compare_scenes": args.compare_scenes,
        "chunk_batches": args.chunk,
        "interleaved_lazy_items_per_s": chunks["cache"],
        "interleaved_memory_items_per_s": chunks["memory"],
        "ratio_lazy_over_memory": ratio,
        "ratio_paired_chunks": paired,
        "rounds_lazy_items_per_s": lazy,
        "rounds_memory_items_per_s": memory,
        "rounds_ratio_lazy_over_memory": rounds_ratio,
        "goals": {"peak_rss_gib": 2.0, "warm_first_batch_s": 60.0, "ratio": 0.95},
    }
    for folder in (index_dir, subset, sub_index):  # the temporary listings, indexes and links
        shutil.rmtree(folder, ignore_errors=True)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(payload, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
