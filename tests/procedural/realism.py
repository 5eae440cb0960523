"""Behaviour statistics of generated scenes (shared by the tests and the docs' numbers)."""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes import AgentType, Scene
from surround_aug.geometry.boxes import box_corners, boxes_overlap
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.io.procedural.generator import parked_rows
from surround_aug.route import nearest_lanes

TURN_ANGLE = np.deg2rad(45.0)


def vehicle_behaviours(scene: Scene) -> dict[str, np.ndarray]:
    """Per moving-capable vehicle (type VEHICLE, not parked) of a scene, boolean flags ``(V,)``:

    - ``turn``: |heading change| between the first and last observed step > 45 deg;
    - ``lane_change``: the heading-compatible nearest lane (every 1 s, within 2.5 m) switches to a
      same-direction neighbour of the previous one;
    - ``stop``: speed < 0.5 m/s for >= 1 s after having exceeded 2 m/s;
    - ``static``: displacement between the first and last observed step < 3 m.
    """
    tr = scene.tracks
    rows = np.setdiff1d(np.flatnonzero(tr.agent_type == AgentType.VEHICLE), parked_rows(scene))
    out = {k: np.zeros(len(rows), bool) for k in ("turn", "lane_change", "stop", "static")}
    sub = np.arange(0, tr.num_steps, 10)
    lanes, dist = nearest_lanes(scene.map, tr.position[rows][:, sub].reshape(-1, 2), tr.heading[rows][:, sub].ravel())
    lanes = np.where(dist < 2.5, lanes, -1).reshape(len(rows), len(sub))
    lane_pairs = {tuple(e) for e in np.concatenate([scene.map.left_neighbors, scene.map.right_neighbors]).tolist()}
    for n, i in enumerate(rows):
        steps = np.flatnonzero(tr.valid[i])
        h = tr.heading[i, steps]
        out["turn"][n] = abs(wrap_angle(h[-1] - h[0])) > TURN_ANGLE
        p = tr.position[i, steps]
        out["static"][n] = np.linalg.norm(p[-1] - p[0]) < 3.0
        speed = tr.speed[i, steps]
        slow = (speed < 0.5) & np.maximum.accumulate(speed > 2.0)
        out["stop"][n] = len(slow) >= 10 and (np.convolve(slow, np.ones(10), mode="valid") >= 10).any()
        seq = lanes[n][tr.valid[i, sub] & (lanes[n] >= 0)]
        change = seq[1:] != seq[:-1]
        out["lane_change"][n] = any(
            (a, b) in lane_pairs for a, b in zip(seq[:-1][change], seq[1:][change], strict=True)
        )
    return out


def overlapping_pairs(scene: Scene) -> list[tuple[int, int, int]]:
    """(row, row, step) of every pair of vehicle/bicycle boxes that overlap at a step where both are valid."""
    tr = scene.tracks
    rows = np.flatnonzero(tr.agent_type != AgentType.PEDESTRIAN)
    pos, valid = tr.position[rows], tr.valid[rows]
    reach = np.linalg.norm(tr.size[rows], axis=-1) / 2  # (V, T) half diagonal
    d = np.linalg.norm(pos[:, None] - pos[None], axis=-1)
    near = (d < reach[:, None] + reach[None]) & valid[:, None] & valid[None]
    i, j, t = np.nonzero(np.triu(np.ones((len(rows), len(rows)), bool), 1)[..., None] & near)
    if not len(i):
        return []
    corners_i = box_corners(pos[i, t], tr.heading[rows][i, t], tr.size[rows][i, t, 0], tr.size[rows][i, t, 1])
    corners_j = box_corners(pos[j, t], tr.heading[rows][j, t], tr.size[rows][j, t, 0], tr.size[rows][j, t, 1])
    hit = boxes_overlap(corners_i, corners_j)
    return [(int(rows[a]), int(rows[b]), int(c)) for a, b, c in zip(i[hit], j[hit], t[hit], strict=True)]


def off_drivable(scene: Scene, tolerance: float = 0.5) -> np.ndarray:
    """Rows of moving vehicles/bicycles (not parked) whose centre leaves the drivable area at a valid step."""
    tr = scene.tracks
    rows = np.setdiff1d(np.flatnonzero(tr.agent_type != AgentType.PEDESTRIAN), parked_rows(scene))
    inside = scene.map.drivable_mask(tr.position[rows], tolerance)
    return rows[(~inside & tr.valid[rows]).any(1)]
