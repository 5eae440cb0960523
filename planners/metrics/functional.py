"""nuPlan's closed-loop metrics as pure functions of one :class:`ClosedLoopEpisode`.

Every function is numpy, vectorized over steps, tracks and corners (shapely for the
point-in-polygon work). Dependencies are passed as arrays: compute the at-fault
collisions once with :func:`ego_at_fault_collisions` and hand its ``at_fault_frames``
and ``first_collision_step`` to :func:`time_to_collision_within_bound`.

Conventions (nuPlan's, see PLUTO_NUPLAN_SPEC.md §7): boxes, TTC, progress and driving
direction use the ego's box centre; "ahead/behind" angles are measured from the rear
axle; speeds are ``|rear-axle velocity|``. Where the scene format lacks a nuPlan layer
the nearest equivalent is used: roadblocks are the groups of lanes joined by
left/right-neighbour edges, and the INTERSECTION layer is the set of lane connectors.
"""

from __future__ import annotations

import weakref
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
import shapely
from scipy.signal import savgol_filter

from planners.metrics.episode import ClosedLoopEpisode
from surround_aug.datatypes import AgentType, MapData
from surround_aug.geometry.boxes import box_corners, boxes_overlap
from surround_aug.geometry.se2 import wrap_angle

# --- thresholds (nuPlan config values) -------------------------------------------------------------------------------
STOPPED_SPEED = 0.05  # m/s, collision classification
REAR_ANGLE = np.deg2rad(150.0)  # rad, track behind the ego
AHEAD_ANGLE = np.deg2rad(30.0)  # rad, TTC candidate ahead
DRIVABLE_MAX_VIOLATION = 0.3  # m
DIRECTION_WINDOW_S = 1.0  # s
DIRECTION_COMPLIANCE = 2.0  # m
DIRECTION_VIOLATION = 6.0  # m
PROGRESS_THRESHOLD = 2.0  # m, score_progress_threshold (config; the doc says 0.1)
MIN_PROGRESS_RATIO = 0.2
TTC_BOUND = 0.95  # s, strict
TTC_TIMES = np.arange(0.1, 3.0, 0.1)  # s, 0.1 ... 2.9
TTC_STOPPED_SPEED = 5e-3  # m/s
MAX_OVERSPEED = 2.23  # m/s
COMFORT_BOUNDS = {
    "lon_acceleration": (-4.05, 2.40),  # m/s^2
    "lat_acceleration": (-4.89, 4.89),  # m/s^2
    "jerk": (-8.37, 8.37),  # m/s^3
    "lon_jerk": (-4.13, 4.13),  # m/s^3
    "yaw_rate": (-0.95, 0.95),  # rad/s
    "yaw_acceleration": (-1.93, 1.93),  # rad/s^2
}
#: At-fault collision thresholds per group (VRU, vehicle, static object): score factor max(0, 1 - n / (thr + 1)).
COLLISION_GROUP_THRESHOLDS = np.array([0.0, 0.0, 1.0])
#: Weights of the weighted CLS-NR metrics (config `closed_loop_nonreactive_agents_weighted_average.yaml`).
CLS_WEIGHTS = {
    "ego_progress_along_expert_route": 5.0,
    "time_to_collision_within_bound": 5.0,
    "speed_limit_compliance": 4.0,
    "ego_is_comfortable": 2.0,
}
CLS_MULTIPLIERS = (
    "no_ego_at_fault_collisions",
    "drivable_area_compliance",
    "ego_is_making_progress",
    "driving_direction_compliance",
)
METRIC_NAMES = CLS_MULTIPLIERS + tuple(CLS_WEIGHTS)
#: Per-scenario 0/1 flags kept next to the metrics: not metrics, no weight; each aggregates to a count of its 0 rows.
FLAG_COLUMNS = ("speed_limit_known",)
FLAG_COUNTS = {"speed_limit_known": "scenarios_without_speed_limit"}
#: Every per-scenario column of :func:`score_episode`: the metrics, the scenario's CLS-NR, the flags.
SCENARIO_COLUMNS = (*METRIC_NAMES, "score", *FLAG_COLUMNS)


class CollisionType(IntEnum):
    """nuPlan's collision classes, in priority order."""

    STOPPED_EGO = 0
    STOPPED_TRACK = 1
    ACTIVE_REAR = 2
    ACTIVE_FRONT = 3
    ACTIVE_LATERAL = 4


class TrackGroup(IntEnum):
    """Groups with their own at-fault threshold."""

    VRU = 0
    VEHICLE = 1
    OBJECT = 2


# --- map helpers (cached per MapData object) --------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _LaneGeometry:
    polygons: np.ndarray  # (L,) shapely polygons, prepared
    seg_start: np.ndarray  # (S, 2) centerline segment starts, m
    seg_vec: np.ndarray  # (S, 2)
    seg_lane: np.ndarray  # (S,) int64
    seg_arc0: np.ndarray  # (S,) arc length of the segment start along its lane, m
    lane_first_seg: np.ndarray  # (L,) int64 index of each lane's first segment
    lane_length: np.ndarray  # (L,) m
    roadblock: np.ndarray  # (L,) int64 group of lanes joined by neighbour edges
    baselines: np.ndarray  # (L,) shapely centerline linestrings


_GEOMETRY_CACHE: weakref.WeakKeyDictionary[MapData, _LaneGeometry] = weakref.WeakKeyDictionary()


def lane_geometry(map_data: MapData) -> _LaneGeometry:
    """Lane polygons, centerline segments and roadblock groups of a map (cached per map object)."""
    cached = _GEOMETRY_CACHE.get(map_data)
    if cached is not None:
        return cached
    n = map_data.num_lanes
    polys = np.array([shapely.Polygon(map_data.lane_polygon(i)) for i in range(n)], dtype=object)
    polys = np.array([p if p.is_valid else shapely.make_valid(p) for p in polys], dtype=object)
    shapely.prepare(polys)
    pts, off = map_data.centerlines.points, map_data.centerlines.offsets
    lane_of_point = np.repeat(np.arange(n), np.diff(off))
    keep = np.ones(len(pts), bool)
    keep[off[1:] - 1] = False
    seg_start = pts[keep]
    seg_vec = pts[np.flatnonzero(keep) + 1] - seg_start
    seg_lane = lane_of_point[keep].astype(np.int64)
    seg_len = np.linalg.norm(seg_vec, axis=-1)
    lane_first_seg = (off[:-1] - np.arange(n)).astype(np.int64)
    cum = np.cumsum(seg_len)
    lane_total_before = np.where(lane_first_seg > 0, cum[np.maximum(lane_first_seg - 1, 0)], 0.0)
    seg_arc0 = cum - seg_len - lane_total_before[seg_lane]
    lane_length = np.bincount(seg_lane, weights=seg_len, minlength=n)
    roadblock = map_data.roadblocks
    baselines = shapely.linestrings(pts, indices=lane_of_point) if n else np.zeros(0, object)
    geom = _LaneGeometry(
        polys, seg_start, seg_vec, seg_lane, seg_arc0, lane_first_seg, lane_length, roadblock, baselines
    )
    _GEOMETRY_CACHE[map_data] = geom
    return geom


def lanes_containing(map_data: MapData, points: np.ndarray) -> np.ndarray:
    """``(..., L)`` bool: which lane polygons contain (or touch) each point ``(..., 2)`` m."""
    geom = lane_geometry(map_data)
    pts = np.asarray(points, float)
    flat = pts.reshape(-1, 2)
    if map_data.num_lanes == 0:
        return np.zeros((*pts.shape[:-1], 0), bool)
    inside = shapely.intersects_xy(geom.polygons[None, :], flat[:, 0:1], flat[:, 1:2])
    return inside.reshape(*pts.shape[:-1], map_data.num_lanes)


def _nearest_segment_per_lane(geom: _LaneGeometry, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """For points ``(N, 2)``: per lane the nearest segment ``(N, L)`` int64 and its projection parameter ``(N, L)``."""
    rel = points[:, None, :] - geom.seg_start[None]
    len2 = np.maximum((geom.seg_vec**2).sum(-1), 1e-12)
    u = np.clip((rel * geom.seg_vec[None]).sum(-1) / len2, 0.0, 1.0)  # (N, S)
    d2 = ((rel - u[..., None] * geom.seg_vec[None]) ** 2).sum(-1)
    lane_min = np.minimum.reduceat(d2, geom.lane_first_seg, axis=1)  # (N, L)
    s_idx = np.broadcast_to(np.arange(d2.shape[1]), d2.shape)
    is_min = d2 <= lane_min[:, geom.seg_lane]
    best = np.minimum.reduceat(np.where(is_min, s_idx, d2.shape[1]), geom.lane_first_seg, axis=1)
    return best, np.take_along_axis(u, best, axis=1)


def assign_lanes(map_data: MapData, points: np.ndarray, headings: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The lane each pose is in, and its arc length along that lane's baseline.

    Among the lanes whose polygon contains the point, the one whose baseline heading is
    closest to ``headings`` wins. Points ``(N, 2)`` m, headings ``(N,)`` rad.
    Returns ``lane (N,)`` int64 (-1 off every lane) and ``arc (N,)`` m (NaN off-lane).
    """
    points = np.asarray(points, float).reshape(-1, 2)
    n = len(points)
    if map_data.num_lanes == 0 or n == 0:
        return np.full(n, -1, np.int64), np.full(n, np.nan)
    geom = lane_geometry(map_data)
    inside = lanes_containing(map_data, points)  # (N, L)
    seg, u = _nearest_segment_per_lane(geom, points)
    seg_heading = np.arctan2(geom.seg_vec[seg, 1], geom.seg_vec[seg, 0])  # (N, L)
    diff = np.where(inside, np.abs(wrap_angle(seg_heading - np.asarray(headings, float).reshape(-1, 1))), np.inf)
    lane = diff.argmin(-1)
    found = np.isfinite(diff[np.arange(n), lane])
    s = seg[np.arange(n), lane]
    arc = geom.seg_arc0[s] + u[np.arange(n), lane] * np.linalg.norm(geom.seg_vec[s], axis=-1)
    return np.where(found, lane, -1).astype(np.int64), np.where(found, arc, np.nan)


def ego_corners(episode: ClosedLoopEpisode) -> np.ndarray:
    """``(T, 4, 2)`` m, the ego box corners (FL, RL, RR, FR) in the scene frame."""
    return box_corners(episode.ego_center, episode.ego_heading, episode.ego_length, episode.ego_width)


def ego_speed(episode: ClosedLoopEpisode) -> np.ndarray:
    """``(T,)`` m/s, ``|rear-axle velocity|``."""
    return np.linalg.norm(episode.ego_velocity, axis=-1)


def ego_lane_context(episode: ClosedLoopEpisode, corners: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """Per step, whether the ego is within a common or connected set of lanes, and whether it is in an intersection.

    ``in_common (T,)`` bool: some lane holds all four corners, or two lanes joined by a successor
    edge hold every corner between them (nuPlan's ``get_common_or_connected_route_objs_of_corners``).
    ``in_intersection (T,)`` bool: some corner lies in a lane connector.
    """
    corners = ego_corners(episode) if corners is None else corners
    inside = lanes_containing(episode.map, corners)  # (T, 4, L)
    common = inside.all(1).any(-1)
    succ = episode.map.successors
    if len(succ):
        pair = inside[:, :, succ[:, 0]] | inside[:, :, succ[:, 1]]  # (T, 4, E)
        common |= pair.all(1).any(-1)
    in_intersection = (inside & episode.map.is_connector[None, None, :]).any((1, 2))
    return common, in_intersection


# --- tracks: agents and static objects as one (N, T) set -------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class _Tracks:
    center: np.ndarray  # (N, T, 2) m
    heading: np.ndarray  # (N, T) rad
    length: np.ndarray  # (N, T) m
    width: np.ndarray  # (N, T) m
    speed: np.ndarray  # (N, T) m/s (0 for static objects)
    valid: np.ndarray  # (N, T) bool
    is_agent: np.ndarray  # (N,) bool
    group: np.ndarray  # (N,) int64 TrackGroup


def _tracks(episode: ClosedLoopEpisode) -> _Tracks:
    ag, so, t = episode.agents, episode.static_objects, episode.num_steps
    if ag.num_steps != t:
        raise ValueError(f"scenario {episode.scenario_id}: agents have {ag.num_steps} steps, the ego {t}")
    o = len(so)
    vru = np.isin(ag.agent_type, (AgentType.PEDESTRIAN, AgentType.BICYCLE))
    return _Tracks(
        center=np.concatenate([ag.position, np.broadcast_to(so.position[:, None], (o, t, 2))]),
        heading=np.concatenate([ag.heading, np.broadcast_to(so.heading[:, None], (o, t))]),
        length=np.concatenate([ag.size[..., 0], np.broadcast_to(so.size[:, None, 0], (o, t))]),
        width=np.concatenate([ag.size[..., 1], np.broadcast_to(so.size[:, None, 1], (o, t))]),
        speed=np.concatenate([ag.speed, np.zeros((o, t))]),
        valid=np.concatenate([ag.valid, np.ones((o, t), bool)]),
        is_agent=np.concatenate([np.ones(ag.num_agents, bool), np.zeros(o, bool)]),
        group=np.concatenate([np.where(vru, TrackGroup.VRU, TrackGroup.VEHICLE), np.full(o, TrackGroup.OBJECT)]).astype(
            np.int64
        ),
    )


def _relative_angle(episode: ClosedLoopEpisode, centers: np.ndarray) -> np.ndarray:
    """``|angle|`` (rad) between the ego heading and the rear-axle -> track-centre vector; centers ``(N, T, 2)``."""
    d = centers - episode.ego_rear_axle[None, :, :2]
    return np.abs(wrap_angle(np.arctan2(d[..., 1], d[..., 0]) - episode.ego_heading[None]))


@dataclass(frozen=True, eq=False)
class CollisionResult:
    """New collisions of one episode (a track counts once, at its first overlapping step).

    Attributes:
        track: ``(K,)`` int64 row in agents then static objects (``A + o``).
        step: ``(K,)`` int64 simulation step of the collision.
        collision_type: ``(K,)`` int64 :class:`CollisionType`.
        at_fault: ``(K,)`` bool.
        group: ``(K,)`` int64 :class:`TrackGroup`.
        at_fault_frames: ``(T,)`` bool, an at-fault collision starts at that step.
        first_collision_step: ``(N,)`` int64 per track, ``T`` (never) where it never collides.
        score: no_ego_at_fault_collisions in {0, 0.5, 1}.
    """

    track: np.ndarray
    step: np.ndarray
    collision_type: np.ndarray
    at_fault: np.ndarray
    group: np.ndarray
    at_fault_frames: np.ndarray
    first_collision_step: np.ndarray
    score: float


def ego_at_fault_collisions(episode: ClosedLoopEpisode, in_common_lanes: np.ndarray | None = None) -> CollisionResult:
    """Classify every new ego collision (nuPlan's ``no_ego_at_fault_collisions``).

    ``in_common_lanes``: ``(T,)`` bool from :func:`ego_lane_context` (computed when omitted).
    """
    t_steps = episode.num_steps
    tr = _tracks(episode)
    ego_c = ego_corners(episode)  # (T, 4, 2)
    corners = box_corners(tr.center, tr.heading, tr.length, tr.width)  # (N, T, 4, 2)
    overlap = boxes_overlap(*np.broadcast_arrays(corners, ego_c[None])) & tr.valid  # (N, T)
    hit = overlap.any(1)
    first = np.where(hit, overlap.argmax(1), t_steps).astype(np.int64)
    track = np.flatnonzero(hit)
    step = first[track]
    if in_common_lanes is None:
        in_common_lanes, _ = ego_lane_context(episode, ego_c)
    ego_v = ego_speed(episode)[step]
    trk_v = tr.speed[track, step]
    angle = _relative_angle(episode, tr.center)[track, step]
    front = shapely.linestrings(ego_c[step][:, [0, 3]])
    front_hit = shapely.intersects(front, shapely.polygons(corners[track, step]))
    ctype = np.select(
        [ego_v <= STOPPED_SPEED, ~tr.is_agent[track] | (trk_v <= STOPPED_SPEED), angle > REAR_ANGLE, front_hit],
        [CollisionType.STOPPED_EGO, CollisionType.STOPPED_TRACK, CollisionType.ACTIVE_REAR, CollisionType.ACTIVE_FRONT],
        CollisionType.ACTIVE_LATERAL,
    ).astype(np.int64)
    at_fault = np.isin(ctype, (CollisionType.STOPPED_TRACK, CollisionType.ACTIVE_FRONT)) | (
        (ctype == CollisionType.ACTIVE_LATERAL) & ~in_common_lanes[step]
    )
    group = tr.group[track]
    counts = np.bincount(group[at_fault], minlength=len(TrackGroup))
    score = float(np.prod(np.maximum(0.0, 1.0 - counts / (COLLISION_GROUP_THRESHOLDS + 1.0))))
    frames = np.zeros(t_steps, bool)
    frames[step[at_fault]] = True
    return CollisionResult(track, step, ctype, at_fault, group, frames, first, score)


def time_to_collision(
    episode: ClosedLoopEpisode,
    at_fault_frames: np.ndarray,
    first_collision_step: np.ndarray,
    in_common_lanes: np.ndarray,
    in_intersection: np.ndarray,
) -> np.ndarray:
    """``(T,)`` s, nuPlan's per-step time to collision (``inf`` where none within 2.9 s).

    Ego and track boxes move at constant speed along their headings for ``TTC_TIMES``; candidates are
    the tracks not collided so far that are ahead (< 30 deg from the rear axle), or not behind
    (<= 150 deg) while the ego is off a common lane set or in an intersection. 0 at at-fault collision
    steps; ``inf`` while the ego is stopped (<= 5e-3 m/s).
    """
    t_steps = episode.num_steps
    tr = _tracks(episode)
    speed = ego_speed(episode)
    angle = _relative_angle(episode, tr.center)  # (N, T)
    wide = (~in_common_lanes) | in_intersection
    not_collided = first_collision_step[:, None] > np.arange(t_steps)[None]
    cand = tr.valid & not_collided & ((angle < AHEAD_ANGLE) | (wide[None] & (angle <= REAR_ANGLE)))
    cand &= (speed > TTC_STOPPED_SPEED)[None]
    # coarse pre-filter: pairs that cannot meet within the horizon even moving straight at each other
    horizon = TTC_TIMES[-1]
    reach = (speed[None] + tr.speed) * horizon + np.hypot(episode.ego_length, episode.ego_width) / 2.0
    reach = reach + np.hypot(tr.length, tr.width) / 2.0
    cand &= np.linalg.norm(tr.center - episode.ego_center[None], axis=-1) < reach
    n_idx, t_idx = np.nonzero(cand)
    ttc = np.full(t_steps, np.inf)
    if len(n_idx):
        tau = TTC_TIMES[None, :, None]  # (1, K, 1)
        h_e = episode.ego_heading[t_idx]
        dir_e = np.stack([np.cos(h_e), np.sin(h_e)], -1)[:, None]  # (M, 1, 2)
        ego_c = episode.ego_center[t_idx][:, None] + speed[t_idx][:, None, None] * tau * dir_e
        h_a = tr.heading[n_idx, t_idx]
        dir_a = np.stack([np.cos(h_a), np.sin(h_a)], -1)[:, None]
        trk_c = tr.center[n_idx, t_idx][:, None] + tr.speed[n_idx, t_idx][:, None, None] * tau * dir_a
        k = len(TTC_TIMES)
        ego_box = box_corners(ego_c, np.repeat(h_e[:, None], k, 1), episode.ego_length, episode.ego_width)
        trk_box = box_corners(
            trk_c, np.repeat(h_a[:, None], k, 1), tr.length[n_idx, t_idx][:, None], tr.width[n_idx, t_idx][:, None]
        )
        hit = boxes_overlap(ego_box, trk_box)  # (M, K)
        first = np.where(hit.any(1), TTC_TIMES[hit.argmax(1)], np.inf)
        np.minimum.at(ttc, t_idx, first)
    ttc[speed <= TTC_STOPPED_SPEED] = np.inf
    ttc[at_fault_frames] = 0.0
    return ttc


def time_to_collision_within_bound(ttc: np.ndarray) -> float:
    """1 if ``min(ttc) > 0.95 s`` (strict), else 0; ``ttc`` ``(T,)`` s from :func:`time_to_collision`."""
    return float(np.min(ttc, initial=np.inf) > TTC_BOUND)


def drivable_area_compliance(episode: ClosedLoopEpisode, corners: np.ndarray | None = None) -> float:
    """0 if at some step an ego corner is >= 0.3 m outside the lanes and drivable areas, else 1."""
    corners = ego_corners(episode) if corners is None else corners
    ok = episode.map.drivable_mask(corners, tolerance=DRIVABLE_MAX_VIOLATION - 1e-9)  # (T, 4)
    return float(ok.all())


def progress_along_baseline(episode: ClosedLoopEpisode, lane: np.ndarray, arc: np.ndarray) -> np.ndarray:
    """``(T,)`` m, signed per-step progress of the ego centre along the baseline of the lane it is in.

    0 at the first step, when the lane changes, or off-lane. ``lane``/``arc`` from :func:`assign_lanes`.
    """
    same = (lane[1:] == lane[:-1]) & (lane[1:] >= 0)
    step = np.where(same, arc[1:] - np.where(same, arc[:-1], 0.0), 0.0)
    return np.concatenate([[0.0], np.nan_to_num(step)])


def driving_direction_compliance(progress: np.ndarray, dt: float) -> float:
    """1 / 0.5 / 0 for the most negative 1 s window sum of ``progress (T,)`` m below 2 m / 6 m / above."""
    n = int(round(DIRECTION_WINDOW_S / dt))
    c = np.concatenate([[0.0], np.cumsum(progress)])
    idx = np.arange(len(progress))
    window = c[idx + 1] - c[np.maximum(idx - n, 0)]  # frames i-n .. i
    worst = abs(min(float(window.min(initial=0.0)), 0.0))
    if worst < DIRECTION_COMPLIANCE:
        return 1.0
    return 0.5 if worst < DIRECTION_VIOLATION else 0.0


@dataclass(frozen=True, eq=False)
class ExpertRoute:
    """The expert route as nuPlan's baseline/roadblock list, one entry per roadblock in route order.

    Attributes:
        roadblock: ``(R,)`` int64 roadblock id (``lane_geometry(map).roadblock``), first occurrence order.
        baseline: ``(R,)`` int64 the reference lane of each roadblock: its first lane in the route (nuPlan
            takes the first route object's baseline).
        offset: ``(R,)`` m, summed baseline lengths of the earlier roadblocks.
    """

    roadblock: np.ndarray
    baseline: np.ndarray
    offset: np.ndarray


def expert_route(map_data: MapData, route_lanes: np.ndarray) -> ExpertRoute:
    """Group the ordered ``route_lanes (R,)`` into roadblocks (neighbour-joined lanes), in route order."""
    geom = lane_geometry(map_data)
    lanes = np.asarray(route_lanes, np.int64)
    blocks = geom.roadblock[lanes]
    _, first = np.unique(blocks, return_index=True)
    order = np.sort(first)  # first route lane of each roadblock, in route order
    baseline = lanes[order]
    offset = np.concatenate([[0.0], np.cumsum(geom.lane_length[baseline])[:-1]])
    return ExpertRoute(blocks[order].astype(np.int64), baseline, offset)


def route_roadblocks_containing(map_data: MapData, route: ExpertRoute, points: np.ndarray) -> np.ndarray:
    """``(N, R)`` bool: which route roadblocks hold each point ``(N, 2)`` (the point is in one of their lanes)."""
    inside = lanes_containing(map_data, np.asarray(points, float).reshape(-1, 2))  # (N, L)
    member = lane_geometry(map_data).roadblock[:, None] == route.roadblock[None]  # (L, R)
    return (inside.astype(np.int32) @ member.astype(np.int32)) > 0


def route_station(
    map_data: MapData, route_lanes: np.ndarray, points: np.ndarray, block: np.ndarray | None = None
) -> np.ndarray:
    """``(N,)`` m, distance along the route of each point ``(N, 2)``.

    Station = baseline lengths of the earlier route roadblocks + the point's projection on the baseline of
    its roadblock (``block (N,)``: index into :func:`expert_route`'s roadblocks; default the first route
    roadblock holding the point). NaN where ``block`` is -1 or, by default, the point is in no route roadblock.
    """
    route = expert_route(map_data, route_lanes)
    pts = np.asarray(points, float).reshape(-1, 2)
    if block is None:
        member = route_roadblocks_containing(map_data, route, pts)
        block = np.where(member.any(1), member.argmax(1), -1)
    return _station(map_data, route, pts, np.asarray(block, np.int64))


def _station(map_data: MapData, route: ExpertRoute, pts: np.ndarray, block: np.ndarray) -> np.ndarray:
    """:func:`route_station` for a built ``route`` and roadblock indices ``block (N,)`` (-1: NaN)."""
    k = np.maximum(block, 0)
    lines = lane_geometry(map_data).baselines[route.baseline[k]]
    arc = shapely.line_locate_point(lines, shapely.points(pts))  # shapely's LineString.project
    return np.where(block >= 0, route.offset[k] + arc, np.nan)


def route_progress(map_data: MapData, route_lanes: np.ndarray, points: np.ndarray) -> np.ndarray:
    """``(N,)`` m, nuPlan's per-frame progress of box centres ``(N, 2)`` along the expert route.

    nuPlan's ``PerFrameProgressAlongRouteComputer``: it keeps a *current* route roadblock, the first one at
    frame 0. A frame whose centre is in a lane of the current roadblock, or of a later route roadblock
    (the first such one becomes current; the roadblocks in between are skipped), is *credited*: its
    progress is its route station minus the station of the previous credited frame (frame 0 is the
    reference, projected on the first roadblock's baseline wherever it is). Every other frame - off the
    map, on a lane outside the route's roadblocks, or back in an earlier route roadblock - earns 0 and
    leaves the reference unchanged, so a credited re-entry is credited with the station gained since the
    last credited frame (upstream does the same), while an ego that leaves the route for good keeps only
    the progress made up to its last in-route frame. The station's baseline is the current roadblock's.
    Vectorized over frames; the only loop is over the route roadblocks the ego advances through.
    """
    route = expert_route(map_data, route_lanes)
    pts = np.asarray(points, float).reshape(-1, 2)
    n, r = len(pts), len(route.roadblock)
    if n == 0 or r == 0:
        return np.zeros(n)
    member = route_roadblocks_containing(map_data, route, pts)  # (N, R)
    current = np.zeros(n, np.int64)
    t0, a = 0, 0
    while a < r - 1:  # advance to a later roadblock at the first frame outside `a` but in a later one
        jump = ~member[:, a] & member[:, a + 1 :].any(1)
        jump[: t0 + 1] = False
        hits = np.flatnonzero(jump)
        if len(hits) == 0:
            break
        t0 = int(hits[0])
        a = a + 1 + int(member[t0, a + 1 :].argmax())
        current[t0:] = a
    credited = member[np.arange(n), current]
    credited[0] = True
    station = _station(map_data, route, pts, current)
    last = np.maximum.accumulate(np.where(credited, np.arange(n), 0))
    prev = np.concatenate([[0], last[:-1]])  # previous credited frame
    progress = np.where(credited, station - station[prev], 0.0)
    progress[0] = 0.0
    return progress


def ego_progress_along_expert_route(episode: ClosedLoopEpisode) -> float:
    """Ratio of ego to expert progress along the expert route (threshold 2 m); 1 without a route.

    Both totals are sums of :func:`route_progress` (ego and expert box centres): progress is credited only
    in frames whose centre lies in a lane of a route roadblock (the current one or a later one); frames
    outside earn 0. ratio = 0 if ego_total < -2 m, else ``min(1, max(ego_total, 2) / max(expert_total, 2))``.
    """
    route = np.unique(episode.route_lanes)
    if len(route) == 0 or episode.map.num_lanes == 0:
        return 1.0
    ego_total = float(route_progress(episode.map, episode.route_lanes, episode.ego_center).sum())
    expert_total = float(route_progress(episode.map, episode.route_lanes, episode.expert_center).sum())
    if ego_total < -PROGRESS_THRESHOLD:
        return 0.0
    return min(1.0, max(ego_total, PROGRESS_THRESHOLD) / max(expert_total, PROGRESS_THRESHOLD))


def ego_is_making_progress(progress_ratio: float) -> float:
    """1 if the route progress ratio is >= 0.2, else 0."""
    return float(progress_ratio >= MIN_PROGRESS_RATIO)


def lane_speed_limits(map_data: MapData) -> np.ndarray:
    """``(L,)`` m/s: a lane's own limit; a connector's is the max over its incoming and outgoing lanes
    (its own where those have none). NaN where unknown."""
    own = map_data.speed_limit.astype(float)
    succ = map_data.successors
    best = np.full(map_data.num_lanes, -np.inf)
    if len(succ):
        np.maximum.at(best, succ[:, 0], np.nan_to_num(own[succ[:, 1]], nan=-np.inf))
        np.maximum.at(best, succ[:, 1], np.nan_to_num(own[succ[:, 0]], nan=-np.inf))
    neighbour = np.where(np.isfinite(best), best, np.nan)
    return np.where(map_data.is_connector & np.isfinite(neighbour), neighbour, own)


def ego_speed_limits(episode: ClosedLoopEpisode, lane: np.ndarray) -> np.ndarray:
    """``(T,)`` m/s, the limit of the lane the ego is in per step (``lane (T,)`` from :func:`assign_lanes`);
    NaN off-lane or where the lane has no limit data."""
    limits = lane_speed_limits(episode.map)
    if len(limits) == 0:
        return np.full(len(lane), np.nan)
    return np.where(lane >= 0, limits[np.maximum(lane, 0)], np.nan)


def speed_limit_known(episode: ClosedLoopEpisode, lane: np.ndarray) -> float:
    """1 if some step of the ego lies on a lane with a known limit, else 0 (a flag, not a score)."""
    return float(np.isfinite(ego_speed_limits(episode, lane)).any())


def speed_limit_compliance(episode: ClosedLoopEpisode, lane: np.ndarray) -> float:
    """nuPlan's speed-limit score from the per-step ego lane ``(T,)``.

    Steps off-lane or without limit data are ignored (no violation can be counted there), so a scenario
    without any known limit on the ego's path scores 1.0, as in nuPlan; :func:`speed_limit_known` flags it.
    """
    limit = ego_speed_limits(episode, lane)
    known = np.isfinite(limit)
    over = np.where(known, np.maximum(ego_speed(episode) - np.where(known, limit, 0.0), 0.0), 0.0)
    if not (over > 0).any():
        return 1.0
    duration = max((episode.num_steps - 1) * episode.dt, episode.dt)
    return max(0.0, 1.0 - float(over.sum()) * episode.dt / (MAX_OVERSPEED * duration))


def _savgol(x: np.ndarray, window: int, poly: int, deriv: int = 0, delta: float = 1.0) -> np.ndarray:
    window = min(window, len(x))
    if poly >= window:
        raise ValueError(f"series of {len(x)} steps is too short for a Savitzky-Golay filter of order {poly}")
    return savgol_filter(x, window_length=window, polyorder=poly, deriv=deriv, delta=delta)


def comfort_signals(episode: ClosedLoopEpisode) -> dict[str, np.ndarray]:
    """nuPlan's smoothed comfort signals, each ``(T,)``: accelerations m/s^2, jerks m/s^3, yaw rate rad/s, yaw accel.

    Centre acceleration follows nuPlan's quirk: ``rear_x + d (omega^2 + alpha)``, y unchanged
    (``d`` = rear axle to centre, ``alpha`` the backward difference of the yaw rate).
    """
    dt = episode.dt
    omega = episode.ego_yaw_rate
    alpha = np.concatenate([[0.0], np.diff(omega) / dt])
    lon = episode.ego_acceleration[:, 0] + episode.ego_rear_to_center * (omega**2 + alpha)
    lat = episode.ego_acceleration[:, 1]
    mag = np.linalg.norm(episode.ego_acceleration, axis=-1)
    lon_s, lat_s, mag_s = (_savgol(x, 8, 2) for x in (lon, lat, mag))
    heading = np.unwrap(episode.ego_heading)
    out = {
        "lon_acceleration": lon_s,
        "lat_acceleration": lat_s,
        "jerk": _savgol(mag_s, 15, 2, 1, dt),
        "lon_jerk": _savgol(lon_s, 15, 2, 1, dt),
        "yaw_rate": _savgol(heading, 5, 2, 1, dt),
        "yaw_acceleration": _savgol(heading, 5, 3, 2, dt),
    }
    return {k: np.round(v, 8) for k, v in out.items()}


def ego_is_comfortable(episode: ClosedLoopEpisode) -> float:
    """1 if every comfort signal stays strictly within nuPlan's bounds over the episode, else 0."""
    sig = comfort_signals(episode)
    ok = all(((lo < sig[k]) & (sig[k] < hi)).all() for k, (lo, hi) in COMFORT_BOUNDS.items())
    return float(ok)


def cls_nr_score(scores: dict[str, float]) -> float:
    """One scenario's CLS-NR: product of the 4 multipliers x weighted mean of the weighted metrics (/ 16).

    Every weight always counts (a scenario without speed limits scores speed_limit_compliance 1.0);
    keys other than :data:`METRIC_NAMES` (e.g. the ``speed_limit_known`` flag) are ignored.
    """
    bad = [k for k in METRIC_NAMES if np.isnan(scores[k])]
    if bad:
        raise ValueError(f"metric(s) {', '.join(bad)} are NaN; every CLS-NR metric needs a value")
    mult = float(np.prod([scores[k] for k in CLS_MULTIPLIERS]))
    total = sum(w * scores[name] for name, w in CLS_WEIGHTS.items())
    return mult * total / sum(CLS_WEIGHTS.values())


def score_episode(episode: ClosedLoopEpisode) -> dict[str, float]:
    """Every nuPlan CLS-NR sub-score of one episode, its ``score`` (CLS-NR) and the :data:`FLAG_COLUMNS`,
    computing shared parts once."""
    corners = ego_corners(episode)
    in_common, in_intersection = ego_lane_context(episode, corners)
    col = ego_at_fault_collisions(episode, in_common)
    ttc = time_to_collision(episode, col.at_fault_frames, col.first_collision_step, in_common, in_intersection)
    lane, arc = assign_lanes(episode.map, episode.ego_center, episode.ego_heading)
    ratio = ego_progress_along_expert_route(episode)
    out = {
        "no_ego_at_fault_collisions": col.score,
        "drivable_area_compliance": drivable_area_compliance(episode, corners),
        "ego_is_making_progress": ego_is_making_progress(ratio),
        "driving_direction_compliance": driving_direction_compliance(
            progress_along_baseline(episode, lane, arc), episode.dt
        ),
        "ego_progress_along_expert_route": ratio,
        "time_to_collision_within_bound": time_to_collision_within_bound(ttc),
        "speed_limit_compliance": speed_limit_compliance(episode, lane),
        "ego_is_comfortable": ego_is_comfortable(episode),
    }
    out["score"] = cls_nr_score(out)
    out["speed_limit_known"] = speed_limit_known(episode, lane)
    return out


def _flag_column(columns: dict, name: str) -> np.ndarray:
    """A flag column ``(S,)`` (or one row's flag). Rows written before the flag existed scored a scenario
    without limits NaN, so a missing ``speed_limit_known`` is read from whether ``speed_limit_compliance``
    is finite."""
    if name in columns:
        return np.asarray(columns[name], float)
    if name == "speed_limit_known":
        return np.isfinite(np.asarray(columns["speed_limit_compliance"], float)).astype(float)
    raise KeyError(name)


def scenario_columns(row: dict) -> dict[str, float]:
    """The :data:`SCENARIO_COLUMNS` of one per-scenario row as floats (a missing flag as in :func:`_flag_column`)."""
    out = {k: float(row[k]) for k in (*METRIC_NAMES, "score")}
    return out | {name: float(_flag_column(row, name)) for name in FLAG_COLUMNS}


def aggregate_columns(columns: dict[str, np.ndarray]) -> dict[str, float]:
    """Means over scenarios of per-scenario columns ``(S,)`` (every metric and ``score``), and the flag counts.

    ``cls_nr`` = mean scenario score; ``scenarios_without_speed_limit`` = how many scenarios had no known
    limit on the ego's path (``speed_limit_known`` 0; they score speed_limit_compliance 1.0 like nuPlan).
    The flags carry no weight in any score. NaN values (rows written under the old not-applicable rule)
    are skipped in their metric's mean.
    """
    n = len(columns["score"])
    if n == 0:
        raise ValueError("no scenarios to aggregate")
    out = {}
    for name in (*METRIC_NAMES, "score"):
        vals = np.asarray(columns[name], float)
        out[name] = float(np.nanmean(vals)) if np.isfinite(vals).any() else float("nan")
    out["cls_nr"] = out.pop("score")
    out["num_scenarios"] = float(n)
    for name, key in FLAG_COUNTS.items():
        out[key] = float(np.sum(_flag_column(columns, name) == 0.0))
    return out


def aggregate_scores(rows: list[dict[str, float]]) -> dict[str, float]:
    """:func:`aggregate_columns` of per-scenario rows (dicts from :func:`score_episode`)."""
    if not rows:
        raise ValueError("no scenarios to aggregate")
    cols = [scenario_columns(r) for r in rows]
    return aggregate_columns({k: np.array([c[k] for c in cols], float) for k in SCENARIO_COLUMNS})
