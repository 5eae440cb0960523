"""Reference lines: candidate route paths from the ego along the lane graph (PLUTO's lateral queries).

From candidate starting lanes near the ego (heading-compatible; the nearest one from
:func:`surround_aug.route.nearest_lanes`, plus any other within ``ref_start_distance``), a depth-first search
along successors collects lane sequences reaching ``ref_line_length`` past the ego's projection (or ending
where the graph ends). Each path is trimmed to start at the projection and resampled every
``ref_line_spacing`` m to at most ``max_ref_points`` points. Short lines are dropped when long ones exist,
lines are ordered on-route first (then longer first), and near-duplicates are merged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.features.ragged import cumulative_arc, interpolate_at, polyline_lengths, ragged_rows
from planners.features.types import PlutoFeatureConfig
from surround_aug.datatypes.map import MapData
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.route import MAX_HEADING_DIFFERENCE, nearest_lanes


@dataclass(frozen=True, eq=False)
class ReferenceLines:
    """``R`` reference lines of ``Q`` points (the frame of the map given).

    Attributes:
        position: ``(R, Q, 2)`` float64, m; 0 where invalid.
        valid: ``(R, Q)`` bool, a valid prefix.
        lanes: per line, the lane indices it follows, in order.
        on_route: ``(R,)`` float64, fraction of the line's lanes that are on the route.
        length: ``(R,)`` float64, m, arc length covered.
    """

    position: np.ndarray
    valid: np.ndarray
    lanes: tuple[tuple[int, ...], ...]
    on_route: np.ndarray
    length: np.ndarray

    def __len__(self) -> int:
        return len(self.position)


def _empty(q: int) -> ReferenceLines:
    return ReferenceLines(np.zeros((0, q, 2)), np.zeros((0, q), bool), (), np.zeros(0), np.zeros(0))


def lane_projections(
    map_data: MapData, point: np.ndarray, heading: float, max_heading_difference: float = MAX_HEADING_DIFFERENCE
) -> tuple[np.ndarray, np.ndarray]:
    """Distance ``(L,)`` m from ``point`` to each lane's heading-compatible centerline part (inf if none), and the
    arc length ``(L,)`` m of that closest point along the lane. Vectorized over all centerline segments."""
    cl = map_data.centerlines
    pts, off = cl.points, cl.offsets
    lane_of_point = np.repeat(np.arange(len(off) - 1), np.diff(off))
    is_start = np.ones(len(pts), bool)
    is_start[off[1:] - 1] = False
    start_idx = np.flatnonzero(is_start)
    a, ab = pts[start_idx], pts[start_idx + 1] - pts[start_idx]
    seg_len = np.linalg.norm(ab, axis=-1)
    u = np.clip(((point - a) * ab).sum(-1) / np.maximum(seg_len**2, 1e-12), 0.0, 1.0)
    d = np.linalg.norm(point - (a + u[:, None] * ab), axis=-1)
    compatible = np.abs(wrap_angle(heading - np.arctan2(ab[:, 1], ab[:, 0]))) <= max_heading_difference
    d = np.where(compatible & (seg_len > 1e-9), d, np.inf)
    arc = cumulative_arc(pts, off)[start_idx] + u * seg_len
    lanes = lane_of_point[start_idx]
    order = np.lexsort((d, lanes))  # per lane, its closest segment first
    first = order[np.concatenate([[True], np.diff(lanes[order]) != 0])]
    dist = np.full(map_data.num_lanes, np.inf)
    best_arc = np.zeros(map_data.num_lanes)
    dist[lanes[first]] = d[first]
    best_arc[lanes[first]] = arc[first]
    return dist, best_arc


def lane_paths(map_data: MapData, start: int, start_arc: float, lane_lengths: np.ndarray, length: float, cap: int):
    """Depth-first search along successors from lane ``start`` until ``length`` m past ``start_arc`` (or a dead
    end); lanes are not revisited within a path. Returns up to ``cap`` lane sequences (tuples)."""
    succ = map_data.successors
    out: list[tuple[int, ...]] = []
    stack = [((start,), lane_lengths[start] - start_arc)]
    while stack and len(out) < cap:
        path, reach = stack.pop()
        nxt = [int(n) for n in succ[succ[:, 0] == path[-1], 1] if int(n) not in path] if reach < length else []
        if not nxt:
            out.append(path)
            continue
        stack.extend((path + (n,), reach + lane_lengths[n]) for n in reversed(nxt))
    return out


def build_reference_lines(
    map_data: MapData,
    route_lanes: np.ndarray,
    config: PlutoFeatureConfig,
    position: np.ndarray | None = None,
    heading: float = 0.0,
) -> ReferenceLines:
    """Reference lines from the pose ``position`` ``(2,)`` m / ``heading`` rad (default: the ego-frame origin)."""
    q = config.max_ref_points
    if map_data.num_lanes == 0:
        return _empty(q)
    point = np.zeros(2) if position is None else np.asarray(position, float)
    nearest, _ = nearest_lanes(map_data, point[None], np.asarray([heading]))
    dist, arc = lane_projections(map_data, point, heading)
    if nearest[0] < 0 or dist[nearest[0]] > config.ref_max_start_distance:
        return _empty(q)
    starts = np.flatnonzero(dist <= config.ref_start_distance)
    starts = np.union1d(starts, nearest[:1])
    cl = map_data.centerlines
    lane_lengths = polyline_lengths(cl.points, cl.offsets)
    paths: list[tuple[int, ...]] = []
    path_start: list[float] = []
    for s in starts:  # a handful of candidate lanes
        found = lane_paths(map_data, int(s), arc[s], lane_lengths, config.ref_line_length, config.max_ref_paths)
        paths += found
        path_start += [float(arc[s])] * len(found)
    # every path as one ragged polyline: its lanes' centerlines back to back
    lane_seq = np.concatenate([np.asarray(p, np.int64) for p in paths])
    index, lane_off = ragged_rows(cl.offsets, lane_seq)
    counts = np.diff(lane_off)
    per_path = np.asarray([len(p) for p in paths])
    first_lane = np.concatenate([[0], np.cumsum(per_path)[:-1]])
    path_off = np.concatenate([[0], np.cumsum(np.add.reduceat(counts, first_lane))])
    points = cl.points[index]
    total = polyline_lengths(points, path_off)
    arcs = np.asarray(path_start)[:, None] + np.arange(q)[None, :] * config.ref_line_spacing
    valid = (arcs <= total[:, None] + 1e-6) & (arcs - arcs[:, :1] < config.ref_line_length + 1e-6)
    position_q = np.where(valid[..., None], interpolate_at(points, path_off, arcs), 0.0)
    length = np.maximum(np.minimum(total - np.asarray(path_start), config.ref_line_length), 0.0)
    route = np.asarray(route_lanes, np.int64)
    on_route = np.asarray([np.isin(p, route).mean() for p in paths])
    keep = valid.sum(-1) >= 2
    long = keep & (length > config.ref_short_ratio * config.ref_line_length)
    if long.any():
        keep = long
    order = np.flatnonzero(keep)
    order = order[np.lexsort((-length[order], -on_route[order]))]
    kept = _merge_duplicates(position_q[order], valid[order], config.ref_merge_gap)
    order = order[kept]
    if config.max_ref_lines is not None:
        order = order[: config.max_ref_lines]
    return ReferenceLines(
        position=position_q[order],
        valid=valid[order],
        lanes=tuple(paths[i] for i in order),
        on_route=on_route[order],
        length=length[order],
    )


def _merge_duplicates(lines: np.ndarray, valid: np.ndarray, gap: float) -> np.ndarray:
    """Indices of ``lines`` ``(R, Q, 2)`` kept when each is dropped if an earlier kept one stays within ``gap`` m of it
    at every common valid point."""
    r = len(lines)
    if r == 0:
        return np.zeros(0, np.int64)
    common = valid[:, None] & valid[None, :]  # (R, R, Q)
    dist = np.linalg.norm(lines[:, None] - lines[None, :], axis=-1)
    max_gap = np.where(common, dist, 0.0).max(-1)
    dup = (max_gap < gap) & common.any(-1)
    kept: list[int] = []
    for j in range(r):  # greedy over a handful of lines, in priority order
        if not any(dup[i, j] for i in kept):
            kept.append(j)
    return np.asarray(kept, np.int64)
