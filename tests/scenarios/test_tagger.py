"""The scenario tagger on hand-built scenes with one obvious type each."""

from __future__ import annotations

import numpy as np
import pytest

from planners.scenarios.tagger import tag_scenario
from surround_aug.datatypes import AgentType, TrafficLight
from surround_aug.datatypes.builders import (
    map_from_centerlines,
    scene_from_tracks,
    straight_road,
    tracks_from_positions,
)

DT = 0.1
T = 101  # 10 s


def line(x0: float, speed: float, y: float = 0.0) -> np.ndarray:
    return np.stack([x0 + speed * DT * np.arange(T), np.full(T, y)], -1)


def tags(positions, road=None, sizes=None, types=None, **kw):
    tr = tracks_from_positions(np.asarray(positions, float), DT, agent_type=types)
    if sizes is not None:
        tr = tr.replace(size=np.broadcast_to(np.asarray(sizes, float)[:, None, :], tr.size.shape).copy())
    scene = scene_from_tracks(tr, road if road is not None else straight_road(2), DT, **kw)
    return tag_scenario(scene, 0, T - 1, 0)


def test_high_speed_cruise_without_lead():
    assert tags([line(0, 12.0)]) == ["high_magnitude_speed"]


def test_low_speed():
    assert tags([line(0, 0.8)]) == ["low_magnitude_speed"]


def test_following_a_lead():
    assert "following_lane_with_lead" in tags([line(0, 8.0), line(11.0, 8.0)])  # gap 11 - 4.8 = 6.2 m
    assert "following_lane_with_lead" not in tags([line(0, 8.0), line(20.0, 8.0)])  # gap 15.2 m
    assert "following_lane_with_lead" not in tags([line(0, 8.0), line(11.0, 8.0, y=3.5)])  # other lane


def test_behind_long_vehicle():
    got = tags([line(0, 5.0), line(16.0, 5.0)], sizes=[(4.8, 2.0), (15.0, 2.5)])  # gap 16 - 2.4 - 7.5 = 6.1
    assert "behind_long_vehicle" in got
    assert "behind_long_vehicle" not in tags([line(0, 5.0), line(16.0, 5.0)])


def test_stationary_in_traffic_and_near_multiple_vehicles():
    ego = line(0, 0.0)
    ring = [line(dx, 0.0, y=dy) for dx in (-7.0, 7.0) for dy in (-3.5, 0.0, 3.5)] + [line(0.0, 0.0, 3.5)]
    assert "stationary_in_traffic" in tags([ego, *ring])
    assert "stationary_in_traffic" not in tags([ego, *ring[:5]])
    moving = (
        [line(0, 8.0)] + [line(dx, 8.0, y=dy) for dx in (-7.0, 7.0) for dy in (-3.5, 0.0, 3.5)] + [line(0.0, 8.0, 3.5)]
    )
    assert "near_multiple_vehicles" in tags(moving)


def test_stopping_with_lead():
    v = np.clip(6.0 - 2.0 * DT * np.arange(T), 0.0, None)  # stops after 3 s, at the event
    x = np.concatenate([[0.0], np.cumsum(v[:-1] * DT)])
    ego = np.stack([x, np.zeros(T)], -1)
    lead = np.stack([np.full(T, x[-1] + 4.8 + 3.0), np.zeros(T)], -1)  # stopped, 3 m ahead of the final stop
    heading = np.zeros((2, T))
    tr = tracks_from_positions(np.stack([ego, lead]), DT, heading=heading)
    scene = scene_from_tracks(tr, straight_road(2), DT)
    assert "stopping_with_lead" in tag_scenario(scene, 0, T - 1, 0)
    no_lead = scene_from_tracks(tr.take(np.array([0])), straight_road(2), DT)
    assert "stopping_with_lead" not in tag_scenario(no_lead, 0, T - 1, 0)


def test_changing_lane():
    p = line(0, 8.0)
    p[:, 1] = np.clip(np.linspace(-2.0, 5.5, T), 0.0, 3.5)
    assert "changing_lane" in tags([p])
    assert "changing_lane" not in tags([line(0, 8.0)])


@pytest.mark.parametrize(("sign", "name"), [(1.0, "starting_left_turn"), (-1.0, "starting_right_turn")])
def test_turns(sign, name):
    r, speed = 15.0, 5.0
    theta = np.clip(speed * DT * np.arange(T) / r - 0.3, 0.0, np.pi / 2)  # quarter circle after 0.6 m straight
    p = np.stack([r * np.sin(theta), sign * r * (1 - np.cos(theta))], -1)
    p[:, 0] += np.minimum(speed * DT * np.arange(T), 3.0) - 3.0
    road = straight_road(1, length=1000.0, x0=-500.0)
    got = tags([p], road=road)
    assert name in got and ({"starting_left_turn", "starting_right_turn"} - {name}).isdisjoint(got)


def test_high_lateral_acceleration_in_an_s_bend_but_not_in_a_turn():
    """8.5 m/s through arcs of 30 m (yaw rate 0.28 rad/s, lateral 2.4 m/s^2) turning +-40 deg: net turn 0."""
    speed, radius, arc = 8.5, 30.0, np.deg2rad(40.0) * 30.0
    s = speed * DT * np.arange(T)
    # curvature: 0 for 10 m, +1/R for one arc, -1/R for the next, then 0
    curvature = np.where(
        s < 10.0, 0.0, np.where(s < 10.0 + arc, 1.0 / radius, np.where(s < 10 + 2 * arc, -1.0 / radius, 0.0))
    )
    heading = np.concatenate([[0.0], np.cumsum(curvature[:-1] * speed * DT)])
    p = np.stack([np.cumsum(np.cos(heading)) * speed * DT, np.cumsum(np.sin(heading)) * speed * DT], -1)
    road = straight_road(1, length=1000.0, x0=-500.0)
    assert "high_lateral_acceleration" in tags([p], road=road)
    assert "high_lateral_acceleration" not in tags([line(0, speed)], road=road)


def test_straight_traffic_light_traversal():
    xs = np.linspace(0, 40, 9)
    road = map_from_centerlines(
        [np.stack([xs - 40, 0 * xs], -1), np.stack([xs, 0 * xs], -1), np.stack([xs + 40, 0 * xs], -1)],
        successors=[(0, 1), (1, 2)],
        is_connector=[False, True, False],
    )
    lights = np.full((3, T), TrafficLight.UNKNOWN, np.int8)
    lights[1] = TrafficLight.GREEN
    got = tags([line(-30.0, 7.0)], road=road, traffic_lights=lights)
    assert "starting_straight_traffic_light_intersection_traversal" in got
    assert "starting_straight_traffic_light_intersection_traversal" not in tags([line(-30.0, 7.0)], road=road)


def test_waiting_for_pedestrian():
    from surround_aug.datatypes import Polylines

    walk = Polylines.from_list([np.array([[5.0, -5.0], [8.0, -5.0], [8.0, 5.0], [5.0, 5.0]])])
    road = straight_road(2).replace(crosswalks=walk)
    ped = np.stack([np.full(T, 6.5), np.linspace(-4.0, 4.0, T)], -1)
    got = tags([line(0, 0.0), ped], road=road, types=[AgentType.VEHICLE, AgentType.PEDESTRIAN])
    assert "waiting_for_pedestrian_to_cross" in got


def test_window_outside_scene_raises():
    tr = tracks_from_positions(line(0, 5.0)[None], DT)
    scene = scene_from_tracks(tr, straight_road(1), DT, scene_id="s1")
    with pytest.raises(ValueError, match="s1"):
        tag_scenario(scene, 50, 80, 0)
