"""Known answers for two nuPlan rules: scenarios without speed limits, and progress only inside the route.

nuplan-devkit's own fixtures (``shared/reference/nuplan_metric_fixtures``) need the Las Vegas map and cover
neither case (``speed_limit_compliance``: a violation and a non-violation on mapped lanes;
``ego_progress_along_expert_route``: ego always on the route, backwards, no route), so every expected value
here is computed by hand in the comments.
"""

from __future__ import annotations

import numpy as np
import pytest

from planners.metrics import functional as F
from planners.metrics.closed_loop import ClosedLoopMetrics, closed_loop_metrics
from planners.metrics.episode import PACIFICA_REAR_TO_CENTER, episode_from_path
from surround_aug.datatypes.builders import map_from_centerlines, straight_road, tracks_from_positions

DT = 0.1
C = PACIFICA_REAR_TO_CENTER  # 1.461 m: box centre = rear axle + C along the heading


def straight_path(x0: float, speed: float, steps: int, y: float = 0.0) -> np.ndarray:
    """Rear-axle poses (T, 3) moving at ``speed`` along +x."""
    return np.stack([x0 + speed * DT * np.arange(steps), np.full(steps, y), np.zeros(steps)], -1)


def centers_path(cx: np.ndarray, cy: np.ndarray) -> np.ndarray:
    """Rear-axle poses (heading 0) whose box centres are (cx, cy)."""
    return np.stack([np.asarray(cx, float) - C, np.asarray(cy, float), np.zeros(len(cx))], -1)


# --- 1. speed_limit_compliance without any known limit ---------------------------------------------------------------


def ttc_violating_episode(road, scenario_id: str = "ttc"):
    """10 m/s along lane 0 behind a lead that keeps a 2.3 m gap but reports 5 m/s: TTC 0.5 s -> TTC metric 0.

    Every other metric is 1: no overlap, on the lane, no route (progress 1), constant speed (comfortable).
    """
    n = 30
    ego = straight_path(0.0, 10.0, n)
    lead = tracks_from_positions(np.stack([ego[:, 0] + 4.049 + 2.3 + 2.4, np.zeros(n)], -1)[None], DT)
    lead = lead.replace(velocity=np.broadcast_to([5.0, 0.0], (1, n, 2)).copy())
    return episode_from_path(ego, DT, road, agents=lead, scenario_id=scenario_id)


def test_no_speed_limit_scores_one_and_keeps_its_weight():
    ep = ttc_violating_episode(straight_road(1))  # straight_road: every lane's limit is NaN
    s = F.score_episode(ep)
    assert s["time_to_collision_within_bound"] == 0.0
    assert s["speed_limit_compliance"] == 1.0  # no frame has limit data: nothing counted -> 1 (nuPlan)
    assert s["speed_limit_known"] == 0.0
    # multipliers 1 x (5 progress 1 + 5 TTC 0 + 4 speed 1 + 2 comfort 1) / 16 = 11/16 = 0.6875
    # (the old not-applicable rule gave (5 + 0 + 2) / 12 = 0.5833)
    assert s["score"] == pytest.approx(11.0 / 16.0)
    assert F.cls_nr_score(s) == pytest.approx(0.6875)


def test_connectors_and_lanes_without_limits_score_one():
    # lane -> connector -> lane, all NaN: a connector takes the max of its neighbours' limits, none here
    xs = np.linspace(0.0, 50.0, 11)
    road = map_from_centerlines(
        [np.stack([xs + dx, 0 * xs], -1) for dx in (0.0, 50.0, 100.0)],
        successors=[(0, 1), (1, 2)],
        is_connector=[False, True, False],
    )
    ep = episode_from_path(straight_path(10.0, 30.0, 41), DT, road)  # 30 m/s from x=10 to 130
    lane, _ = F.assign_lanes(road, ep.ego_center, ep.ego_heading)
    assert set(lane.tolist()) == {0, 1, 2}
    assert np.isnan(F.lane_speed_limits(road)).all()
    assert F.speed_limit_compliance(ep, lane) == 1.0 and F.speed_limit_known(ep, lane) == 0.0


def test_ego_off_every_lane_has_no_known_limit():
    road = straight_road(1).replace(speed_limit=np.array([8.0]))
    ep = episode_from_path(straight_path(0.0, 20.0, 21, y=30.0), DT, road)  # 20 m/s, 30 m beside the road
    lane, _ = F.assign_lanes(road, ep.ego_center, ep.ego_heading)
    assert (lane == -1).all()
    assert F.speed_limit_compliance(ep, lane) == 1.0 and F.speed_limit_known(ep, lane) == 0.0


@pytest.mark.filterwarnings("ignore:The ..compute.. method")
def test_summary_counts_scenarios_without_speed_limit():
    limited = straight_road(1).replace(speed_limit=np.array([8.0]))
    n = 41
    speeding = episode_from_path(straight_path(0.0, 10.0, n), DT, limited, scenario_id="speeding")
    free_a = episode_from_path(straight_path(0.0, 10.0, n), DT, straight_road(1), scenario_id="free_a")
    free_b = ttc_violating_episode(straight_road(1), scenario_id="free_b")
    # speeding: 2 m/s over on all 41 frames: 1 - 41 * 2 * 0.1 / (2.23 * 4.0 s) = 1 - 8.2 / 8.92 = 0.080717
    speed_a = 1.0 - 8.2 / 8.92
    # its CLS-NR: (5 + 5 + 4 * 0.080717 + 2) / 16 = 0.770179; free_a: 1.0; free_b: 11/16 = 0.6875
    scores = [(12.0 + 4.0 * speed_a) / 16.0, 1.0, 11.0 / 16.0]
    rows = [{"scenario_id": e.scenario_id, **F.score_episode(e)} for e in (speeding, free_a, free_b)]
    assert [r["speed_limit_known"] for r in rows] == [1.0, 0.0, 0.0]
    assert [r["score"] for r in rows] == pytest.approx(scores)
    agg = F.aggregate_scores(rows)
    assert agg["num_scenarios"] == 3 and agg["scenarios_without_speed_limit"] == 2
    assert agg["speed_limit_compliance"] == pytest.approx((speed_a + 1.0 + 1.0) / 3.0)  # 0.693572
    assert agg["cls_nr"] == pytest.approx(sum(scores) / 3.0)  # 0.819226
    assert "speed_limit_known" not in agg  # the flag is counted, never averaged as a metric
    assert "speed_limit_known" not in F.METRIC_NAMES and "speed_limit_known" not in F.CLS_WEIGHTS
    # the torchmetrics twin keeps the flag as a state and reports the same count
    m = ClosedLoopMetrics()
    m.update([speeding, free_a])
    m.update([free_b, free_a])  # a duplicate scenario id is dropped
    out = m.compute()
    assert out["scenarios_without_speed_limit"].item() == 2 and out["num_scenarios"].item() == 3
    for k, v in closed_loop_metrics([speeding, free_a, free_b]).items():
        assert out[k].item() == pytest.approx(v)


def test_rows_without_the_flag_read_it_from_the_old_nan():
    """Rows scored under the old rule (no flag, NaN where no limit) still aggregate to the right count."""
    base = dict.fromkeys(F.METRIC_NAMES, 1.0)
    old = [{**base, "score": 1.0}, {**base, "speed_limit_compliance": float("nan"), "score": 1.0}]
    agg = F.aggregate_scores(old)
    assert agg["scenarios_without_speed_limit"] == 1 and agg["speed_limit_compliance"] == 1.0


# --- 2. ego_progress_along_expert_route: progress only inside the route's roadblocks ---------------------------------


def fork_map():
    """Lane 0 (x 0..50) -> lane 1 (x 50..100) along y=0: the route, two roadblocks (no neighbour edges).

    Lane 2 (x 0..100, y=4): a separate carriageway, not a neighbour, so its own roadblock off the route.
    Lanes are 3.5 m wide: lanes 0/1 hold |y| <= 1.75, lane 2 holds 2.25 <= y <= 5.75.
    """
    xs = np.linspace(0.0, 50.0, 11)
    return map_from_centerlines(
        [np.stack([xs, 0 * xs], -1), np.stack([xs + 50.0, 0 * xs], -1), np.stack([2 * xs, 0 * xs + 4.0], -1)],
        successors=[(0, 1)],
    )


ROUTE = np.array([0, 1])


def expert_centers() -> np.ndarray:
    """Expert box centres along y=0 from x = 11.461 to 71.461 (61 frames, 1 m each): 60 m of route progress."""
    return np.stack([11.461 + np.arange(61.0), np.zeros(61)], -1)


@pytest.mark.parametrize("y_out", [4.0, 10.0], ids=["non-route lane", "off the map"])
def test_progress_stops_when_the_ego_leaves_the_route(y_out):
    road = fork_map()
    k = np.arange(61.0)
    cx = 11.461 + k  # 1 m per frame, as the expert
    cy = np.clip(k - 20.0, 0.0, y_out)  # y = 0 up to frame 20, then 1 m/frame sideways, then stays at y_out
    # frames 0..21 (y <= 1 <= 1.75) are in lane 0 of the route; frame 22 (y = 2) is in no lane; later frames are
    # in lane 2 (y_out = 4, another roadblock) or off the map (y_out = 10): 0 progress each.
    # ego progress = centre x at frame 21 - at frame 0 = 32.461 - 11.461 = 21 m; expert 60 m.
    prog = F.route_progress(road, ROUTE, np.stack([cx, cy], -1))
    assert prog[1:22] == pytest.approx(np.ones(21))
    assert prog[22:] == pytest.approx(np.zeros(39))
    assert F.route_progress(road, ROUTE, expert_centers()).sum() == pytest.approx(60.0)
    ep = episode_from_path(centers_path(cx, cy), DT, road, expert_center=expert_centers(), route_lanes=ROUTE)
    r = F.ego_progress_along_expert_route(ep)
    assert r == pytest.approx(21.0 / 60.0)  # 0.35 (the nearest-route-baseline station gave 60/60 = 1)
    assert F.ego_is_making_progress(r) == 1.0  # 0.35 >= 0.2


def test_reentering_the_route_later_is_credited_like_nuplan():
    """nuPlan keeps the last credited station while the ego is outside: the re-entry frame gets the jump."""
    road = fork_map()
    k = np.arange(61.0)
    cx = 11.461 + k
    cy = np.clip(k - 20.0, 0.0, 4.0) - np.clip(k - 40.0, 0.0, 4.0)  # lane 2 for frames 24..40, back at y=0 by 44
    # credited: frames 0..21 (lane 0), then 43.. (y = 1 at frame 43, centre x = 54.461, lane 1 = a later route
    # roadblock). Frames 22..42 earn 0; frame 43 earns station 54.461 - station 32.461 (frame 21) = 22 m.
    # total = 21 + 22 + 17 (frames 44..60) = 60 m -> ratio 60 / 60 = 1.
    prog = F.route_progress(road, ROUTE, np.stack([cx, cy], -1))
    expected = np.ones(61)
    expected[0] = 0.0
    expected[22:43] = 0.0
    expected[43] = 22.0
    assert prog == pytest.approx(expected)
    ep = episode_from_path(centers_path(cx, cy), DT, road, expert_center=expert_centers(), route_lanes=ROUTE)
    assert F.ego_progress_along_expert_route(ep) == pytest.approx(1.0)


def test_backing_into_an_earlier_roadblock_earns_nothing():
    road = fork_map()
    cx = np.concatenate([np.arange(46.5, 57.0), np.arange(55.5, 44.0, -1.0)])  # 46.5 -> 56.5, back to 44.5
    # 46.5..49.5 in lane 0: +3; 50.5 enters lane 1 (next roadblock, now current): +1; 51.5..56.5: +6;
    # back 55.5..50.5 still in lane 1: -6; 49.5..44.5 are in lane 0, an earlier roadblock: 0 each.
    # total = 3 + 1 + 6 - 6 = 4 m (= 50.5 - 46.5); the nearest-baseline station gave 44.5 - 46.5 = -2 m.
    prog = F.route_progress(road, ROUTE, np.stack([cx, np.zeros(len(cx))], -1))
    expected = np.concatenate([[0.0], np.ones(10), -np.ones(6), np.zeros(6)])
    assert prog == pytest.approx(expected)
    assert prog.sum() == pytest.approx(4.0)


def test_lane_change_inside_a_roadblock_keeps_the_roadblock_baseline():
    # lanes 0, 1 (y = 0, 3.5; neighbours: one roadblock) -> successors 2, 3 (the next roadblock)
    xs = np.linspace(0.0, 50.0, 11)
    c = [np.stack([xs + dx, np.full(11, y)], -1) for dx in (0.0, 50.0) for y in (0.0, 3.5)]
    road = map_from_centerlines(
        c, successors=[(0, 2), (1, 3)], left_neighbors=[(0, 1), (2, 3)], right_neighbors=[(1, 0), (3, 2)]
    )
    k = np.arange(81.0)
    centers = np.stack([6.461 + k, np.clip(np.linspace(-1.0, 5.0, 81), 0.0, 3.5)], -1)  # x 6.461 -> 86.461
    # every frame is in the route's roadblocks; projections on lane 0's / lane 3's baselines advance 1 m/frame
    assert F.route_progress(road, np.array([0, 1, 3]), centers).sum() == pytest.approx(80.0)
