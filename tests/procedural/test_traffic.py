"""The traffic simulation on hand-built situations with known outcomes."""

from __future__ import annotations

import numpy as np
import pytest
import shapely

from surround_aug.datatypes import TrafficLight
from surround_aug.io.procedural.generator import _poses_from_sim
from surround_aug.io.procedural.maps import LANE_WIDTH, build_network
from surround_aug.io.procedural.traffic import (
    LC_GAP,
    LC_HEADWAY,
    LC_SAFE_DECEL,
    PedestrianPlans,
    Vehicles,
    _advance,
    light_states,
    pedestrian_plans,
    simulate,
)

DT = 0.1


@pytest.fixture(scope="module")
def road():
    return build_network("straight", 2, 13.9, 400.0)


@pytest.fixture(scope="module")
def crossing():
    return build_network("intersection", 2, 13.9, 140.0)


def route_of(net, *lane_ids: str) -> int:
    lanes = tuple(net.map.lane_index[i] for i in lane_ids)
    return net.routes.index(lanes)


def vehicles(n: int, **fields) -> Vehicles:
    base = dict(
        route=np.zeros(n, np.int64),
        s=np.zeros(n),
        v=np.zeros(n),
        length=np.full(n, 4.5),
        width=np.full(n, 1.9),
        speed_factor=np.ones(n),
        speed_cap=np.full(n, np.inf),
        lateral_bias=np.zeros(n),
        a_max=np.full(n, 1.5),
        b_comf=np.full(n, 2.0),
        s0=np.full(n, 2.0),
        headway=np.full(n, 1.2),
        arrival=np.zeros(n),
        queue_prev=np.full(n, -1, np.int64),
        lc_time=np.full(n, np.inf),
        lc_left=np.zeros(n, bool),
        lc_pick=np.zeros(n),
        lc_duration=np.full(n, 4.0),
        lc_headway=np.full(n, LC_HEADWAY),
        lc_safe_decel=np.full(n, LC_SAFE_DECEL),
    )
    base.update({k: np.asarray(v) for k, v in fields.items()})
    return Vehicles(**base)


def no_peds(t: int) -> PedestrianPlans:
    z = np.zeros((0, t))
    return PedestrianPlans(
        np.zeros((0, t, 2)), np.zeros((0, t, 2)), z, z.astype(bool), np.zeros(0, np.int64), z, z.astype(bool)
    )


def unknown_lights(net, t: int, value=TrafficLight.UNKNOWN) -> np.ndarray:
    return np.full((net.map.num_lanes, t), value, np.int8)


def test_advance_is_exact_and_never_reverses():
    s, v = _advance(np.array([0.0, 0.0]), np.array([10.0, 2.0]), np.array([1.0, -4.0]), 1.0)
    assert np.allclose(s, [10.5, 0.5]) and np.allclose(v, [11.0, 0.0])  # 2^2 / (2 * 4) = 0.5 m to stop


def test_free_road_reaches_the_desired_speed(road):
    t = 301
    veh = vehicles(1, route=[route_of(road, "fwd0a", "fwd0b")], v=[5.0])
    sim = simulate(road, veh, unknown_lights(road, t), no_peds(t), DT, t, 3)
    assert sim.valid.all()
    assert abs(sim.v[0, -1] - 13.9) < 0.3 and sim.v.max() <= 13.9 + 1e-9
    assert (np.diff(sim.s[0]) >= 0).all() and (np.diff(sim.v[0]) >= -1e-9).all()
    # s is the integral of v (constant acceleration between decisions): trapezoid rule within 1 cm/step
    assert np.allclose(np.diff(sim.s[0]), 0.5 * (sim.v[0, 1:] + sim.v[0, :-1]) * DT, atol=0.01)


def test_follower_stops_behind_a_crawling_leader(road):
    t = 301
    r = route_of(road, "fwd0a", "fwd0b")
    veh = vehicles(2, route=[r, r], s=[100.0, 40.0], v=[0.0, 12.0], speed_cap=[0.1, np.inf])
    sim = simulate(road, veh, unknown_lights(road, t), no_peds(t), DT, t, 3)
    bumper = sim.s[0] - sim.s[1] - 4.5
    assert bumper.min() > 1.0  # never closer than most of s0
    assert sim.v[1, -1] < 0.3 and 2.0 <= bumper[-1] <= 4.5


def test_red_light_stops_at_the_line_and_green_releases(crossing):
    t = 301
    r = int(np.flatnonzero(crossing.route_turn == 0)[0])
    stop = crossing.stop_s[r]
    lights = unknown_lights(crossing, t, TrafficLight.RED)
    lights[:, 150:] = TrafficLight.GREEN
    veh = vehicles(1, route=[r], s=[stop - 60.0], v=[10.0])
    sim = simulate(crossing, veh, lights, no_peds(t), DT, t, 3)
    front = sim.s[0] + 2.25
    assert front[:150].max() <= stop + 0.3 and front[149] > stop - 5.0 and sim.v[0, 149] < 0.3
    assert front[-1] > stop + 10.0  # drove on after the light turned green


def test_yellow_is_run_only_when_stopping_is_too_hard(crossing):
    t = 61
    r = int(np.flatnonzero(crossing.route_turn == 0)[0])
    stop = crossing.stop_s[r]
    lights = unknown_lights(crossing, t, TrafficLight.YELLOW)
    near = vehicles(1, route=[r], s=[stop - 2.25 - 8.0], v=[12.0])  # 12^2 / (2 * 3.5) = 20.6 m > 8 m: go
    far = vehicles(1, route=[r], s=[stop - 2.25 - 50.0], v=[12.0])
    assert (simulate(crossing, near, lights, no_peds(t), DT, t, 3).s[0, -1] + 2.25) > stop + 5.0
    assert (simulate(crossing, far, lights, no_peds(t), DT, t, 3).s[0, -1] + 2.25) <= stop + 0.3


def test_vehicle_yields_to_a_pedestrian_on_its_crosswalk(crossing):
    t = 151
    r = int(np.flatnonzero(crossing.route_turn == 0)[0])
    c = int(np.flatnonzero(np.isfinite(crossing.crossing_s[r]))[-1])  # the exit-side crosswalk
    s_in, q = crossing.crossing_s[r, c], crossing.crossing_q[r, c]
    lights = unknown_lights(crossing, t, TrafficLight.GREEN)
    veh = vehicles(1, route=[r], s=[s_in - 50.0], v=[8.0])
    pos = np.broadcast_to(crossing.crosswalk_center[c] + q * crossing.crosswalk_axis[c], (1, t, 2)).copy()
    ped = PedestrianPlans(
        pos,
        np.zeros((1, t, 2)),
        np.zeros((1, t)),
        np.ones((1, t), bool),
        np.array([c]),
        np.full((1, t), q),
        np.ones((1, t), bool),
    )
    stopped = simulate(crossing, veh, lights, ped, DT, t, 3)
    assert (stopped.s[0] + 2.25).max() < s_in - 0.2 and stopped.v[0, -1] < 0.3
    free = simulate(crossing, veh, lights, no_peds(t), DT, t, 3)
    assert free.s[0, -1] + 2.25 > s_in + 10.0
    # a pedestrian on the far half of a wide crosswalk does not stop it
    far = ped.__class__(ped.position, ped.velocity, ped.heading, ped.valid, ped.crosswalk, ped.q + 6.0, ped.on_road)
    assert simulate(crossing, veh, lights, far, DT, t, 3).s[0, -1] + 2.25 > s_in + 10.0


def test_lane_change_is_smooth_and_moves_one_lane(road):
    t = 101
    r0 = route_of(road, "fwd0a", "fwd0b")
    veh = vehicles(
        1, route=[r0], s=[20.0], v=[10.0], lc_time=[0.0], lc_left=[False], lc_duration=[4.0], speed_factor=[10.0 / 13.9]
    )
    sim = simulate(road, veh, unknown_lights(road, t), no_peds(t), DT, t, 3)
    assert sim.route[0, -1] == route_of(road, "fwd1a", "fwd1b")  # fwd1 is fwd0's right neighbour
    pos, heading, vel = _poses_from_sim(road, sim.route, sim.s, sim.lateral, sim.lateral_rate, sim.v)
    y = pos[0, :, 1]
    assert np.isclose(y[0], -0.5 * LANE_WIDTH) and np.isclose(y[-1], -1.5 * LANE_WIDTH)
    assert (np.diff(y) <= 1e-9).all()  # monotone to the right
    moving = np.abs(np.diff(y)) > 1e-6
    assert 3.5 <= moving.sum() * DT <= 4.1  # over the drawn duration
    # peak lateral speed of a quintic over 4 s: 15/8 * 3.5 / 4 m/s
    assert np.isclose(np.abs(vel[0, :, 1]).max(), 15 / 8 * LANE_WIDTH / 4, rtol=0.02)
    fd = np.gradient(y, DT)
    assert np.allclose(fd, vel[0, :, 1], atol=0.05)  # velocity is the derivative of the position
    assert np.allclose(heading[0], np.arctan2(vel[0, :, 1], vel[0, :, 0]), atol=1e-6)


def test_no_lane_change_into_an_occupied_gap(road):
    t = 101
    r0, r1 = route_of(road, "fwd0a", "fwd0b"), route_of(road, "fwd1a", "fwd1b")
    # the neighbour drives alongside at the same speed for the whole run
    veh = vehicles(
        2,
        route=[r0, r1],
        s=[20.0, 21.0],
        v=[10.0, 10.0],
        lc_time=[0.0, np.inf],
        lc_left=[False, False],
        speed_factor=[10.0 / 13.9, 10.0 / 13.9],
    )
    sim = simulate(road, veh, unknown_lights(road, t), no_peds(t), DT, t, 3)
    assert (sim.route[0] == r0).all() and (sim.lateral[0] == 0).all()
    # with the neighbour 60 m ahead it changes at once
    veh2 = vehicles(
        2,
        route=[r0, r1],
        s=[20.0, 80.0],
        v=[10.0, 10.0],
        lc_time=[0.0, np.inf],
        lc_left=[False, False],
        speed_factor=[10.0 / 13.9, 10.0 / 13.9],
    )
    assert simulate(road, veh2, unknown_lights(road, t), no_peds(t), DT, t, 3).route[0, 1] == r1


def test_lane_change_acceptance_is_the_changers_own_headway(road):
    """A leader 11 m ahead (centres) in the target lane at the same speed leaves a 6.5 m bumper gap: a changer
    needing LC_GAP + 0.6 s x 10 m/s = 8 m stays, one needing 2 + 0.3 x 10 = 5 m changes at the first check."""
    t = 41
    r0, r1 = route_of(road, "fwd0a", "fwd0b"), route_of(road, "fwd1a", "fwd1b")
    assert LC_GAP == 2.0 and 11.0 - 4.5 < LC_GAP + 0.6 * 10.0 and 11.0 - 4.5 >= LC_GAP + 0.3 * 10.0
    for lc_headway, changes in ((0.6, False), (0.3, True)):
        veh = vehicles(
            2,
            route=[r0, r1],
            s=[20.0, 31.0],
            v=[10.0, 10.0],
            lc_time=[0.0, np.inf],
            speed_factor=[10.0 / 13.9, 10.0 / 13.9],
            lc_headway=[lc_headway, 0.6],
        )
        sim = simulate(road, veh, unknown_lights(road, t), no_peds(t), DT, t, 3)
        assert bool(sim.route[0, 1] == r1) is changes
        assert bool((sim.route[0] == r1).any()) is changes


def test_lane_change_acceptance_is_the_changers_own_safe_deceleration(road):
    """A follower 13 m behind at the same speed (bumper gap 8.5 m, the gap test's 8 m passed) would have to brake at
    2.9 m/s^2 by its IDM: a changer with MOBIL's b_safe = 2 m/s^2 stays, one accepting 8 m/s^2 changes."""
    from surround_aug.io.procedural.traffic import idm_accel

    t = 41
    r0, r1 = route_of(road, "fwd0a", "fwd0b"), route_of(road, "fwd1a", "fwd1b")
    s_changer, s_follower, v = 40.0, 27.0, 10.0
    gap = s_changer - s_follower - 4.5
    braking = -float(idm_accel(np.array(v), 15.0, np.array(gap), np.array(0.0), 1.5, 2.0, 2.0, 1.2))
    assert gap >= LC_GAP + 0.6 * v and 2.0 < braking < 8.0  # the gap test passes; only the braking decides
    for safe_decel, changes in ((2.0, False), (8.0, True)):
        veh = vehicles(
            2,
            route=[r0, r1],
            s=[s_changer, s_follower],
            v=[v, v],
            lc_time=[0.0, np.inf],
            speed_factor=[v / 13.9, v / 13.9],
            lc_safe_decel=[safe_decel, LC_SAFE_DECEL],
        )
        sim = simulate(road, veh, unknown_lights(road, t), no_peds(t), DT, t, 3)
        assert bool(sim.route[0, 1] == r1) is changes


def test_arrivals_enter_at_the_border_in_queue_order(road):
    t = 101
    r = route_of(road, "fwd0a", "fwd0b")
    veh = vehicles(2, route=[r, r], arrival=[2.0, 2.0], queue_prev=[-1, 0], v=[0.0, 0.0])
    sim = simulate(road, veh, unknown_lights(road, t), no_peds(t), DT, t, 3)
    first = np.flatnonzero(sim.valid[0])[0]
    second = np.flatnonzero(sim.valid[1])[0]
    assert 2.0 <= first * DT <= 2.0 + 0.3 + 1e-9 and sim.s[0, first] < 2.0
    assert second > first  # the second waits until the first has cleared the entry
    both = sim.valid[0] & sim.valid[1]
    assert (sim.s[0, both] - sim.s[1, both] - 4.5 > 0).all()


def test_light_states_follow_the_cycle():
    times = np.array([0.0, 5.5, 7.5, 8.0, 16.5, 21.9, 22.0])
    state, walk = light_states(times, 2, 0.0, green=5.0, yellow=2.0, all_red=1.0, walk=4.0, clearance=2.0)
    g, y, r = TrafficLight.GREEN, TrafficLight.YELLOW, TrafficLight.RED
    assert state[0].tolist() == [g, y, r, r, r, r, g]
    assert state[1].tolist() == [r, r, r, g, r, r, r]
    assert walk.tolist() == [False, False, False, False, True, False, False]


def test_pedestrian_plans_cross_during_walk_windows(crossing):
    times = np.arange(0, 40.0, DT)
    rng = np.random.default_rng(0)
    peds = pedestrian_plans(crossing, times, np.array([[5.0, 10.0]]), 3.0, rng)
    assert len(peds.crosswalk) > 0
    speed = np.linalg.norm(peds.velocity, axis=-1)
    for p in range(len(peds.crosswalk)):
        moving = np.flatnonzero(speed[p] > 0)
        assert 5.0 <= times[moving[0]] <= 10.0 + DT  # starts walking inside the window
        assert ((speed[p][moving] >= 1.0) & (speed[p][moving] <= 1.7)).all()
        # walks along the crosswalk axis, from one end to beyond the other
        q = peds.q[p, peds.valid[p]]
        assert abs(q[0]) == pytest.approx(crossing.crosswalk_half_length[peds.crosswalk[p]])
        assert np.sign(q[-1]) == -np.sign(q[0]) and abs(q[-1]) >= crossing.crosswalk_half_length[peds.crosswalk[p]]


@pytest.fixture(scope="module")
def permissive():
    return build_network("intersection", 2, 13.9, 140.0, permissive_left=True)


def test_a_permissive_plan_lets_lefts_yield_only_to_oncoming_through_and_right_movements(crossing, permissive):
    """The same lanes with 2 phases instead of 4; each yielding connector is a left turn, and what it yields to is a
    conflicting non-left of another arm, green in the same phase. Protected phases yield nowhere."""
    assert crossing.num_phases == 4 and permissive.num_phases == 2 and not crossing.connector_yield.any()
    np.testing.assert_array_equal(crossing.map.lane_ids, permissive.map.lane_ids)
    lefts = {int(c) for r, c in enumerate(permissive.route_connector) if permissive.route_turn[r] == 1}
    turn_of = {int(c): int(permissive.route_turn[r]) for r, c in enumerate(permissive.route_connector) if c >= 0}
    rows, cols = np.nonzero(permissive.connector_yield)
    assert len(rows) and set(rows.tolist()) <= lefts and all(turn_of[c] != 1 for c in cols.tolist())
    assert (permissive.lane_phase[rows] == permissive.lane_phase[cols]).all()
    assert permissive.connector_conflict[rows, cols].all()
    arm = np.array([str(i).split("_")[0] for i in permissive.map.lane_ids])  # conn<arm>_...
    assert (arm[rows] != arm[cols]).all()
    yielding = np.unique(rows)
    assert np.isfinite(permissive.yield_s[yielding]).all() and np.isnan(np.delete(permissive.yield_s, yielding)).all()
    assert (permissive.yield_s[yielding] < permissive.lane_length[yielding]).all()
    with pytest.raises(ValueError, match="permissive_left needs a signalized kind"):
        build_network("straight", 2, 13.9, 300.0, permissive_left=True)


@pytest.mark.parametrize("lanes", [2, 3])
@pytest.mark.parametrize("permissive_left", [False, True])
def test_opposing_lefts_pass_nose_to_nose(lanes, permissive_left):
    """The two left turns of one road (E and W, or N and S) are green together in both plans; their centrelines stay
    more than 3 m apart (two half widths and a margin), so neither waits for the other (no conflict, no yield), while
    each still conflicts with the oncoming through movement."""
    net = build_network("intersection", lanes, 13.9, 140.0, permissive_left=permissive_left)
    ids = [str(i) for i in net.map.lane_ids]
    lefts = ((0, 3), (2, 1), (1, 0), (3, 2))  # (arm, exit arm) of each left turn: connector conn<arm>_0_to<exit>_0
    conn = {pair: ids.index(f"conn{pair[0]}_0_to{pair[1]}_0") for pair in lefts}
    for first, second in (((0, 3), (2, 1)), ((1, 0), (3, 2))):
        x, y = conn[first], conn[second]
        assert net.lane_phase[x] == net.lane_phase[y]
        assert not net.connector_conflict[x, y] and not net.connector_yield[x, y] and not net.connector_yield[y, x]
        gap = shapely.LineString(net.map.centerlines[x]).distance(shapely.LineString(net.map.centerlines[y]))
        assert gap > 3.0
    through = [i for i, name in enumerate(ids) if name.startswith("conn2_") and "_to0_" in name]  # W -> E
    assert through and net.connector_conflict[conn[(0, 3)], through].all()


def _left_against_oncoming(net):
    """A left-turn route and an oncoming through route whose connector it yields to."""
    for r in np.flatnonzero(net.route_turn == 1):
        c = net.route_connector[r]
        for o in np.flatnonzero(
            (net.route_turn == 0) & np.isin(net.route_connector, np.flatnonzero(net.connector_yield[c]))
        ):
            return int(r), int(o)
    raise AssertionError("no yielding left")


@pytest.mark.parametrize("oncoming_s_before_line, waits", [(80.0, True), (20.0, False), (130.0, False)])
def test_a_permissive_left_waits_in_the_box_for_an_oncoming_gap(permissive, oncoming_s_before_line, waits):
    """On green, a left turn 25 m before its stop line at 8 m/s (there in about 3 s), and an oncoming car at 12 m/s.
    80 m out, the car is 4-5 s from its connector when the turner arrives: the turner pulls in to its yield point,
    stops there, and turns once the car is through. 20 m out the car is through before the turner arrives, 130 m
    out (10.8 s) it is beyond the gap: the turner never stops. The boxes never overlap."""
    from surround_aug.geometry.boxes import box_corners, boxes_overlap

    t = 151
    left, through = _left_against_oncoming(permissive)
    lights = unknown_lights(permissive, t, TrafficLight.GREEN)
    s0 = [permissive.stop_s[left] - 2.25 - 25.0, permissive.stop_s[through] - 2.25 - oncoming_s_before_line]
    veh = vehicles(2, route=[left, through], s=s0, v=[8.0, 12.0], speed_factor=[8.0 / 13.9, 12.0 / 13.9])
    sim = simulate(permissive, veh, lights, no_peds(t), DT, t, 3)
    conn = permissive.route_connector[left]
    yield_point = permissive.connector_span[left, 0] + permissive.yield_s[conn]
    stopped = sim.v[0] < 0.3
    assert bool(stopped.any()) is waits
    if waits:  # where it waited: inside the box, within its standstill gap s0 = 2 m of its yield point
        front = sim.s[0, stopped] + 2.25
        assert (front > permissive.stop_s[left]).all()
        assert (front <= yield_point + 0.3).all() and (front > yield_point - 3.0).all()
    assert sim.s[0, -1] > permissive.connector_span[left, 1]  # through the turn by the end
    pos, heading, _ = _poses_from_sim(permissive, sim.route, sim.s, sim.lateral, sim.lateral_rate, sim.v)
    for k in range(t):
        if sim.valid[:, k].all():
            a, b = (box_corners(pos[i, k], heading[i, k], 4.5, 1.9) for i in (0, 1))
            assert not boxes_overlap(a, b), f"overlap at step {k}"
