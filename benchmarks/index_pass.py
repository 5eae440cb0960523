"""Index pass speed: samples (= scenes, one sample each) per second per core, all filters on.

Scenes are procedural (``surround_aug.io.procedural.generate_scenes``) when that
generator is available, otherwise hand-built multi-lane roads with lane
changes (``--source handmade``). Each scene has exactly one sample window
(21 + 80 steps; procedural scenes are generated 10 s long), so samples/s = scenes/s.
The pass runs with ``num_workers=0`` (one core) and, with ``--workers N``, also in N processes.
Medians over ``--repeats`` passes. Run:
``python benchmarks/index_pass.py [--scenes 400] [--agents 20] [--workers 2] [--repeats 5] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from surround_aug.datasets import SceneSampleDataset
from surround_aug.datatypes import SampleWindow
from surround_aug.datatypes.builders import scene_from_tracks, straight_road
from surround_aug.datatypes.scene import Scene
from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.index import SelectionIndex
from surround_aug.selection.candidates import SelectionConfig
from surround_aug.selection.filters import FilterConfig

WINDOW = SampleWindow(21, 80)


def handmade_scenes(n: int, agents: int = 20, seed: int = 0, num_steps: int = 101, lanes: int = 4) -> list[Scene]:
    """``n`` scenes of ``agents`` vehicles on a straight ``lanes``-lane road (3.5 m lanes), 10 Hz.

    Vehicles start within 60 m of the expert, drive at 5-20 m/s, and about a
    third change lane (a 3 s sigmoid). Some are only observed for part of the log.
    """
    rng = np.random.default_rng(seed)
    t = np.arange(num_steps) * 0.1
    scenes = []
    for k in range(n):
        road = straight_road(lanes, length=800.0, x0=-200.0)  # one map object per scene, as read from disk
        lane = rng.integers(0, lanes, agents)
        lane[0] = 0
        x0 = rng.uniform(-60, 60, agents)
        x0[0] = 0.0
        v = rng.uniform(5, 20, agents)
        x = x0[:, None] + v[:, None] * t
        target = np.clip(lane + rng.choice([-1, 1], agents), 0, lanes - 1)
        change = rng.random(agents) < 0.35
        t_c = rng.uniform(2, 8, agents)
        frac = 1 / (1 + np.exp(-(t[None] - t_c[:, None]) * 2.0))
        y = 3.5 * (lane[:, None] + np.where(change[:, None], (target - lane)[:, None] * frac, 0.0))
        pos = np.stack([x, y], -1)
        vel = np.gradient(pos, 0.1, axis=1)
        valid = np.ones((agents, num_steps), bool)
        cut = rng.random(agents) < 0.2
        cut[0] = False
        valid[cut, : num_steps // 3] = False
        tracks = AgentTracks(
            position=pos,
            heading=np.arctan2(vel[..., 1], vel[..., 0]),
            velocity=vel,
            size=np.broadcast_to([4.8, 2.0], (agents, num_steps, 2)).copy(),
            valid=valid,
            agent_type=np.ones(agents, np.int8),
            track_id=np.asarray([f"{k}-{i}" for i in range(agents)]),
        )
        scenes.append(
            scene_from_tracks(
                tracks, road, dt=0.1, expert_index=0, scene_id=f"hand-{k:05d}", route_lanes=np.asarray([0], np.int64)
            )
        )
    return scenes


def make_scenes(source: str, n: int, agents: int, seed: int) -> tuple[list[Scene], str]:
    if source in ("auto", "procedural"):
        try:
            from surround_aug.io.procedural import ProceduralConfig, generate_scenes
        except ImportError:
            if source == "procedural":
                raise
        else:
            # 10 s scenes = 101 steps: exactly one 21 + 80 window per scene (a nuPlan-style scenario).
            return list(generate_scenes(n, seed, ProceduralConfig(duration_s=10.0))), "procedural"
    return handmade_scenes(n, agents, seed), "handmade"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--scenes", type=int, default=400)
    parser.add_argument("--agents", type=int, default=20)
    parser.add_argument("--workers", type=int, default=0, help="also time the pass in this many processes")
    parser.add_argument("--source", choices=("auto", "procedural", "handmade"), default="auto")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--repeats", type=int, default=5, help="timed passes; the median is reported")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "index_pass.json")
    args = parser.parse_args()
    scenes, source = make_scenes(args.source, args.scenes, args.agents, args.seed)
    base = SceneSampleDataset(scenes, WINDOW)
    config = SelectionConfig(filters=FilterConfig.parse("disp,comf,ttc"))
    SelectionIndex.build(SceneSampleDataset(scenes[:5], WINDOW), config, progress=False)  # warm-up
    times = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        index = SelectionIndex.build(base, config, progress=False)
        times.append(time.perf_counter() - t0)
    serial = float(np.median(times))
    t0 = time.perf_counter()
    for i in range(len(base)):
        base[i]
    load = time.perf_counter() - t0
    res = {
        "source": source,
        "scenes": len(scenes),
        "samples": len(base),
        "agents_per_scene": float(np.mean([s.num_agents for s in scenes])),
        "eligible_per_sample": float(index.pool_sizes.mean()),
        "serial_s": serial,
        "repeats": args.repeats,
        "samples_per_s_one_core": len(base) / serial,
        "scenes_per_s_one_core": len(scenes) / serial,
        "base_getitem_share": load / serial,
    }
    for spec in ("none", "disp,ttc"):  # where the time goes: the pass with fewer filters
        cfg = SelectionConfig(filters=FilterConfig.parse(spec))
        spent = []
        for _ in range(args.repeats):
            t0 = time.perf_counter()
            SelectionIndex.build(base, cfg, progress=False)
            spent.append(time.perf_counter() - t0)
        res[f"samples_per_s_one_core_filters_{spec.replace(',', '+')}"] = len(base) / float(np.median(spent))
    if args.workers > 0:
        t0 = time.perf_counter()
        SelectionIndex.build(base, config, num_workers=args.workers, progress=False)
        par = time.perf_counter() - t0
        res.update({"workers": args.workers, "parallel_s": par, "parallel_speedup": serial / par})
    for k, v in res.items():
        print(f"{k}: {v:.3f}" if isinstance(v, float) else f"{k}: {v}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
