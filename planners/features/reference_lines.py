"""Reference lines: candidate route paths from the ego along the lane graph (PLUTO's lateral queries).

The ego's lanes are the heading-compatible lanes near it: the nearest one from
:func:`surround_aug.route.nearest_lanes`, plus any other within ``ref_start_distance``. Two rules build the lines
from them, chosen by :attr:`PlutoFeatureConfig.ref_line_mode <planners.features.types.PlutoFeatureConfig>`:

``"route"`` (default; PLUTO's route manager, ``route_manager.get_reference_lines``)
    Starting lanes: the ego's lanes plus the other lanes of their roadblock (lanes joined by same-direction
    left/right neighbour edges, transitively) whose heading-compatible centerline passes within
    ``ref_neighbour_distance`` of the ego and that do not end behind it, so that a lane change to an adjacent lane
    is a line of its own rather than an offset from the current one. The depth-first search follows only the
    successors on the route: lanes of a route roadblock (the roadblocks of ``route_lanes``) or lanes joining two of
    them (an intersection's connectors from one route roadblock to another). A line reaching a route lane with no
    such successor ends there, except in the route's last roadblock, where the route ends: from there on, as from
    a lane off the route and on samples with no route, every successor is followed, so that samples near the end
    of their route still get full-length lines.
``"successors"`` (the former rule)
    Only the ego's lanes start lines, and the search follows every successor.

Either way, a path reaches ``ref_line_length`` past the ego's projection on its first lane (or ends where the graph
ends); it is trimmed to start at that projection and resampled every ``ref_line_spacing`` m to at most
``max_ref_points`` points. Short lines are dropped when long ones exist, lines are ordered on-route first (then
longer first), and near-duplicates are merged.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from planners.features.ragged import interpolate_at, polyline_lengths, ragged_rows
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
    arc = map_data.centerline_arc[start_idx] + u * seg_len
    lanes = lane_of_point[start_idx]
    order = np.lexsort((d, lanes))  # per lane, its closest segment first
    first = order[np.concatenate([[True], np.diff(lanes[order]) != 0])]
    dist = np.full(map_data.num_lanes, np.inf)
    best_arc = np.zeros(map_data.num_lanes)
    dist[lanes[first]] = d[first]
    best_arc[lanes[first]] = arc[first]
    return dist, best_arc


def route_masks(map_data: MapData, route_lanes: np.ndarray, label: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(on_route, route_end)``, each ``(L,)`` bool: the lanes the ``"route"`` search may follow (lanes of a
    roadblock of ``route_lanes``, plus lanes whose predecessor and successor are both in one: an intersection's
    connectors between two route roadblocks) and the lanes of the route's last roadblock."""
    route = np.asarray(route_lanes, np.int64)
    on_route = np.isin(label, label[route])
    succ = map_data.successors.reshape(-1, 2)
    from_route = np.zeros(map_data.num_lanes, bool)
    from_route[succ[on_route[succ[:, 0]], 1]] = True
    to_route = np.zeros(map_data.num_lanes, bool)
    to_route[succ[on_route[succ[:, 1]], 0]] = True
    on_route |= from_route & to_route
    return on_route, label == label[route[-1]]


def lane_paths(
    map_data: MapData,
    start: int,
    start_arc: float,
    lane_lengths: np.ndarray,
    length: float,
    cap: int,
    on_route: np.ndarray | None = None,
    route_end: np.ndarray | None = None,
):
    """Depth-first search along successors from lane ``start`` until ``length`` m past ``start_arc`` (or a dead
    end); lanes are not revisited within a path. Returns up to ``cap`` lane sequences (tuples).

    With the masks ``on_route`` / ``route_end`` ``(L,)`` bool of :func:`route_masks`, only successors on the route
    are followed when there are any; from an on-route lane with none the path ends, unless that lane is in the
    route's last roadblock (``route_end``) — there, and from lanes off the route, every successor is followed."""
    succ = map_data.successors
    out: list[tuple[int, ...]] = []
    stack = [((start,), lane_lengths[start] - start_arc)]
    while stack and len(out) < cap:
        path, reach = stack.pop()
        nxt = [int(n) for n in succ[succ[:, 0] == path[-1], 1] if int(n) not in path] if reach < length else []
        if on_route is not None and nxt:
            kept = [n for n in nxt if on_route[n]]
            if kept:
                nxt = kept
            elif on_route[path[-1]] and not route_end[path[-1]]:
                nxt = []  # the route leaves this lane sideways: the line ends here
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
    """Reference lines from the pose ``position`` ``(2,)`` m / ``heading`` rad (default: the ego-frame origin).

    ``route_lanes`` ``(K,)`` int64 (ordered; may be empty) marks lines on-route and, with
    ``config.ref_line_mode == "route"``, keeps the search on the route's roadblocks (module docstring)."""
    q = config.max_ref_points
    if map_data.num_lanes == 0:
        return _empty(q)
    point = np.zeros(2) if position is None else np.asarray(position, float)
    nearest, _ = nearest_lanes(map_data, point[None], np.asarray([heading]))
    dist, arc = lane_projections(map_data, point, heading)
    if nearest[0] < 0 or dist[nearest[0]] > config.ref_max_start_distance:
        return _empty(q)
    starts = np.flatnonzero(dist <= config.ref_start_distance)
    starts = np.union1d(starts, nearest[:1])  # the ego's lanes
    cl = map_data.centerlines
    lane_lengths = map_data.lane_lengths
    route = np.asarray(route_lanes, np.int64)
    on_route_mask = route_end = None
    if config.ref_line_mode == "route":
        label = map_data.roadblocks
        # the rest of the ego's roadblock: heading-compatible, near enough, not ending behind the ego
        same = np.isin(label, label[starts]) & (dist <= config.ref_neighbour_distance) & (arc < lane_lengths - 1e-6)
        starts = np.union1d(starts, np.flatnonzero(same))
        if len(route):
            on_route_mask, route_end = route_masks(map_data, route, label)
    paths: list[tuple[int, ...]] = []
    path_start: list[float] = []
    for s in starts:  # a handful of candidate lanes
        found = lane_paths(
            map_data,
            int(s),
            arc[s],
            lane_lengths,
            config.ref_line_length,
            config.max_ref_paths,
            on_route_mask,
            route_end,
        )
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
    route_lane = np.zeros(map_data.num_lanes, bool)
    route_lane[route] = True
    on_route = np.add.reduceat(route_lane[lane_seq], first_lane) / per_path  # share of each path's lanes on the route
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
