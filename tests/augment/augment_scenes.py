"""Hand-built road scenes for the augmentation tests, and the benchmark's PLUTO-sized sample."""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes import SampleWindow
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.datatypes.enums import AgentType
from surround_aug.datatypes.scene import Scene

DT = 0.1
WINDOW = SampleWindow(history_steps=11, future_steps=20, stride=5)


def road_scene(seed: int, scene_id: str | None = None, num_steps: int = 46, eligible: bool = True) -> Scene:
    """A 3-lane road along +x: the expert in lane 0, followers, a lane changer, a parked car off the road,
    a vehicle 70 m ahead (beyond the 50 m radius), one that appears late, and a pedestrian.

    With ``eligible=False`` only the ineligible agents are kept.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(num_steps) * DT
    w = 3.5

    def straight(x0: float, y: float, v: float) -> np.ndarray:
        return np.stack([x0 + v * t, np.full_like(t, y)], -1)

    expert = straight(0.0, 0.0, 10.0 + rng.uniform(-1, 1))
    lane1 = straight(rng.uniform(-15, -5), w, 12.0 + rng.uniform(-1, 1))
    changer = straight(rng.uniform(5, 15), 0.0, 9.0)
    changer[:, 1] = 2 * w / (1 + np.exp(-(t - t[-1] / 3) * 2.0))  # lane 0 -> lane 2
    slow = straight(rng.uniform(-25, -18), 2 * w, 6.0 + rng.uniform(-1, 1))
    parked = straight(20.0, -9.0, 0.0)
    far = straight(70.0, w, 10.0)
    late = straight(-10.0, 2 * w, 8.0)
    ped = straight(5.0, -3.0, 1.2)
    good = [lane1, changer, slow] if eligible else []
    pos = np.stack([expert, *good, parked, far, late, ped])
    valid = np.ones(pos.shape[:2], bool)
    valid[-2, : num_steps // 2] = False
    types = [AgentType.VEHICLE] * (len(pos) - 1) + [AgentType.PEDESTRIAN]
    tracks = tracks_from_positions(pos, DT, valid=valid, agent_type=types)
    heading = tracks.heading.copy()
    heading[-4] = 0.0  # parked: heading along the road
    tracks = tracks.replace(heading=heading, track_id=np.asarray([f"{scene_id or seed}-{i}" for i in range(len(pos))]))
    return scene_from_tracks(
        tracks,
        straight_road(3, length=400.0, x0=-100.0),
        dt=DT,
        expert_index=0,
        scene_id=scene_id or f"road-{seed}",
        route_lanes=np.asarray([0], np.int64),
    )


def pluto_sized_sample(seed: int = 0):
    """The sample of ``benchmarks/reframe.py`` (loaded from that file)."""
    import importlib.util
    from pathlib import Path

    path = Path(__file__).resolve().parents[2] / "benchmarks" / "reframe.py"
    spec = importlib.util.spec_from_file_location("_bench_reframe", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.pluto_sized_sample(seed)
