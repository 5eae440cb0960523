"""Procedural road networks: map validity, lane graph, route tables, signal phases."""

from __future__ import annotations

import numpy as np
import pytest

from surround_aug.geometry.se2 import wrap_angle
from surround_aug.io.procedural.maps import LANE_WIDTH, SPACING, TURN_LEFT, TURN_RIGHT, TURN_STRAIGHT, build_network

VARIANTS = [
    ("intersection", 2),
    ("intersection", 3),
    ("tjunction", 2),
    ("straight", 2),
    ("straight", 3),
    ("curve", 2),
    ("curve", 3),
]


def _build(kind: str, lanes: int):
    return build_network(kind, lanes, 13.9, 320.0 if kind in ("straight", "curve") else 140.0)


@pytest.fixture(scope="module", params=VARIANTS, ids=lambda v: f"{v[0]}-{v[1]}")
def net(request):
    return _build(*request.param)


@pytest.mark.parametrize("kind,lanes", VARIANTS)
def test_map_validates_and_is_cached_per_variant(kind, lanes):
    net = _build(kind, lanes)
    net.map.validate("test")
    assert _build(kind, lanes) is net  # one object per variant: its drivable union is built once
    assert build_network(kind, lanes, 11.1, 320.0 if kind in ("straight", "curve") else 140.0) is not net
    with pytest.raises(ValueError, match="unknown procedural map kind"):
        build_network("roundabout", 2, 13.9, 100.0)


def test_routes_follow_the_lane_graph_and_are_continuous(net):
    succ = {tuple(e) for e in net.map.successors.tolist()}
    for r, lanes in enumerate(net.routes):
        assert all((a, b) in succ for a, b in zip(lanes[:-1], lanes[1:], strict=True))
        n = int(round(net.length[r] / SPACING)) + 1
        steps = np.linalg.norm(np.diff(net.points[r, :n], axis=0), axis=-1)
        assert steps.max() <= SPACING + 1e-6  # no jump between consecutive lanes
        # consecutive lanes join: end of one centerline = start of the next
        for a, b in zip(lanes[:-1], lanes[1:], strict=True):
            assert np.allclose(net.map.centerlines[a][-1], net.map.centerlines[b][0], atol=1e-6)


def test_neighbours_are_parallel_same_direction_one_lane_apart(net):
    for a, b in np.concatenate([net.map.left_neighbors, net.map.right_neighbors]).tolist():
        ca, cb = net.map.centerlines[a], net.map.centerlines[b]
        ha = np.arctan2(*(ca[-1] - ca[0])[::-1])
        hb = np.arctan2(*(cb[-1] - cb[0])[::-1])
        assert abs(wrap_angle(ha - hb)) < 1e-6
        assert np.isclose(np.linalg.norm(ca[0] - cb[0]), LANE_WIDTH) and np.isclose(
            net.lane_length[a], net.lane_length[b]
        )
    for a, b in net.map.left_neighbors.tolist():  # the left neighbour lies to the left
        ca, cb = net.map.centerlines[a], net.map.centerlines[b]
        d = ca[-1] - ca[0]
        assert d[0] * (cb[0] - ca[0])[1] - d[1] * (cb[0] - ca[0])[0] > 0


def test_pair_offsets_map_to_the_same_world_point(net):
    """Where routes i and j share a lane, s_j on j and s_j + offset on i are the same point."""
    checked = 0
    for i in range(net.num_routes):
        for j in range(net.num_routes):
            shared = [ln for ln in net.routes[j] if ln in net.routes[i]]
            if not shared:
                assert np.isnan(net.pair_offset[i, j])
                continue
            lane = shared[0]
            for u in (0.0, 0.5 * net.lane_length[lane]):
                s_j = net.lane_start[j, lane] + u
                s_i = s_j + net.pair_offset[i, j]
                p_j = net.points[j, int(round(s_j / SPACING))]
                p_i = net.points[i, int(round(s_i / SPACING))]
                assert np.linalg.norm(p_i - p_j) < 0.6
                checked += 1
    assert checked > 0


def test_turn_connectors_are_curved(net):
    if net.kind in ("straight", "curve"):  # no junction
        assert not net.map.is_connector.any() and net.num_phases == 0
        assert len(net.map.successors) or net.kind == "curve"  # the straight road's on-ramp merges
        return
    turns = set(net.route_turn.tolist())
    assert {TURN_STRAIGHT, TURN_LEFT, TURN_RIGHT} <= turns
    for r, lanes in enumerate(net.routes):
        conn = [ln for ln in lanes if net.map.is_connector[ln]]
        assert len(conn) == 1
        before, c, after = (net.map.centerlines[ln] for ln in lanes)

        def direction(p, q):
            return np.arctan2(q[1] - p[1], q[0] - p[0])

        change = wrap_angle(direction(*after[:2]) - direction(*before[-2:]))
        expected = {TURN_STRAIGHT: 0.0, TURN_LEFT: np.pi / 2, TURN_RIGHT: -np.pi / 2}[int(net.route_turn[r])]
        assert abs(change - expected) < 1e-6
        # the connector leaves and joins tangentially (within half a sampling segment's turn)
        assert abs(wrap_angle(direction(*c[:2]) - direction(*before[-2:]))) < 0.1
        assert abs(wrap_angle(direction(*c[-2:]) - direction(*after[:2]))) < 0.1


def test_signal_phases_never_release_crossing_movements(net):
    if net.kind in ("straight", "curve"):  # no junction
        return
    conn = np.flatnonzero(net.map.is_connector)
    phase = net.lane_phase[conn]
    assert (phase >= 0).all()
    conflict = net.connector_conflict[np.ix_(conn, conn)]
    assert conflict.any()  # there are crossing movements to separate
    assert not (conflict & (phase[:, None] == phase[None])).any()
    # a left turn crosses some through movement
    turn_of = dict(zip(net.route_connector.tolist(), net.route_turn.tolist(), strict=True))
    left = np.array([turn_of[c] == TURN_LEFT for c in conn])
    through = np.array([turn_of[c] == TURN_STRAIGHT for c in conn])
    assert conflict[np.ix_(left, through)].any()


def test_stop_lines_crosswalks_and_drivable_area(net):
    if net.kind in ("straight", "curve"):  # no junction
        assert len(net.map.stop_lines) == 0
    else:
        approach = {rt[0] for rt in net.routes}
        assert set(net.map.stop_line_lane.tolist()) == approach
        for seg, lane in zip(net.map.stop_lines, net.map.stop_line_lane, strict=True):  # at the lane's end
            assert np.linalg.norm(seg.mean(0) - net.map.centerlines[lane][-1]) < 1e-6
        assert len(net.map.crosswalks) == net.num_phases if net.kind == "tjunction" else len(net.map.crosswalks) == 4
        assert net.map.drivable_mask(np.zeros((1, 2)))[0]  # the intersection box is drivable
        assert np.isfinite(net.crossing_s).any(1).all()  # every route crosses a crosswalk
    for r in range(net.num_routes):
        n = int(round(net.length[r] / SPACING)) + 1
        assert net.map.drivable_mask(net.points[r, :n], 0.1).all()
    parked = net.parking[:, :2]
    assert len(parked) and not net.map.drivable_mask(parked, 0.5).any()
    assert len(net.map.static_objects) and np.isin(net.map.static_objects.object_type, (1, 2)).all()
    assert np.isfinite(net.map.speed_limit).all()


def test_curve_speed_respects_lateral_acceleration_and_braking(net):
    s = np.arange(net.points.shape[1]) * SPACING
    v = net.curve_speed
    assert (np.diff(v**2, axis=1) >= -2 * 1.5 * SPACING - 1e-6).all()  # never needs more than 1.5 m/s^2 to slow
    for r in np.flatnonzero(net.route_turn != TURN_STRAIGHT):
        assert v[r].min() < 7.0  # turns are slow
    assert s[-1] > 0


@pytest.mark.parametrize("lanes", [2, 3])
def test_the_curve_road_is_an_s_bend_of_two_arcs(lanes):
    from surround_aug.io.procedural.maps import CURVE_ANGLE, CURVE_RADIUS, EXTRA_KINDS, KINDS, LATERAL_ACCEL

    assert "curve" in EXTRA_KINDS and "curve" not in KINDS  # never drawn by the default config
    net = _build("curve", lanes)
    assert net.num_routes == 2 * lanes and net.num_phases == 0
    for r in range(net.num_routes):
        heading = np.unwrap(net.heading[r])
        valid = np.arange(len(heading)) * SPACING < net.length[r]
        turn = heading[valid] - heading[0]
        # an S-bend is point-symmetric: both directions bend left by the angle first, then back
        np.testing.assert_allclose(turn.max(), CURVE_ANGLE, atol=0.02)
        assert turn.min() > -0.02
        np.testing.assert_allclose(turn[-1], 0.0, atol=0.02)  # back to the first heading: net turn 0
        # each lane's arcs are the centre line's offset by its distance: radii R - o and R + o (inside / outside)
        rate = np.gradient(heading[valid], SPACING)
        curvature = np.abs(rate)
        offset = (r // 2 + 0.5) * LANE_WIDTH
        medians = sorted(
            float(np.median(1.0 / np.abs(rate[sel]))) for sel in (rate > 0.5 / CURVE_RADIUS, rate < -0.5 / CURVE_RADIUS)
        )
        np.testing.assert_allclose(medians, [CURVE_RADIUS - offset, CURVE_RADIUS + offset], rtol=0.05)
        # the curve speed keeps the lateral acceleration at the bound in the arcs
        in_arc = curvature > 0.5 / CURVE_RADIUS
        lateral = net.curve_speed[r, : valid.sum()][in_arc] ** 2 * curvature[in_arc]
        assert lateral.max() < LATERAL_ACCEL * 1.3


def _outside(net, lanes, distance: float) -> np.ndarray:
    """Points ``distance`` m right of the right edge of ``lanes`` (their centre lines offset, the end points left
    out: they lie on a strip's end edge), ``(P, 2)``."""
    from surround_aug.geometry.polylines import polyline_headings

    pts = []
    for lane in lanes:
        line = net.map.centerlines[lane]
        heading = polyline_headings(line)
        pts.append((line - (LANE_WIDTH / 2 + distance) * np.stack([-np.sin(heading), np.cos(heading)], -1))[1:-1])
    return np.concatenate(pts)


@pytest.mark.parametrize("kind,lanes", VARIANTS)
def test_a_shoulder_widens_the_drivable_area_beyond_the_outer_lanes_only(kind, lanes):
    length = 320.0 if kind in ("straight", "curve") else 140.0
    plain, paved = build_network(kind, lanes, 13.9, length), build_network(kind, lanes, 13.9, length, 1.0)
    has_right = set(paved.map.right_neighbors[:, 0].tolist())
    outer = [i for i in range(paved.map.num_lanes) if i not in has_right]
    assert paved.map.drivable_mask(_outside(paved, outer, 0.7)).all()  # on the 1 m shoulder
    assert not paved.map.drivable_mask(_outside(paved, outer, 1.6)).all()  # the shoulder ends
    if kind == "curve":  # nothing else lies beside a curved road's outer lanes
        assert not plain.map.drivable_mask(_outside(plain, outer, 0.7)).any()
        assert not paved.map.drivable_mask(_outside(paved, outer, 1.6)).any()
    if kind == "intersection":  # a right turn's curb return is paved too
        right_turns = [rt[1] for rt, turn in zip(paved.routes, paved.route_turn, strict=True) if turn == TURN_RIGHT]
        assert right_turns and paved.map.drivable_mask(_outside(paved, right_turns, 0.7)).all()
        assert not plain.map.drivable_mask(_outside(plain, right_turns, 0.7)).all()
    assert not paved.map.drivable_mask(paved.parking[:, :2], 0.5).any()  # parked cars stay off it
    assert len(paved.map.drivable_areas) > len(plain.map.drivable_areas)
    assert plain.map.num_lanes == paved.map.num_lanes  # the lanes themselves are the same


@pytest.mark.parametrize("width", [-0.5, float("nan")])
def test_a_shoulder_width_must_be_a_non_negative_number(width):
    from surround_aug.io.procedural import ProceduralConfig

    with pytest.raises(ValueError, match="shoulder_width"):
        build_network("straight", 2, 13.9, 320.0, width)
    with pytest.raises(ValueError, match="shoulder_width"):
        ProceduralConfig(shoulder_width=width)
