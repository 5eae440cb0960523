"""Reframe speed: ``recenter_on`` / ``reframe`` of a PLUTO-sized sample, median over many runs.

PLUTO-sized: 49 agents x 101 steps, 150 lanes x 3 polylines x 21 points,
30 crosswalks, 20 drivable areas, 40 stop lines, 30 static objects. Map
matching of the new ego's route (part of ``recenter_on`` for ``row != 0``) is
timed apart. Run: ``python benchmarks/reframe.py [--runs 2000] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from surround_aug.datatypes import MapData, Polylines, Provenance, Sample, SampleWindow, StaticObjects
from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.reframe import recenter_on, reframe
from surround_aug.route import match_route


def pluto_sized_sample(seed: int = 0) -> Sample:
    """A random sample of PLUTO's feature sizes (49 agents, 101 steps, 150 lanes of 21 points)."""
    rng = np.random.default_rng(seed)
    a, t, lanes, pts = 49, 101, 150, 21

    def lines(n: int, k: int) -> Polylines:
        start = rng.uniform(-120, 120, (n, 1, 2))
        steps = np.cumsum(rng.normal(0, 2.0, (n, k, 2)), axis=1)
        return Polylines(points=(start + steps).reshape(-1, 2), offsets=np.arange(n + 1, dtype=np.int64) * k)

    center = lines(lanes, pts)
    velocity = rng.normal(0, 8, (a, 1, 2)) + rng.normal(0, 0.3, (a, t, 2))
    position = rng.uniform(-100, 100, (a, 1, 2)) + np.cumsum(velocity * 0.1, axis=1)
    tracks = AgentTracks(
        position=position,
        heading=np.arctan2(velocity[..., 1], velocity[..., 0]),
        velocity=velocity,
        size=np.broadcast_to([4.8, 2.0], (a, t, 2)).copy(),
        valid=np.ones((a, t), bool),
        agent_type=np.ones(a, np.int8),
        track_id=np.asarray([str(i) for i in range(a)]),
    )
    map_data = MapData(
        lane_ids=np.asarray([str(i) for i in range(lanes)]),
        centerlines=center,
        left_boundaries=center.with_points(center.points + [0.0, 1.75]),
        right_boundaries=center.with_points(center.points - [0.0, 1.75]),
        successors=np.stack([np.arange(lanes - 1), np.arange(1, lanes)], -1),
        crosswalks=lines(30, 4),
        stop_lines=rng.uniform(-100, 100, (40, 2, 2)),
        stop_line_lane=np.full(40, -1, np.int64),
        drivable_areas=lines(20, 12),
        static_objects=StaticObjects(
            rng.uniform(-100, 100, (30, 2)), rng.uniform(-np.pi, np.pi, 30), np.ones((30, 2)), np.zeros(30, np.int8)
        ),
    )
    return Sample(
        tracks=tracks,
        map=map_data,
        traffic_lights=np.zeros((lanes, t), np.int8),
        route_lanes=np.arange(5, dtype=np.int64),
        dt=0.1,
        window=SampleWindow(21, 80),
        provenance=Provenance("bench", 20, "0", "0"),
    )


def _median_us(fn, runs: int) -> float:
    times = np.empty(runs)
    for i in range(runs):
        t0 = time.perf_counter()
        fn()
        times[i] = time.perf_counter() - t0
    return float(np.median(times) * 1e6)


def naive_reframe(sample: Sample, new_from_old: np.ndarray) -> None:
    """The baseline: se2 kernels field by field, lane polylines one at a time (a Python loop)."""
    from surround_aug.geometry.se2 import rotate_vectors, transform_headings, transform_points

    tr = sample.tracks
    transform_points(tr.position, new_from_old)
    rotate_vectors(tr.velocity, new_from_old)
    transform_headings(tr.heading, new_from_old)
    for pl in (sample.map.centerlines, sample.map.left_boundaries, sample.map.right_boundaries):
        [transform_points(p, new_from_old) for p in pl]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--runs", type=int, default=2000)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "reframe.json")
    args = parser.parse_args()
    sample = pluto_sized_sample()
    tf = np.asarray([3.0, -2.0, 0.7])
    row = 7
    match_runs = max(20, args.runs // 20)
    tr = sample.tracks
    res = {
        "reframe_us": _median_us(lambda: reframe(sample, tf), args.runs),
        "recenter_on_row0_us": _median_us(lambda: recenter_on(sample, 0), args.runs),
        "recenter_on_row7_us": _median_us(lambda: recenter_on(sample, row), match_runs),
        "match_route_us": _median_us(lambda: match_route(sample.map, tr.position[row], tr.heading[row]), match_runs),
        "naive_se2_loop_us": _median_us(lambda: naive_reframe(sample, tf), max(20, args.runs // 10)),
        "runs": args.runs,
        "sizes": {"agents": 49, "steps": 101, "lanes": 150, "points_per_polyline": 21},
    }
    res["reframe_only_row7_us"] = res["recenter_on_row7_us"] - res["match_route_us"]
    res["speedup_vs_naive"] = res["naive_se2_loop_us"] / res["reframe_us"]
    for k, v in res.items():
        print(f"{k}: {v:.1f}" if isinstance(v, float) else f"{k}: {v}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(res, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
