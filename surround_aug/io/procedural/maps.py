"""Procedural road networks: signalized 4-way intersections, T-junctions and straight roads with an on-ramp.

Each builder returns a :class:`RoadNetwork`: the :class:`~surround_aug.datatypes.MapData` plus the
route tables the traffic simulation needs (every route resampled every :data:`SPACING` m, the
arc-length offset of each lane in each route, the pairwise route-interaction offsets, the crossings
of crosswalks). Networks are cached per ``(kind, lanes, speed_limit, arm_length)``: all scenes of one
variant share one map object, so its drivable-area union is built once.

Conventions (all in the scene frame, m): driving on the right; inside one carriageway lane ``k = 0``
is the innermost (leftmost) lane, its left neighbour is ``k - 1`` and its right neighbour ``k + 1``.
An intersection arm at angle ``phi`` carries incoming lanes on the left of the outward ray (local
``y > 0``, travelling towards the centre) and exit lanes on its right (local ``y < 0``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import shapely

from surround_aug.datatypes import MapData, Polylines, StaticObjects, StaticObjectType
from surround_aug.datatypes.builders import map_from_centerlines
from surround_aug.geometry.polylines import arc_length, polyline_headings, resample_by_spacing
from surround_aug.geometry.se2 import rotation_matrix, wrap_angle

#: Arc-length spacing (m) of the resampled route polylines.
SPACING = 0.5
#: Lane width (m).
LANE_WIDTH = 3.5
#: Crosswalk width (m) along the road, and how far it extends onto each sidewalk (m).
CROSSWALK_WIDTH = 3.0
SIDEWALK_EXTENT = 2.0
#: Comfortable lateral acceleration (m/s^2) that sets the curve speed, and the deceleration (m/s^2)
#: used to slow down ahead of a curve.
LATERAL_ACCEL = 2.5
CURVE_DECEL = 1.5
#: Unsignalized merges: a vehicle this far (m) before the merge point already orders itself with the other stream.
MERGE_HORIZON = 60.0
#: A vehicle that has left a shared lane still counts as a leader on it for this long (m): it is still ahead.
DIVERGE_HORIZON = 12.0

KINDS = ("intersection", "tjunction", "straight")
#: Map kinds only drawn when asked for (``ProceduralConfig.kinds`` or a situation), never by the default config:
#: ``curve`` is a two-way road with an S-bend (two arcs of :data:`CURVE_RADIUS` m and :data:`CURVE_ANGLE` rad).
EXTRA_KINDS = ("curve",)
#: Radius (m, of the road's centre line) and turn (rad) of each arc of a ``curve`` road: at the curve speed
#: (sqrt(LATERAL_ACCEL x R), ~8.7 m/s) a car turns at ~0.29 rad/s with ~2.5 m/s^2 lateral acceleration for ~2.4 s.
CURVE_RADIUS = 30.0
CURVE_ANGLE = np.deg2rad(40.0)
TURN_STRAIGHT, TURN_LEFT, TURN_RIGHT = 0, 1, 2


@dataclass(frozen=True, eq=False)
class RoadNetwork:
    """A map with its route tables. ``R`` routes, ``L`` lanes, ``N`` samples per route, ``C`` crosswalks.

    Attributes:
        kind: one of :data:`KINDS`.
        map: the :class:`MapData` (scene frame).
        routes: lane-index sequence of each route, entry lane first.
        route_turn: ``(R,)`` int8, ``TURN_STRAIGHT / TURN_LEFT / TURN_RIGHT``.
        route_connector: ``(R,)`` int64, the route's connector lane, -1 if none.
        stop_s: ``(R,)`` float64, m, arc length of the route's stop line (NaN if unsignalized).
        signal_lane: ``(R,)`` int64, the lane whose light governs the stop line (its connector), -1 if none.
        connector_span: ``(R, 2)`` float64, m, arc-length interval of the route's connector (NaN if none).
        lane_start: ``(R, L)`` float64, m, arc length where each lane starts in each route (NaN if absent).
        lane_length: ``(L,)`` float64, m, centerline length.
        sample_lane: ``(R, N)`` int64, the lane each route sample lies on (last lane repeated as padding).
        points, heading: ``(R, N, 2)`` m and ``(R, N)`` rad, route samples every :data:`SPACING` m.
        length: ``(R,)`` float64, m.
        speed_limit, curve_speed: ``(R, N)`` float64, m/s: the lane's limit and the curvature-bound speed
            (already lowered ahead of each curve at :data:`CURVE_DECEL`).
        pair_offset: ``(R, R)`` float64, m: a vehicle at ``s_j`` on route ``j`` sits at ``s_j + pair_offset[i, j]``
            in route ``i``'s arc length (NaN where the routes share no lane).
        pair_lo, pair_hi: ``(R, R)`` float64, m: that holds while ``pair_lo[i, j] <= s_j <= pair_hi[i, j]``.
        crossing_s, crossing_q: ``(R, C)`` float64, m: where a route enters a crosswalk, and the crosswalk-axis
            coordinate of that point (NaN where it does not cross).
        crosswalk_center, crosswalk_axis: ``(C, 2)``: centre (m) and unit vector across the road.
        crosswalk_half_length: ``(C,)`` float64, m, half length along the axis (sidewalk ends included).
        crosswalk_road_half_length: ``(C,)`` float64, m, half length of the part on the road.
        lane_phase: ``(L,)`` int64, signal phase of each connector, -1 for other lanes.
        approach_lane: ``(L,)`` int64, for each connector the approach lane it leaves from, -1 for other lanes.
        connector_conflict: ``(L, L)`` bool, connectors whose areas overlap (crossing or merging), not sharing
            their approach lane.
        connector_yield: ``(L, L)`` bool, ``[c, c2]``: connector ``c`` (a left turn) yields to ``c2`` (a through
            or right movement it conflicts with, green in the same phase): a permissive left. All False with the
            default protected left phases.
        yield_s: ``(L,)`` float64, m along a yielding connector where it waits for a gap: 1 m before its
            centerline first comes within 3 m of a connector it yields to (two half widths and a margin); NaN for
            connectors that do not yield.
        left_lane, right_lane: ``(L,)`` int64, same-direction neighbour lane, -1 if none.
        routes_with_lane: ``(L, M)`` int64, routes through each lane, -1 padded.
        entry_lanes: ``(E,)`` int64, lanes where routes start (the scene border).
        parking: ``(P, 3)`` float64, parking poses ``(x, y, heading)`` off the drivable area.
        num_phases: number of signal phases (0: unsignalized).
    """

    kind: str
    map: MapData
    routes: tuple[tuple[int, ...], ...]
    route_turn: np.ndarray
    route_connector: np.ndarray
    stop_s: np.ndarray
    signal_lane: np.ndarray
    connector_span: np.ndarray
    lane_start: np.ndarray
    lane_length: np.ndarray
    sample_lane: np.ndarray
    points: np.ndarray
    heading: np.ndarray
    length: np.ndarray
    speed_limit: np.ndarray
    curve_speed: np.ndarray
    pair_offset: np.ndarray
    pair_lo: np.ndarray
    pair_hi: np.ndarray
    crossing_s: np.ndarray
    crossing_q: np.ndarray
    crosswalk_center: np.ndarray
    crosswalk_axis: np.ndarray
    crosswalk_half_length: np.ndarray
    crosswalk_road_half_length: np.ndarray
    lane_phase: np.ndarray
    approach_lane: np.ndarray
    connector_conflict: np.ndarray
    connector_yield: np.ndarray
    yield_s: np.ndarray
    left_lane: np.ndarray
    right_lane: np.ndarray
    routes_with_lane: np.ndarray
    entry_lanes: np.ndarray
    parking: np.ndarray
    num_phases: int

    @property
    def num_routes(self) -> int:
        return len(self.routes)


@dataclass
class _Lane:
    centerline: np.ndarray
    lane_id: str
    speed: float
    connector: bool = False
    phase: int = -1
    turn: int = -1
    arm: int = -1
    source: int = -1
    left: int = -1
    right: int = -1


@dataclass
class _Draft:
    """Mutable scratch for building one network (never leaves this module)."""

    lanes: list[_Lane]
    routes: list[tuple[tuple[int, ...], int]]  # (lanes, turn)
    crosswalks: list[
        tuple[np.ndarray, np.ndarray, float, float, float]
    ]  # centre, axis, half len, road half len, half w
    stop_lines: list[tuple[np.ndarray, int]]
    drivable: list[np.ndarray]
    statics: list[tuple[float, float, float, float, float, int]]
    parking: list[tuple[float, float, float]]
    num_phases: int = 0


def _line(p0, p1, spacing: float = 10.0) -> np.ndarray:
    p0, p1 = np.asarray(p0, float), np.asarray(p1, float)
    n = max(2, int(np.ceil(np.linalg.norm(p1 - p0) / spacing)) + 1)
    return p0 + np.linspace(0.0, 1.0, n)[:, None] * (p1 - p0)


def _bezier(p0, h0: float, p3, h3: float, num: int = 21) -> np.ndarray:
    """Cubic Bezier ``(num, 2)`` from ``p0`` leaving at heading ``h0`` to ``p3`` arriving at heading ``h3``."""
    p0, p3 = np.asarray(p0, float), np.asarray(p3, float)
    chord = np.linalg.norm(p3 - p0)
    turn = abs(float(wrap_angle(h3 - h0)))
    c = chord * (1.0 / 3.0 + 0.06 * turn / (np.pi / 2))
    p1 = p0 + c * np.array([np.cos(h0), np.sin(h0)])
    p2 = p3 - c * np.array([np.cos(h3), np.sin(h3)])
    t = np.linspace(0.0, 1.0, num)[:, None]
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2 + t**3 * p3


def _add_lane(d: _Draft, lane: _Lane) -> int:
    d.lanes.append(lane)
    return len(d.lanes) - 1


def _link_carriageway(d: _Draft, lanes: list[int]) -> None:
    """Neighbour links inside one carriageway ordered innermost first."""
    for k in range(len(lanes) - 1):
        d.lanes[lanes[k]].right = lanes[k + 1]
        d.lanes[lanes[k + 1]].left = lanes[k]


def _intersection_draft(
    arm_angles: tuple[float, ...],
    phases: dict[tuple[int, int], int],
    n_in: int,
    n_out: int,
    arm_length: float,
    speed: float,
) -> _Draft:
    """Arms at ``arm_angles`` (rad); ``phases[(arm, turn)]`` is the signal phase of that movement."""
    w = LANE_WIDTH
    box = max(n_in, n_out) * w + 1.0  # box edge (m from the centre)
    edge = box + CROSSWALK_WIDTH + 1.0  # stop lines / arm start
    d = _Draft([], [], [], [], [], [], [])
    d.num_phases = max(phases.values()) + 1
    arm_in, arm_out = [], []
    rng = np.random.default_rng([len(arm_angles), n_in, int(arm_length)])
    for a, phi in enumerate(arm_angles):
        rot = rotation_matrix(phi)

        def world(x, y, rot=rot):
            return np.asarray([x, y], float) @ rot.T

        ins = [
            _add_lane(
                d,
                _Lane(
                    _line(world(edge + arm_length, (k + 0.5) * w), world(edge, (k + 0.5) * w)), f"arm{a}_in{k}", speed
                ),
            )
            for k in range(n_in)
        ]
        outs = [
            _add_lane(
                d,
                _Lane(
                    _line(world(edge, -(k + 0.5) * w), world(edge + arm_length, -(k + 0.5) * w)),
                    f"arm{a}_out{k}",
                    speed,
                ),
            )
            for k in range(n_out)
        ]
        _link_carriageway(d, ins)
        _link_carriageway(d, outs)
        arm_in.append(ins)
        arm_out.append(outs)
        for k, lane in enumerate(ins):
            d.stop_lines.append((np.stack([world(edge, k * w), world(edge, (k + 1) * w)]), lane))
        half = (n_in + n_out) * w / 2 + SIDEWALK_EXTENT
        centre = world(box + CROSSWALK_WIDTH / 2, (n_in - n_out) * w / 2)
        axis = rot @ np.array([0.0, 1.0])
        d.crosswalks.append((centre, axis, half, half - SIDEWALK_EXTENT, CROSSWALK_WIDTH / 2))
        bay = rng.uniform(edge + 15.0, edge + arm_length - 60.0)  # a parking bay on the incoming shoulder
        for x in bay + 7.5 * np.arange(6):
            d.parking.append((*world(x, n_in * w + 2.1), phi + np.pi))
        for x in rng.uniform(edge + 10.0, edge + arm_length - 10.0, size=2):
            cx, cy = world(x, n_in * w + 0.9)
            d.statics.append((cx, cy, phi, 0.4, 0.4, StaticObjectType.TRAFFIC_CONE))
        bx, by = world(rng.uniform(edge + 10.0, edge + arm_length - 10.0), -(n_out * w + 1.0))
        d.statics.append((bx, by, phi, 2.0, 0.5, StaticObjectType.BARRIER))
    hull = shapely.MultiPoint(
        [
            world_pt
            for a, phi in enumerate(arm_angles)
            for world_pt in (
                np.array([edge, n_in * w]) @ rotation_matrix(phi).T,
                np.array([edge, -n_out * w]) @ rotation_matrix(phi).T,
            )
        ]
    ).convex_hull
    d.drivable.append(np.asarray(hull.exterior.coords)[:-1])
    for a, phi_a in enumerate(arm_angles):
        h_in = phi_a + np.pi
        turns = {b: float(wrap_angle(phi_b - h_in)) for b, phi_b in enumerate(arm_angles) if b != a}
        has_left = any(t > 0.3 for t in turns.values())
        # lane 0 is a dedicated left-turn lane where the approach has a left turn; the others go straight,
        # aligned on the rightmost exit lanes, and the rightmost one may also turn right
        through = [k for k in range(n_in) if not (has_left and k == 0)][-n_out:]
        for b, phi_b in enumerate(arm_angles):
            if a == b:
                continue
            turn_angle = turns[b]
            if abs(turn_angle) < 0.3:
                turn = TURN_STRAIGHT
                pairs = [(k, j + n_out - len(through)) for j, k in enumerate(through)]
            elif turn_angle > 0:
                turn, pairs = TURN_LEFT, [(0, 0)]
            else:
                turn, pairs = TURN_RIGHT, [(n_in - 1, n_out - 1)]
            for k_in, k_out in pairs:
                lin, lout = arm_in[a][k_in], arm_out[b][k_out]
                p0, p3 = d.lanes[lin].centerline[-1], d.lanes[lout].centerline[0]
                lateral = abs(float(np.cos(h_in) * (p3 - p0)[1] - np.sin(h_in) * (p3 - p0)[0]))
                curve = _line(p0, p3, 5.0) if turn == TURN_STRAIGHT and lateral < 0.1 else _bezier(p0, h_in, p3, phi_b)
                conn = _add_lane(
                    d,
                    _Lane(
                        curve,
                        f"conn{a}_{k_in}_to{b}_{k_out}",
                        speed,
                        connector=True,
                        phase=phases[(a, turn)],
                        turn=turn,
                        arm=a,
                        source=lin,
                    ),
                )
                d.routes.append(((lin, conn, lout), turn))
    return d


def _straight_draft(n: int, road_length: float, speed: float) -> _Draft:
    w = LANE_WIDTH
    d = _Draft([], [], [], [], [], [], [])
    merge_x = 0.45 * road_length
    fwd_a = [
        _add_lane(d, _Lane(_line((0.0, -(k + 0.5) * w), (merge_x, -(k + 0.5) * w)), f"fwd{k}a", speed))
        for k in range(n)
    ]
    fwd_b = [
        _add_lane(d, _Lane(_line((merge_x, -(k + 0.5) * w), (road_length, -(k + 0.5) * w)), f"fwd{k}b", speed))
        for k in range(n)
    ]
    bwd = [
        _add_lane(d, _Lane(_line((road_length, (k + 0.5) * w), (0.0, (k + 0.5) * w)), f"bwd{k}", speed))
        for k in range(n)
    ]
    for group in (fwd_a, fwd_b, bwd):
        _link_carriageway(d, group)
    ramp_start = np.array([merge_x - 110.0, -(n - 0.5) * w - 16.0])
    ramp_pts = np.concatenate(
        [
            _line(ramp_start, ramp_start + [20.0, 0.0], 5.0)[:-1],
            _bezier(ramp_start + [20.0, 0.0], 0.0, (merge_x, -(n - 0.5) * w), 0.0, 31),
        ]
    )
    ramp = _add_lane(d, _Lane(ramp_pts, "ramp", min(speed, 13.9)))
    for k in range(n):
        d.routes.append(((fwd_a[k], fwd_b[k]), TURN_STRAIGHT))
        d.routes.append(((bwd[k],), TURN_STRAIGHT))
    d.routes.append(((ramp, fwd_b[n - 1]), TURN_STRAIGHT))
    rng = np.random.default_rng([n, int(road_length)])
    for x in rng.uniform(15.0, road_length - 70.0) + 7.5 * np.arange(8):
        d.parking.append((x, n * w + 2.1, np.pi))
    if road_length - 60.0 > merge_x + 20.0:  # a short road (a scene of a few seconds) has no room for them
        for x in rng.uniform(merge_x + 20.0, road_length - 60.0) + 7.5 * np.arange(5):
            d.parking.append((x, -(n * w + 2.1), 0.0))
    for x in rng.uniform(10.0, road_length - 10.0, size=3):
        d.statics.append((x, n * w + 0.9, 0.0, 0.4, 0.4, StaticObjectType.TRAFFIC_CONE))
    d.statics.append((merge_x - 5.0, -(n - 0.5) * w - 4.0, 0.0, 3.0, 0.5, StaticObjectType.BARRIER))  # the gore
    return d


def _s_bend(road_length: float, radius: float, angle: float, spacing: float = SPACING) -> np.ndarray:
    """Centre line ``(N, 2)`` of an S-bend road from the origin along +x: straight for 35 % of ``road_length``, an arc
    of ``radius`` turning left by ``angle``, 15 m straight, an arc turning right by ``angle``, then straight until the
    polyline is ``road_length`` long."""
    first = 0.35 * road_length
    arc = radius * angle
    pieces = [np.linspace(0.0, first, int(first // spacing) + 2)[:, None] * [1.0, 0.0]]
    position, heading = np.array([first, 0.0]), 0.0
    for length, curvature in ((arc, 1.0 / radius), (15.0, 0.0), (arc, -1.0 / radius)):
        step = np.linspace(0.0, length, int(length // spacing) + 2)[1:]
        h = heading + curvature * step
        if curvature:
            xy = position + np.stack([np.sin(h) - np.sin(heading), np.cos(heading) - np.cos(h)], -1) / curvature
        else:
            xy = position + step[:, None] * [np.cos(heading), np.sin(heading)]
        pieces.append(xy)
        position, heading = xy[-1], float(h[-1])
    rest = road_length - first - 2 * arc - 15.0
    step = np.linspace(0.0, max(rest, spacing), int(max(rest, spacing) // spacing) + 2)[1:]
    pieces.append(position + step[:, None] * [np.cos(heading), np.sin(heading)])
    return np.concatenate(pieces)


def _offset(line: np.ndarray, distance: float) -> np.ndarray:
    """``line`` ``(N, 2)`` shifted ``distance`` m to its left (negative: right), along each point's normal."""
    heading = polyline_headings(line)
    return line + distance * np.stack([-np.sin(heading), np.cos(heading)], -1)


def _curve_draft(n: int, road_length: float, speed: float) -> _Draft:
    """A two-way road with an S-bend (:func:`_s_bend`): ``n`` lanes per direction, no junction, cones on the verge,
    a lay-by of 5 parking bays before the bend."""
    w = LANE_WIDTH
    d = _Draft([], [], [], [], [], [], [])
    centre = _s_bend(road_length, CURVE_RADIUS, CURVE_ANGLE)
    fwd = [_add_lane(d, _Lane(_offset(centre, -(k + 0.5) * w), f"fwd{k}", speed)) for k in range(n)]
    bwd = [_add_lane(d, _Lane(_offset(centre, (k + 0.5) * w)[::-1].copy(), f"bwd{k}", speed)) for k in range(n)]
    for group in (fwd, bwd):
        _link_carriageway(d, group)
    for k in range(n):
        d.routes.append(((fwd[k],), TURN_STRAIGHT))
        d.routes.append(((bwd[k],), TURN_STRAIGHT))
    verge = _offset(centre, -(n * w + 0.9))
    for i in np.linspace(0, len(verge) - 1, 5).astype(int)[1:-1]:
        d.statics.append((verge[i, 0], verge[i, 1], 0.0, 0.4, 0.4, StaticObjectType.TRAFFIC_CONE))
    rng = np.random.default_rng([n, int(road_length), 1])
    for x in rng.uniform(10.0, 0.35 * road_length - 45.0) + 7.5 * np.arange(5):  # a lay-by before the bend
        d.parking.append((x, -(n * w + 2.1), 0.0))
    return d


def _pair_tables(routes, lane_start, lane_length, stop_s):
    r = len(routes)
    off = np.full((r, r), np.nan)
    lo = np.full((r, r), np.nan)
    hi = np.full((r, r), np.nan)
    for i, ri in enumerate(routes):
        for j, rj in enumerate(routes):
            shared = [lane for lane in rj if lane in ri]
            if not shared:
                continue
            first, last = shared[0], shared[-1]
            off[i, j] = lane_start[i, first] - lane_start[j, first]
            start_j = lane_start[j, first]
            merge = ri.index(first) > 0 and rj.index(first) > 0 and ri[ri.index(first) - 1] != rj[rj.index(first) - 1]
            signalized = np.isfinite(stop_s[i]) or np.isfinite(stop_s[j])
            lo[i, j] = start_j - MERGE_HORIZON if merge and not signalized else start_j
            hi[i, j] = lane_start[j, last] + lane_length[last] + (DIVERGE_HORIZON if last != ri[-1] else 0.0)
    return off, lo, hi


def _conflicts(map_data: MapData, lanes: list[_Lane]) -> np.ndarray:
    """Connector pairs whose swept corridors (centerline +- 1.5 m, a truck's half width plus margin)
    intersect, among connectors that leave from different lanes."""
    n = len(lanes)
    out = np.zeros((n, n), bool)
    conn = [i for i, ln in enumerate(lanes) if ln.connector]
    polys = {i: shapely.buffer(shapely.LineString(map_data.centerlines[i]), 1.5, cap_style="flat") for i in conn}
    for x, i in enumerate(conn):
        for j in conn[x + 1 :]:
            if lanes[i].source != lanes[j].source and shapely.intersects(polys[i], polys[j]):
                out[i, j] = out[j, i] = True
    return out


def _yields(lanes: list[_Lane], conflict: np.ndarray) -> np.ndarray:
    """``(L, L)`` bool: a left-turn connector yields to each conflicting through or right connector of another arm
    that is green in its phase (only under a permissive signal plan; a protected left has a phase of its own)."""
    phase = np.asarray([ln.phase for ln in lanes])
    turn = np.asarray([ln.turn for ln in lanes])
    arm = np.asarray([ln.arm for ln in lanes])
    same = (phase[:, None] == phase[None]) & (phase[:, None] >= 0) & (arm[:, None] != arm[None])
    return conflict & same & (turn[:, None] == TURN_LEFT) & (turn[None] != TURN_LEFT) & (turn[None] >= 0)


def _yield_points(map_data: MapData, gives_way: np.ndarray) -> np.ndarray:
    """``(L,)`` m along each yielding connector where it waits (see :attr:`RoadNetwork.yield_s`)."""
    out = np.full(len(gives_way), np.nan)
    for c in np.flatnonzero(gives_way.any(1)):
        line = map_data.centerlines[c]
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(line, axis=0), axis=1))])
        others = shapely.MultiLineString([map_data.centerlines[o] for o in np.flatnonzero(gives_way[c])])
        near = shapely.distance(shapely.points(line), others) < 3.0
        out[c] = max(float(arc[np.argmax(near)]) - 1.0, 0.0) if near.any() else np.nan
    return out


def check_shoulder_width(width: float) -> None:
    """Raise unless ``width`` (m) is a finite number >= 0 (``build_network``'s and ``ProceduralConfig``'s check)."""
    if not (np.isfinite(width) and width >= 0.0):
        raise ValueError(f"shoulder_width must be a finite number of m >= 0, got {width}")


def _shoulders(lanes: list[_Lane], width: float) -> list[np.ndarray]:
    """Drivable strips ``width`` m wide on the right of every lane without a right neighbour (each carriageway's
    outer edge, and at an intersection every connector's right side: a right turn's is its curb return).

    Each strip is the polygon between the lane's right boundary and that boundary offset ``width`` m further right.
    """
    strips = []
    for lane in lanes:
        if lane.right >= 0:
            continue
        inner = _offset(lane.centerline, -LANE_WIDTH / 2)
        outer = _offset(lane.centerline, -LANE_WIDTH / 2 - width)
        strips.append(np.concatenate([inner, outer[::-1]]))
    return strips


def _finish(kind: str, d: _Draft, shoulder_width: float = 0.0) -> RoadNetwork:
    lanes = d.lanes
    if shoulder_width > 0.0:
        d.drivable.extend(_shoulders(lanes, shoulder_width))
    nl = len(lanes)
    ids = [ln.lane_id for ln in lanes]
    succ = sorted({(rt[k], rt[k + 1]) for rt, _ in d.routes for k in range(len(rt) - 1)})
    left = [(i, ln.left) for i, ln in enumerate(lanes) if ln.left >= 0]
    right = [(i, ln.right) for i, ln in enumerate(lanes) if ln.right >= 0]
    statics = np.asarray(d.statics, float).reshape(-1, 6)
    static_objects = StaticObjects(
        position=statics[:, :2].copy(),
        heading=statics[:, 2].copy(),
        size=statics[:, 3:5].copy(),
        object_type=statics[:, 5].astype(np.int8),
    )
    crosswalk_polys = []
    for centre, axis, half, _, half_w in d.crosswalks:
        normal = np.array([-axis[1], axis[0]])
        crosswalk_polys.append(
            np.stack(
                [centre + sa * half * axis + sn * half_w * normal for sa, sn in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
            )
        )
    map_data = map_from_centerlines(
        [ln.centerline for ln in lanes],
        width=LANE_WIDTH,
        successors=succ,
        left_neighbors=left,
        right_neighbors=right,
        speed_limit=[ln.speed for ln in lanes],
        is_connector=[ln.connector for ln in lanes],
        lane_ids=ids,
        crosswalks=Polylines.from_list(crosswalk_polys) if crosswalk_polys else Polylines.empty(),
        stop_lines=np.asarray([s for s, _ in d.stop_lines], float).reshape(-1, 2, 2),
        stop_line_lane=np.asarray([lane for _, lane in d.stop_lines], np.int64),
        drivable_areas=Polylines.from_list(d.drivable) if d.drivable else Polylines.empty(),
        static_objects=static_objects,
    )
    lane_length = np.array([arc_length(ln.centerline)[-1] for ln in lanes])
    routes = tuple(rt for rt, _ in d.routes)
    nr = len(routes)
    lane_start = np.full((nr, nl), np.nan)
    polys, sample_lanes = [], []
    for i, rt in enumerate(routes):
        pts = np.concatenate([lanes[rt[0]].centerline] + [lanes[ln].centerline[1:] for ln in rt[1:]])
        starts = np.concatenate([[0.0], np.cumsum(lane_length[list(rt)])[:-1]])
        lane_start[i, list(rt)] = starts
        res = resample_by_spacing(pts, SPACING)
        polys.append(res)
        s = np.arange(len(res)) * SPACING
        sample_lanes.append(np.asarray(rt)[np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(rt) - 1)])
    n = max(len(p) for p in polys)
    points = np.stack([np.concatenate([p, np.repeat(p[-1:], n - len(p), 0)]) for p in polys])
    sample_lane = np.stack([np.concatenate([sl, np.repeat(sl[-1:], n - len(sl))]) for sl in sample_lanes])
    heading = np.stack([polyline_headings(p) for p in points])
    for i, p in enumerate(polys):  # the padding keeps the last real heading
        heading[i, len(p) - 1 :] = heading[i, len(p) - 2]
    length = np.array([(len(p) - 1) * SPACING for p in polys])
    speed_limit = np.asarray([ln.speed for ln in lanes])[sample_lane]
    curvature = np.abs(np.gradient(np.unwrap(heading, axis=1), SPACING, axis=1))
    curvature = np.maximum(curvature, np.maximum(np.roll(curvature, 1, 1), np.roll(curvature, -1, 1)))
    v2 = np.minimum(LATERAL_ACCEL / np.maximum(curvature, 1e-6), 40.0**2)
    s = np.arange(n) * SPACING
    # v(s)^2 = min over s' >= s of v_c(s')^2 + 2 b (s' - s): a reversed running minimum
    ahead = np.minimum.accumulate((v2 + 2 * CURVE_DECEL * s)[:, ::-1], axis=1)[:, ::-1]
    curve_speed = np.sqrt(np.maximum(ahead - 2 * CURVE_DECEL * s, 0.0))
    route_turn = np.asarray([t for _, t in d.routes], np.int8)
    route_connector = np.full(nr, -1, np.int64)
    stop_s = np.full(nr, np.nan)
    signal_lane = np.full(nr, -1, np.int64)
    connector_span = np.full((nr, 2), np.nan)
    for i, rt in enumerate(routes):
        for ln in rt:
            if lanes[ln].connector:
                connector_span[i] = lane_start[i, ln], lane_start[i, ln] + lane_length[ln]
                route_connector[i] = ln
                if lanes[ln].phase >= 0:
                    stop_s[i] = lane_start[i, ln]
                    signal_lane[i] = ln
    off, lo, hi = _pair_tables(routes, lane_start, lane_length, stop_s)
    conflict = _conflicts(map_data, lanes)
    gives_way = _yields(lanes, conflict)
    nc = len(d.crosswalks)
    crossing_s = np.full((nr, nc), np.nan)
    crossing_q = np.full((nr, nc), np.nan)
    cw_center = np.asarray([c[0] for c in d.crosswalks], float).reshape(-1, 2)
    cw_axis = np.asarray([c[1] for c in d.crosswalks], float).reshape(-1, 2)
    cw_half = np.asarray([c[2] for c in d.crosswalks], float)
    cw_road = np.asarray([c[3] for c in d.crosswalks], float)
    for c, (centre, axis, _, road_half, half_w) in enumerate(d.crosswalks):
        rel = points - centre
        q = rel @ axis
        along = rel @ np.array([-axis[1], axis[0]])
        inside = (np.abs(q) <= road_half) & (np.abs(along) <= half_w + 1.0)
        hit = inside.any(1)
        first = inside.argmax(1)
        crossing_s[hit, c] = first[hit] * SPACING
        crossing_q[hit, c] = q[hit, first[hit]]
    members = [[i for i, rt in enumerate(routes) if ln in rt] for ln in range(nl)]
    width = max(len(m) for m in members)
    routes_with_lane = np.full((nl, width), -1, np.int64)
    for ln, m in enumerate(members):
        routes_with_lane[ln, : len(m)] = m
    return RoadNetwork(
        kind=kind,
        map=map_data,
        routes=routes,
        route_turn=route_turn,
        route_connector=route_connector,
        stop_s=stop_s,
        signal_lane=signal_lane,
        connector_span=connector_span,
        lane_start=lane_start,
        lane_length=lane_length,
        sample_lane=sample_lane,
        points=points,
        heading=heading,
        length=length,
        speed_limit=speed_limit,
        curve_speed=curve_speed,
        pair_offset=off,
        pair_lo=lo,
        pair_hi=hi,
        crossing_s=crossing_s,
        crossing_q=crossing_q,
        crosswalk_center=cw_center,
        crosswalk_axis=cw_axis,
        crosswalk_half_length=cw_half,
        crosswalk_road_half_length=cw_road,
        lane_phase=np.asarray([ln.phase for ln in lanes], np.int64),
        approach_lane=np.asarray([ln.source for ln in lanes], np.int64),
        connector_conflict=conflict,
        connector_yield=gives_way,
        yield_s=_yield_points(map_data, gives_way),
        left_lane=np.asarray([ln.left for ln in lanes], np.int64),
        right_lane=np.asarray([ln.right for ln in lanes], np.int64),
        routes_with_lane=routes_with_lane,
        entry_lanes=np.unique([rt[0] for rt in routes]).astype(np.int64),
        parking=np.asarray(d.parking, float).reshape(-1, 3),
        num_phases=d.num_phases,
    )


@lru_cache(maxsize=64)
def build_network(
    kind: str,
    lanes: int,
    speed_limit: float,
    arm_length: float,
    shoulder_width: float = 0.0,
    permissive_left: bool = False,
) -> RoadNetwork:
    """The (cached) network of one map variant.

    Args:
        kind: ``intersection`` (4 arms), ``tjunction`` (3 arms), ``straight`` (two directions and an on-ramp) or
            ``curve`` (two directions with an S-bend, :data:`EXTRA_KINDS`).
        lanes: incoming lanes per arm (2 or 3; exits have 2) or lanes per direction on a straight road.
        speed_limit: m/s.
        arm_length: m, length of each intersection arm, or of the whole straight road.
        shoulder_width: m of paved shoulder in the drivable area beyond each carriageway's outer lane edge and on
            the outside of every connector (:func:`_shoulders`); 0 = lanes and the intersection box only.
        permissive_left: a signal plan without protected left phases: each road's movements share one green, and a
            left turn yields to the oncoming traffic (:attr:`RoadNetwork.connector_yield`). The lanes are the same.
    """
    check_shoulder_width(shoulder_width)
    if kind == "intersection":
        # arms E, N, W, S; phases: E-W through+right, E-W left, N-S through+right, N-S left
        phases = {
            (a, t): (a % 2) if permissive_left else 2 * (a % 2) + (t == TURN_LEFT)
            for a in range(4)
            for t in (TURN_STRAIGHT, TURN_LEFT, TURN_RIGHT)
        }
        draft = _intersection_draft((0.0, np.pi / 2, np.pi, -np.pi / 2), phases, lanes, 2, arm_length, speed_limit)
    elif kind == "tjunction":
        # arms E, W, S (the minor road); phases: the main road through (+ W right), E left, the minor road
        phases = {
            (0, TURN_STRAIGHT): 0,
            (1, TURN_STRAIGHT): 0,
            (1, TURN_RIGHT): 0,
            (0, TURN_LEFT): 1,
            (2, TURN_LEFT): 2,
            (2, TURN_RIGHT): 2,
        }
        if permissive_left:  # the main road's left turn goes with its through traffic
            phases = {key: {0: 0, 1: 0, 2: 1}[phase] for key, phase in phases.items()}
        draft = _intersection_draft((0.0, np.pi, -np.pi / 2), phases, lanes, 2, arm_length, speed_limit)
    elif permissive_left:
        raise ValueError(f"permissive_left needs a signalized kind (intersection, tjunction), not '{kind}'")
    elif kind == "straight":
        draft = _straight_draft(lanes, arm_length, speed_limit)
    elif kind == "curve":
        draft = _curve_draft(lanes, arm_length, speed_limit)
    else:
        raise ValueError(f"unknown procedural map kind '{kind}'; expected one of {KINDS + EXTRA_KINDS}")
    return _finish(kind, draft, shoulder_width)
