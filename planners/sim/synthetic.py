"""Synthetic multi-lane road scenes with logged traffic, for the simulator's tests and benchmarks.

Lanes follow a circular arc of radius ``radius`` (``inf``: straight along +x); every vehicle keeps its lane at a
constant speed, all vehicles of one lane share it, so the log itself is collision-free. The road spans at most
0.9 of a full circle (a longer road would overlap itself on tight curves: self-intersecting lane
polygons and ambiguous projections); vehicles are invalid (off the map) outside it.
"""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes import AgentTracks, AgentType, Scene
from surround_aug.datatypes.builders import map_from_centerlines, scene_from_tracks


def _lane_pose(s: np.ndarray, offset: float, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Points ``(..., 2)`` and headings of arc length ``s`` (m, along the reference lane) at lateral ``offset``."""
    if np.isinf(radius):
        return np.stack([s, np.full_like(s, offset)], -1), np.zeros_like(s)
    ang = s / radius
    r = radius - offset
    return np.stack([r * np.sin(ang), radius - r * np.cos(ang)], -1), ang


def road_scene(
    rng: np.random.Generator,
    *,
    num_lanes: int = 3,
    num_steps: int = 171,
    dt: float = 0.1,
    radius: float = np.inf,
    vehicles_per_lane: int = 4,
    expert_lane: int = 1,
    expert_speed: float | None = None,
    lane_width: float = 3.5,
    scene_id: str = "synthetic",
) -> Scene:
    """A road scene; the expert (row 0) drives lane ``expert_lane`` from s = 0 m, others lead and follow it."""
    s_lo, s_hi = -100.0, 800.0
    if np.isfinite(radius):  # reference-lane arc length of 0.9 of a full circle
        span = 0.9 * 2.0 * np.pi * radius
        s_lo, s_hi = max(s_lo, -0.15 * span), min(s_hi, 0.85 * span)
    s_line = np.linspace(s_lo, s_hi, 181)
    centers = [_lane_pose(s_line, k * lane_width, radius)[0] for k in range(num_lanes)]
    left = [(k, k + 1) for k in range(num_lanes - 1)]
    right = [(k + 1, k) for k in range(num_lanes - 1)]
    map_data = map_from_centerlines(
        centers, width=lane_width, left_neighbors=left, right_neighbors=right, speed_limit=15.0
    )
    t = np.arange(num_steps) * dt
    speeds = rng.uniform(6.0, 14.0, num_lanes)
    if expert_speed is not None:
        speeds[expert_lane] = expert_speed
    starts, lanes = [np.zeros(1)], [expert_lane]
    for k in range(num_lanes):
        gaps = rng.uniform(12.0, 35.0, vehicles_per_lane)
        ahead = np.cumsum(gaps[: vehicles_per_lane // 2 + 1])
        behind = -np.cumsum(gaps[vehicles_per_lane // 2 + 1 :])
        s0 = np.concatenate([ahead, behind]) + (0.0 if k == expert_lane else rng.uniform(-6.0, 6.0))
        starts.append(s0)
        lanes += [k] * len(s0)
    s0 = np.concatenate(starts)
    lanes = np.asarray(lanes)
    s = s0[:, None] + speeds[lanes][:, None] * t[None]
    # Arc length along each lane is measured on the reference lane: scale by the lane's radius ratio.
    scale = 1.0 if np.isinf(radius) else radius / (radius - lanes * lane_width)
    s_ref = s * (scale if np.isscalar(scale) else scale[:, None])
    pos, head = zip(
        *(_lane_pose(s_ref[i], lanes[i] * lane_width, radius) for i in range(len(s0))),
        strict=True,
    )
    pos, head = np.stack(pos), np.stack(head)
    speed = speeds[lanes][:, None].repeat(num_steps, 1)
    vel = speed[..., None] * np.stack([np.cos(head), np.sin(head)], -1)
    a = len(s0)
    tracks = AgentTracks(
        position=pos,
        heading=head,
        velocity=vel,
        size=np.broadcast_to([4.8, 2.0], (a, num_steps, 2)).copy(),
        valid=(s_ref >= s_lo) & (s_ref <= s_hi),
        agent_type=np.full(a, AgentType.VEHICLE, np.int8),
        track_id=np.asarray([f"v{i}" for i in range(a)]),
    )
    return scene_from_tracks(
        tracks, map_data, dt=dt, expert_index=0, scene_id=scene_id, route_lanes=np.asarray([expert_lane])
    )
