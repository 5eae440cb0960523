"""Your own dataset of scenes -> SurroundAugDataset -> a training loop in plain PyTorch (no Lightning).

Your data comes in its own format; here a map-style ``torch.utils.data.Dataset`` of dicts (agent positions over
time and lane centrelines, as a log-replay dataset often stores them). One function turns a record into a
``surround_aug`` Scene; the wrapper does the rest: it finds the eligible surrounding vehicles of each window (Eq. 1),
draws them per scene, reframes every feature into the drawn vehicle's frame, and hands each item to your transform.

    python examples/wrap_your_dataset.py              # 24 scenes, 3 epochs (about a minute on one core)
    python examples/wrap_your_dataset.py --smoke      # 4 scenes, 1 epoch, a few batches (CI)
"""

from __future__ import annotations

import argparse

import numpy as np
import torch
from torch.utils.data import DataLoader, Dataset

from planners.collate import collate
from planners.features.pluto import PlutoFeaturizer
from planners.features.types import PlutoFeatureConfig
from planners.pluto.module import PlutoModule
from surround_aug import PerScene, SampleWindow, SceneSampleDataset, SurroundAugDataset
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.datatypes.scene import Scene
from surround_aug.selection import FilterConfig

DT = 0.1  # s per step of your logs


class YourHighwayLogs(Dataset):
    """Stands in for your data: record ``i`` is a dict of numpy arrays in your own layout, built here from a seed.

    ``positions``: ``(A, T, 2)`` float64, m, world frame (agent 0 is the logging vehicle); ``lane_width``: m;
    ``num_lanes``: lanes along +x. Vehicles keep a speed of 8-16 m/s, and some change lane (a smooth step in y).
    """

    def __init__(self, num_records: int, num_agents: int = 10, num_steps: int = 120) -> None:
        self.num_records, self.num_agents, self.num_steps = num_records, num_agents, num_steps

    def __len__(self) -> int:
        return self.num_records

    def __getitem__(self, i: int) -> dict[str, np.ndarray | float | int]:
        rng = np.random.default_rng(i)
        a, t, width = self.num_agents, self.num_steps, 3.5
        time = np.arange(t) * DT
        lane = rng.integers(0, 3, a)
        target = np.clip(lane + rng.choice([-1, 0, 0, 1], a), 0, 2)  # a quarter change lane left, a quarter right
        start = rng.uniform(3.0, 9.0, a)  # s: when the lane change is half done
        progress = 1.0 / (1.0 + np.exp(-(time[None] - start[:, None]) * 1.5))  # (A, T) a smooth 0 -> 1
        y = (lane[:, None] + (target - lane)[:, None] * progress) * width
        x = rng.uniform(0.0, 80.0, a)[:, None] + rng.uniform(8.0, 16.0, a)[:, None] * time[None]
        return {"positions": np.stack([x, y], -1), "lane_width": width, "num_lanes": 3}


def to_scene(record: dict, scene_id: str) -> Scene:
    """Your record -> a Scene (tracks in the scene frame, the lanes as a map). Headings and velocities come from
    the positions (finite differences); pass your own where you have them."""
    tracks = tracks_from_positions(record["positions"], DT)
    road = straight_road(num_lanes=int(record["num_lanes"]), length=700.0, width=float(record["lane_width"]))
    return scene_from_tracks(tracks, road, dt=DT, expert_index=0, scene_id=scene_id, source="your_logs")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-scenes", type=int, default=24)
    parser.add_argument("--epochs", type=int, default=3)
    parser.add_argument("--smoke", action="store_true", help="4 scenes, 1 epoch, 3 batches (CI)")
    args = parser.parse_args()
    num_scenes, epochs, max_batches = (4, 1, 3) if args.smoke else (args.num_scenes, args.epochs, None)
    torch.set_num_threads(1)
    torch.manual_seed(0)

    logs = YourHighwayLogs(num_scenes)
    scenes = [to_scene(logs[i], f"your_logs_{i}") for i in range(len(logs))]
    base = SceneSampleDataset(scenes, SampleWindow(history_steps=21, future_steps=80, stride=10))
    train = SurroundAugDataset(
        base,
        policy=PerScene(n_s=1, tau=0.5),  # one surrounding vehicle per window, softmax over heading change
        filters=FilterConfig.parse("disp,ttc"),
        seed=0,
        # PLUTO's features, with the drivable-area cost map its collision loss reads (100 m at 1 m per pixel); or your
        # own transform: it receives the reframed Sample
        transform=PlutoFeaturizer(PlutoFeatureConfig(max_agents=16, max_polygons=32, cost_map_size=100)),
    )
    print(train.report())

    model = PlutoModule(preset="cpu", future_steps=80, history_steps=21, max_epochs=epochs, warmup_epochs=0)
    optimizer = torch.optim.AdamW(model.parameters(), lr=1e-3, weight_decay=1e-4)
    for epoch in range(epochs):
        train.set_epoch(epoch)  # a new draw per epoch: a function of (seed, epoch, index), any num_workers
        loader = DataLoader(train, batch_size=8, shuffle=True, num_workers=1, collate_fn=collate)
        totals = []
        for step, batch in enumerate(loader):
            if max_batches is not None and step >= max_batches:
                break
            losses, total, _, _ = model.compute_losses(batch)  # PLUTO's losses; your model's go here
            optimizer.zero_grad()
            total.backward()
            torch.nn.utils.clip_grad_norm_(model.parameters(), 5.0)
            optimizer.step()
            totals.append(float(total.detach()))
            if not np.isfinite(totals[-1]):
                raise FloatingPointError(f"epoch {epoch} batch {step}: loss {totals[-1]} ({losses})")
        augmented = sum(train.describe(i)[1] != 0 for i in range(len(train)))
        print(f"epoch {epoch}: {len(train)} items ({augmented} surrounding vehicles), mean loss {np.mean(totals):.3f}")


if __name__ == "__main__":
    main()
