"""Map matching: the lane under a pose, and a route from a driven path.

Used to rebuild the route of a vehicle whose mission is unknown (every
surrounding vehicle, and every vehicle of a dataset that records no route).
"""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes.map import MapData
from surround_aug.geometry.se2 import wrap_angle

#: A lane only matches a pose whose heading is within this angle of the lane's (rad).
MAX_HEADING_DIFFERENCE = np.pi / 3


def _segments(map_data: MapData) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """All centerline segments: starts ``(S, 2)``, vectors ``(S, 2)``, lane of each ``(S,)``."""
    pts, off = map_data.centerlines.points, map_data.centerlines.offsets
    lane_of_point = np.repeat(np.arange(len(off) - 1), np.diff(off))
    keep = np.ones(len(pts), bool)
    keep[off[1:] - 1] = False  # a polyline's last point starts no segment
    starts = pts[keep]
    vectors = pts[np.flatnonzero(keep) + 1] - starts
    return starts, vectors, lane_of_point[keep]


def nearest_lanes(
    map_data: MapData,
    points: np.ndarray,
    headings: np.ndarray | None = None,
    max_heading_difference: float = MAX_HEADING_DIFFERENCE,
    max_distance: float | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Nearest lane of each point ``(M, 2)`` (m), optionally heading-compatible.

    Returns ``(lane, distance)``: ``(M,)`` int64 lane index (-1 where no lane
    qualifies) and ``(M,)`` float64 distance (m) to that lane's centerline.
    Vectorized over points and segments. With ``max_distance`` (m), only lanes
    within it qualify, and segments farther than it from the points' bounding
    box are skipped up front (the speed-up for long paths on big maps).
    """
    points = np.asarray(points, float).reshape(-1, 2)
    m = len(points)
    if map_data.num_lanes == 0 or m == 0:
        return np.full(m, -1, np.int64), np.full(m, np.inf)
    starts, vectors, lanes = _segments(map_data)
    if max_distance is not None:
        lo, hi = points.min(0) - max_distance, points.max(0) + max_distance
        ends = starts + vectors
        near = ((np.minimum(starts, ends) <= hi) & (np.maximum(starts, ends) >= lo)).all(-1)
        starts, vectors, lanes = starts[near], vectors[near], lanes[near]
        if len(starts) == 0:
            return np.full(m, -1, np.int64), np.full(m, np.inf)
    len2 = np.maximum((vectors**2).sum(-1), 1e-12)
    rel = points[:, None, :] - starts[None]
    u = np.clip((rel * vectors[None]).sum(-1) / len2, 0.0, 1.0)
    d2 = ((rel - u[..., None] * vectors[None]) ** 2).sum(-1)  # (M, S)
    if headings is not None:
        seg_heading = np.arctan2(vectors[:, 1], vectors[:, 0])
        diff = np.abs(wrap_angle(np.asarray(headings, float).reshape(-1, 1) - seg_heading[None]))
        d2 = np.where(diff <= max_heading_difference, d2, np.inf)
    if max_distance is not None:
        d2 = np.where(d2 <= max_distance**2, d2, np.inf)
    k = d2.argmin(-1)
    best = d2[np.arange(m), k]
    lane = np.where(np.isfinite(best), lanes[k], -1)
    return lane.astype(np.int64), np.sqrt(best)


def match_route(
    map_data: MapData,
    positions: np.ndarray,
    headings: np.ndarray,
    max_distance: float = 4.0,
) -> np.ndarray:
    """Lanes ``(R,)`` int64 a driven path ``(T, 2)`` / ``(T,)`` passes through, in order.

    Each pose is matched to its nearest heading-compatible lane within
    ``max_distance`` (m); consecutive repeats are merged and a lane is listed once.
    The path's last lane is extended along the first successors so the route
    reaches past the end of the log (as a mission route does).
    """
    lane, dist = nearest_lanes(map_data, positions, headings, max_distance=max_distance)
    lane = lane[(lane >= 0) & (dist <= max_distance)]
    if len(lane) == 0:
        return np.zeros(0, np.int64)
    _, first = np.unique(lane, return_index=True)
    route = list(lane[np.sort(first)])
    seen = set(route)
    for _ in range(8):  # extend a little past the log
        nxt = map_data.successors_of(route[-1])
        nxt = [int(n) for n in nxt if int(n) not in seen]
        if not nxt:
            break
        route.append(nxt[0])
        seen.add(nxt[0])
    return np.asarray(route, np.int64)
