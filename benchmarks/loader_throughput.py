"""DataLoader throughput with the augmentation against the plain base dataset, side by side.

Both sides read cached scenes (``.scene.npz``) from disk through
``CachedSceneDataset``, use the same workers, batch size and shuffling, and run
the PLUTO featurizer (``planners.features.pluto.PlutoFeaturizer``; identity if
it is unavailable) and its collate. The plain side featurizes the base samples
(the featurizer centres them on the expert); the augmented side is
``SurroundAugDataset(base, PerScene(1), transform=featurizer)``, whose extra
items also pay the new ego's route map-matching. Throughput is items per
second; the ratio is augmented / plain (goal >= 0.95).
Run: ``python benchmarks/loader_throughput.py [--scenes 200] [--workers 2] [--batch 32] [--repeats 3] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from torch.utils.data import DataLoader, Dataset

sys.path.insert(0, str(Path(__file__).resolve().parent))
from index_pass import WINDOW, make_scenes  # noqa: E402

from surround_aug.dataset import SurroundAugDataset  # noqa: E402
from surround_aug.datasets import CachedSceneDataset  # noqa: E402
from surround_aug.io.scene_cache import write_scenes  # noqa: E402
from surround_aug.policies import PerScene  # noqa: E402


class Featurized(Dataset):
    """The plain baseline: ``transform(base[i])``."""

    def __init__(self, base: Dataset, transform) -> None:
        self.base, self.transform = base, transform

    def __len__(self) -> int:
        return len(self.base)

    def __getitem__(self, i: int):
        return self.transform(self.base[i])


def featurizer_and_collate():
    try:
        from planners.collate import collate
        from planners.features.pluto import PlutoFeaturizer, SkipInvalid
    except ImportError:
        return (lambda s: s), list, "identity"
    return SkipInvalid(PlutoFeaturizer()), collate, "PlutoFeaturizer"


def items_per_s(ds: Dataset, workers: int, batch: int, collate, seed: int) -> float:
    """Steady-state items/s of one shuffled epoch: timed from the first batch (worker start-up excluded)."""
    import torch

    loader = DataLoader(
        ds,
        batch_size=batch,
        shuffle=True,
        num_workers=workers,
        collate_fn=collate,
        generator=torch.Generator().manual_seed(seed),
    )
    it = iter(loader)
    next(it)
    t0 = time.perf_counter()
    n = sum(1 for _ in it)
    return (len(ds) - batch) / (time.perf_counter() - t0) if n else float("nan")


def per_item_ms(plain: Featurized, aug: SurroundAugDataset, rounds: int = 2, seed: int = 0) -> dict[str, float]:
    """Median ms per item in this process, the three kinds interleaved item by item (robust to a busy machine).

    Each kind visits its items in its own random order, so (as in a shuffled epoch over many scenes)
    nearly every item reads its scene from disk on both sides.
    """
    rng = np.random.default_rng(seed)
    kinds = {
        "plain": (plain, np.arange(len(plain))),
        "aug_original": (aug, np.arange(aug.num_originals)),
        "aug_augmented": (aug, np.arange(aug.num_originals, len(aug))),
    }
    n = max(len(items) for _, items in kinds.values())
    orders = {k: rng.permutation(np.resize(items, n * rounds)) for k, (_, items) in kinds.items() if len(items)}
    times: dict[str, list[float]] = {k: [] for k in orders}
    for j in range(n * rounds):
        for key, order in orders.items():
            t0 = time.perf_counter()
            kinds[key][0][int(order[j])]
            times[key].append(time.perf_counter() - t0)
    return {k: float(np.median(v) * 1e3) for k, v in times.items()}


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenes", type=int, default=200)
    parser.add_argument("--agents", type=int, default=20)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--batch", type=int, default=32)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--source", choices=("auto", "procedural", "handmade"), default="auto")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "loader_throughput.json")
    args = parser.parse_args()
    scenes, source = make_scenes(args.source, args.scenes, args.agents, 0)
    transform, collate, fname = featurizer_and_collate()
    with tempfile.TemporaryDirectory() as tmp:
        paths = write_scenes(scenes, tmp)
        plain = Featurized(CachedSceneDataset(paths, WINDOW, cache_size=8), transform)
        aug = SurroundAugDataset(
            CachedSceneDataset(paths, WINDOW, cache_size=8), PerScene(1), transform=transform, progress=False
        )
        items_per_s(plain, args.workers, args.batch, collate, 0)  # warm-up (page cache, imports)
        plain_rates, aug_rates = [], []
        for r in range(args.repeats):  # alternate the two sides
            plain_rates.append(items_per_s(plain, args.workers, args.batch, collate, r))
            aug_rates.append(items_per_s(aug, args.workers, args.batch, collate, r))
        ms = per_item_ms(plain, aug)
    res = {
        "source": source,
        "featurizer": fname,
        "scenes": len(scenes),
        "plain_items": len(plain),
        "augmented_items": len(aug),
        "workers": args.workers,
        "batch": args.batch,
        "plain_items_per_s_median": float(np.median(plain_rates)),
        "augmented_items_per_s_median": float(np.median(aug_rates)),
        "plain_items_per_s": plain_rates,
        "augmented_items_per_s": aug_rates,
    }
    res["ratio"] = res["augmented_items_per_s_median"] / res["plain_items_per_s_median"]
    res["per_item_ms"] = ms
    n0, n1 = aug.num_originals, len(aug) - aug.num_originals
    aug_ms = (n0 * ms["aug_original"] + n1 * ms.get("aug_augmented", 0.0)) / len(aug)
    res["per_item_ratio"] = ms["plain"] / aug_ms
    for k, v in res.items():
        print(f"{k}: {v:.3f}" if isinstance(v, float) else f"{k}: {v}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
