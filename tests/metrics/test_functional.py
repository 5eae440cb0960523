"""nuPlan closed-loop metrics on hand-built episodes with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from planners.metrics import functional as F
from planners.metrics.episode import PACIFICA_REAR_TO_CENTER, episode_from_path
from surround_aug.datatypes import AgentType, StaticObjects
from surround_aug.datatypes.builders import map_from_centerlines, straight_road, tracks_from_positions

DT = 0.1


def straight_path(x0: float, speed: float, steps: int, y: float = 0.0, heading: float = 0.0) -> np.ndarray:
    """Rear-axle poses (T, 3) moving at ``speed`` along ``heading``."""
    s = x0 + speed * DT * np.arange(steps)
    return np.stack([s * np.cos(heading), y + s * np.sin(heading), np.full(steps, heading)], -1)


def lead_tracks(x: np.ndarray, y: np.ndarray, **kw):
    """One agent with box centre at (x[t], y[t])."""
    return tracks_from_positions(np.stack([x, y], -1)[None], DT, **kw)


def test_log_replay_scores_one():
    road = straight_road(1).replace(speed_limit=np.array([15.0]))
    ep = episode_from_path(straight_path(0.0, 10.0, 80), DT, road, route_lanes=np.array([0]))
    s = F.score_episode(ep)
    assert s == pytest.approx({**dict.fromkeys(F.METRIC_NAMES, 1.0), "score": 1.0, "speed_limit_known": 1.0})


def test_rear_ending_a_stopped_car_is_at_fault():
    road = straight_road(1)
    ego = straight_path(0.0, 10.0, 50)
    car = lead_tracks(np.full(50, 30.0), np.zeros(50))
    ep = episode_from_path(ego, DT, road, agents=car)
    col = F.ego_at_fault_collisions(ep)
    # ego front = rear + 4.049 m reaches the car's rear (30 - 2.4) when rear > 23.551 m: step 24
    assert col.step.tolist() == [24]
    assert col.collision_type.tolist() == [F.CollisionType.STOPPED_TRACK]
    assert col.at_fault.tolist() == [True] and col.score == 0.0
    assert col.at_fault_frames.nonzero()[0].tolist() == [24]
    s = F.score_episode(ep)
    assert s["no_ego_at_fault_collisions"] == 0.0 and s["score"] == 0.0
    assert s["time_to_collision_within_bound"] == 0.0


def test_rear_ended_while_stopped_is_not_at_fault():
    road = straight_road(1)
    ego = straight_path(0.0, 0.0, 40)
    x = -20.0 + 6.0 * DT * np.arange(40)  # from behind at 6 m/s
    ep = episode_from_path(ego, DT, road, agents=lead_tracks(x, np.zeros(40)))
    col = F.ego_at_fault_collisions(ep)
    assert col.collision_type.tolist() == [F.CollisionType.STOPPED_EGO]
    assert not col.at_fault.any() and col.score == 1.0
    s = F.score_episode(ep)
    assert s["no_ego_at_fault_collisions"] == 1.0
    # the road has no limits: nothing to violate -> 1.0 (nuPlan), flagged as unknown
    assert s["speed_limit_compliance"] == 1.0 and s["speed_limit_known"] == 0.0
    assert s["score"] == pytest.approx(1.0)  # (5 + 5 + 4 + 2) / 16


def test_rear_ended_while_moving_is_active_rear():
    road = straight_road(1)
    ego = straight_path(0.0, 2.0, 40)
    x = -20.0 + 9.0 * DT * np.arange(40)
    col = F.ego_at_fault_collisions(episode_from_path(ego, DT, road, agents=lead_tracks(x, np.zeros(40))))
    assert col.collision_type.tolist() == [F.CollisionType.ACTIVE_REAR] and col.score == 1.0


def test_lateral_collision_fault_depends_on_lane_keeping():
    road = straight_road(2)  # lane 0 at y=0, lane 1 at y=3.5, neighbours (not successors)
    n = 30
    # a car alongside the ego centre drifts sideways into it
    for ego_y, at_fault in ((0.0, False), (1.75, True)):
        ego = straight_path(0.0, 8.0, n, y=ego_y)
        x = PACIFICA_REAR_TO_CENTER + 8.0 * DT * np.arange(n)
        y = ego_y + np.linspace(4.5, 0.5, n)
        car = lead_tracks(x, y, heading=np.zeros((1, n)))
        col = F.ego_at_fault_collisions(episode_from_path(ego, DT, road, agents=car))
        assert col.collision_type.tolist() == [F.CollisionType.ACTIVE_LATERAL]
        assert col.at_fault.tolist() == [at_fault]


def test_a_track_counts_once_and_objects_give_half():
    road = straight_road(1)
    ego = straight_path(0.0, 5.0, 60)
    cones = StaticObjects(
        position=np.array([[10.0, 0.0]]), heading=np.zeros(1), size=np.array([[0.5, 0.5]]), object_type=np.array([2])
    )
    col = F.ego_at_fault_collisions(episode_from_path(ego, DT, road, static_objects=cones))
    assert len(col.step) == 1 and col.group.tolist() == [F.TrackGroup.OBJECT] and col.score == 0.5
    two = StaticObjects(np.array([[10.0, 0.0], [20.0, 0.0]]), np.zeros(2), np.full((2, 2), 0.5), np.array([2, 1]))
    assert F.ego_at_fault_collisions(episode_from_path(ego, DT, road, static_objects=two)).score == 0.0


def test_pedestrian_collision_is_zero():
    road = straight_road(1)
    ego = straight_path(0.0, 5.0, 40)
    ped = tracks_from_positions(
        np.stack([np.full(40, 12.0), np.linspace(-3, 3, 40)], -1)[None],
        DT,
        size=(0.5, 0.5),
        agent_type=[AgentType.PEDESTRIAN],
    )
    col = F.ego_at_fault_collisions(episode_from_path(ego, DT, road, agents=ped))
    assert col.group.tolist() == [F.TrackGroup.VRU] and col.at_fault.all() and col.score == 0.0


def test_leaving_the_road_fails_drivable_area():
    road = straight_road(1)  # edges at y = +-1.75
    n = 40
    path = straight_path(0.0, 5.0, n)
    path[:, 1] = np.linspace(0.0, 6.0, n)
    assert F.drivable_area_compliance(episode_from_path(path, DT, road)) == 0.0
    # 0.2 m over the edge is tolerated (< 0.3 m), 0.4 m is not
    for over, expected in ((0.2, 1.0), (0.4, 0.0)):
        p = straight_path(0.0, 5.0, n, y=1.75 - 2.297 / 2 + over)
        assert F.drivable_area_compliance(episode_from_path(p, DT, road)) == expected


@pytest.mark.parametrize(("speed", "steps", "expected"), [(10.0, 11, 0.0), (4.0, 11, 0.5), (1.5, 11, 1.0)])
def test_driving_against_traffic(speed, steps, expected):
    road = straight_road(1)  # lane along +x
    path = straight_path(30.0, speed, steps, heading=np.pi)  # heading -x: 10 steps = 10 * speed * 0.1 m
    ep = episode_from_path(path, DT, road)
    lane, arc = F.assign_lanes(road, ep.ego_center, ep.ego_heading)
    prog = F.progress_along_baseline(ep, lane, arc)
    assert (lane == 0).all()
    assert prog.sum() == pytest.approx(-speed * (steps - 1) * DT)
    assert F.driving_direction_compliance(prog, DT) == expected


def test_window_sum_hand_numbers():
    prog = np.zeros(30)
    prog[5:16] = -0.5  # 11 frames fit in one window (i-10..i): -5.5 m -> 0.5
    assert F.driving_direction_compliance(prog, DT) == 0.5
    prog[16] = -0.6  # only 11 frames per window: worst stays -5.6 < 6
    assert F.driving_direction_compliance(prog, DT) == 0.5
    prog[6] = -1.0  # -6.1 within frames 6..16
    assert F.driving_direction_compliance(prog, DT) == 0.0


def test_hard_braking_is_not_comfortable():
    road = straight_road(1)
    n = 60
    v = np.maximum(15.0 - 6.0 * DT * np.arange(n), 0.0)
    x = np.concatenate([[0.0], np.cumsum(v[:-1] * DT)])
    path = np.stack([x, np.zeros(n), np.zeros(n)], -1)
    acc = np.stack([np.where(v > 0, -6.0, 0.0), np.zeros(n)], -1)
    ep = episode_from_path(path, DT, road, acceleration=acc)
    assert F.comfort_signals(ep)["lon_acceleration"].min() < -4.05
    assert F.ego_is_comfortable(ep) == 0.0
    gentle = episode_from_path(path, DT, road, acceleration=acc / 3.0)
    # SG smoothing keeps a constant signal (poly order 2) and only rings near the step at the stop
    assert F.comfort_signals(gentle)["lon_acceleration"][5:15] == pytest.approx(np.full(10, -2.0), abs=1e-6)
    assert F.ego_is_comfortable(gentle) == 1.0


def test_ttc_half_second_to_a_lead():
    road = straight_road(1)
    n = 30
    ego = straight_path(0.0, 10.0, n)
    # the lead keeps its 2.3 m gap in position but reports 5 m/s: boxes meet when 5 * tau > 2.3 -> tau = 0.5
    gap = 2.3
    x = ego[:, 0] + 4.049 + gap + 2.4
    car = lead_tracks(x, np.zeros(n))
    car = car.replace(velocity=np.broadcast_to([5.0, 0.0], (1, n, 2)).copy())
    ep = episode_from_path(ego, DT, road, agents=car)
    col = F.ego_at_fault_collisions(ep)
    assert len(col.step) == 0
    common, inter = F.ego_lane_context(ep)
    ttc = F.time_to_collision(ep, col.at_fault_frames, col.first_collision_step, common, inter)
    assert ttc == pytest.approx(np.full(n, 0.5))
    assert F.time_to_collision_within_bound(ttc) == 0.0
    s = F.score_episode(ep)
    assert s["time_to_collision_within_bound"] == 0.0 and s["no_ego_at_fault_collisions"] == 1.0
    # a 4.8 m gap gives 1.0 s > 0.95 s
    far = car.replace(position=car.position + np.array([2.5, 0.0]))
    ep2 = episode_from_path(ego, DT, road, agents=far)
    ttc2 = F.time_to_collision(ep2, col.at_fault_frames, col.first_collision_step, common, inter)
    assert ttc2 == pytest.approx(np.full(n, 1.0))
    assert F.time_to_collision_within_bound(ttc2) == 1.0


def test_stopped_ego_never_violates_ttc():
    road = straight_road(1)
    n = 20
    car = lead_tracks(np.full(n, 7.0), np.zeros(n))
    car = car.replace(velocity=np.broadcast_to([-5.0, 0.0], (1, n, 2)).copy())  # says it comes at us
    ep = episode_from_path(straight_path(0.0, 0.0, n), DT, road, agents=car)
    assert F.score_episode(ep)["time_to_collision_within_bound"] == 1.0


def test_track_behind_or_beside_is_not_a_ttc_candidate_in_lane():
    road = straight_road(2)
    n = 20
    ego = straight_path(0.0, 10.0, n)
    # a fast car right behind, reported at 20 m/s: behind (> 150 deg), so ignored while the ego keeps its lane
    behind = lead_tracks(ego[:, 0] - 6.0, np.zeros(n))
    behind = behind.replace(velocity=np.broadcast_to([20.0, 0.0], (1, n, 2)).copy())
    ep = episode_from_path(ego, DT, road, agents=behind)
    assert F.score_episode(ep)["time_to_collision_within_bound"] == 1.0


def test_progress_ratio_and_making_progress():
    road = straight_road(1)
    n = 50
    expert = straight_path(0.0, 10.0, n)  # 49 m
    centers = expert[:, :2] + np.array([PACIFICA_REAR_TO_CENTER, 0.0])
    for speed, ratio in ((5.0, 24.5 / 49.0), (1.0, 4.9 / 49.0), (0.0, 2.0 / 49.0)):
        ep = episode_from_path(straight_path(0.0, speed, n), DT, road, expert_center=centers, route_lanes=[0])
        r = F.ego_progress_along_expert_route(ep)
        assert r == pytest.approx(ratio)
        assert F.ego_is_making_progress(r) == float(ratio >= 0.2)
    back = straight_path(0.0, -1.0, n, heading=0.0)
    backwards = episode_from_path(back, DT, road, expert_center=centers, route_lanes=[0])
    assert F.ego_progress_along_expert_route(backwards) == 0.0  # -4.9 m < -2 m
    no_route = episode_from_path(straight_path(0.0, 0.0, n), DT, road, expert_center=centers)
    assert F.ego_progress_along_expert_route(no_route) == 1.0


def test_progress_across_a_lane_change_and_successor():
    # two parallel lanes (0, 1) of 50 m, each followed by a successor (2, 3) of 50 m
    xs = np.linspace(0.0, 50.0, 11)
    c = [np.stack([xs + dx, np.full(11, y)], -1) for dx in (0.0, 50.0) for y in (0.0, 3.5)]
    road = map_from_centerlines(
        [c[0], c[1], c[2], c[3]],
        successors=[(0, 2), (1, 3)],
        left_neighbors=[(0, 1), (2, 3)],
        right_neighbors=[(1, 0), (3, 2)],
    )
    n = 81
    ego = straight_path(5.0, 10.0, n)  # rear axle 5 -> 85 m
    ego[:, 1] = np.clip(np.linspace(-1.0, 5.0, n), 0.0, 3.5)  # changes to lane 1
    centers = ego[:, :2] + np.array([PACIFICA_REAR_TO_CENTER, 0.0])
    station = F.route_station(road, np.array([0, 1, 3]), centers)
    assert station == pytest.approx(centers[:, 0], abs=1e-6)  # 1 m per m of x across blocks


def test_speed_limit_compliance_hand_numbers():
    road = straight_road(1).replace(speed_limit=np.array([8.0]))
    n = 41
    ep = episode_from_path(straight_path(0.0, 10.0, n), DT, road)
    lane, _ = F.assign_lanes(road, ep.ego_center, ep.ego_heading)
    expected = 1.0 - (2.0 * n * DT) / (2.23 * (n - 1) * DT)
    assert F.speed_limit_compliance(ep, lane) == pytest.approx(expected)
    slow = episode_from_path(straight_path(0.0, 7.0, n), DT, road)
    assert F.speed_limit_compliance(slow, lane) == 1.0
    no_limits = episode_from_path(straight_path(0.0, 10.0, n), DT, straight_road(1))
    # 10 m/s everywhere, but no lane has a limit: no violation can be counted -> 1.0 (nuPlan), flag 0
    assert F.speed_limit_compliance(no_limits, lane) == 1.0
    assert F.speed_limit_known(no_limits, lane) == 0.0 and F.speed_limit_known(ep, lane) == 1.0


def test_connector_limit_is_max_of_neighbours():
    xs = np.linspace(0, 10, 3)
    road = map_from_centerlines(
        [np.stack([xs, 0 * xs], -1), np.stack([xs + 10, 0 * xs], -1), np.stack([xs + 20, 0 * xs], -1)],
        successors=[(0, 1), (1, 2)],
        is_connector=[False, True, False],
        speed_limit=[10.0, np.nan, 14.0],
    )
    assert F.lane_speed_limits(road) == pytest.approx([10.0, 14.0, 14.0])


def test_cls_nr_hand_numbers():
    s = {
        "no_ego_at_fault_collisions": 0.5,
        "drivable_area_compliance": 1.0,
        "ego_is_making_progress": 1.0,
        "driving_direction_compliance": 1.0,
        "ego_progress_along_expert_route": 0.8,
        "time_to_collision_within_bound": 0.0,
        "speed_limit_compliance": 0.5,
        "ego_is_comfortable": 1.0,
    }
    assert F.cls_nr_score(s) == pytest.approx(0.5 * (5 * 0.8 + 0 + 4 * 0.5 + 2) / 16)
    # no limit on the path: speed scores 1.0 and keeps its weight 4 (/16, not /12); the flag has no weight
    na = {**s, "speed_limit_compliance": 1.0, "speed_limit_known": 0.0}
    assert F.cls_nr_score(na) == pytest.approx(0.5 * (5 * 0.8 + 0 + 4 * 1.0 + 2) / 16)
    for name in ("speed_limit_compliance", "ego_is_comfortable"):  # NaN is never "not applicable" now
        with pytest.raises(ValueError, match=name):
            F.cls_nr_score({**s, name: float("nan")})
    agg = F.aggregate_scores([{**s, "score": 0.25, "speed_limit_known": 1.0}, {**na, "score": 0.75}])
    assert agg["cls_nr"] == 0.5 and agg["speed_limit_compliance"] == 0.75 and agg["num_scenarios"] == 2
    assert agg["scenarios_without_speed_limit"] == 1
