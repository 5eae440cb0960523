"""Traffic statistics on hand-built scenes with known answers."""

from __future__ import annotations

import numpy as np
import pytest

from surround_aug.datatypes import AgentType
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.traffic_statistics import (
    TrafficStatistics,
    headways,
    kinematics,
    lane_changes,
    traffic_statistics,
    vehicle_rows,
)

DT, T = 0.1, 101
TIME = np.arange(T) * DT


def _scene(positions, types=None, track_ids=None):
    tracks = tracks_from_positions(np.asarray(positions, float), DT, size=(4.0, 2.0), agent_type=types)
    if track_ids is not None:
        tracks = tracks.replace(track_id=np.asarray(track_ids))
    return scene_from_tracks(tracks, straight_road(2, length=1000.0, x0=-100.0), DT)


def test_constant_acceleration_and_speed_are_recovered_exactly():
    x = 5.0 * TIME + 0.5 * 1.0 * TIME**2  # 5 m/s, +1 m/s^2
    scene = _scene([np.stack([x, np.zeros(T)], -1)])
    speed, accel, jerk = kinematics(scene, np.array([0]))
    # the finite-difference speed of a quadratic is linear, which an order-2 Savitzky-Golay fit keeps
    inner = slice(6, -6)
    np.testing.assert_allclose(accel[inner], 1.0, atol=1e-6)
    np.testing.assert_allclose(jerk[inner], 0.0, atol=1e-6)
    assert speed.shape == (T,) and speed[50] == pytest.approx(5.0 + 1.0 * TIME[50], abs=0.06)


def test_headway_is_the_bumper_gap_over_the_speed():
    follower = np.stack([8.0 * TIME, np.zeros(T)], -1)
    leader = follower + [20.0, 0.0]  # 20 m centre to centre, 4 m boxes: 16 m gap at 8 m/s -> 2 s
    beside = follower + [10.0, 3.5]  # the next lane: not a leader
    th = headways(_scene([follower, leader, beside]), np.array([0, 1, 2]))
    np.testing.assert_allclose(th, 2.0, atol=0.02)
    assert len(th) == len(range(0, T, 5))  # only the follower has a vehicle ahead in its lane


def test_a_lane_change_is_counted_with_its_accepted_gap():
    x = 10.0 * TIME
    y = np.clip((TIME - 3.0) * 1.0, 0.0, 3.5)  # from lane 0 (y = 0) to lane 1 (y = 3.5) between 3 and 6.5 s
    changer = np.stack([x, y], -1)
    lead = np.stack([x + 30.0, np.full(T, 3.5)], -1)  # in lane 1, 30 m ahead: 26 m bumper gap
    follow = np.stack([x - 20.0, np.full(T, 3.5)], -1)  # 20 m behind: 16 m gap
    count, minutes, gaps = lane_changes(_scene([changer, lead, follow]), np.array([0, 1, 2]))
    assert count == 1
    assert minutes == pytest.approx(3 * T * DT / 60.0)
    # first sample in lane 1: t = 5 s (y = 2.0 m), heading atan2(1, 10) along the ramp; the leader is 30 m and the
    # follower 20 m away along x, so along the heading they are 50 cos(theta) apart: minus two half lengths each,
    # plus the changer's length
    theta = np.arctan2(1.0, 10.0)
    np.testing.assert_allclose(gaps, [50.0 * np.cos(theta) - 4.0], atol=1e-6)
    assert lane_changes(_scene([lead, follow]), np.array([0, 1]))[0] == 0


def test_only_moving_capable_vehicles_count_and_parts_pool():
    cars = [np.stack([8.0 * TIME, np.zeros(T)], -1), np.stack([8.0 * TIME + 20.0, np.zeros(T)], -1)]
    parked = np.stack([np.full(T, 50.0), np.full(T, -3.0)], -1)
    walker = np.stack([np.full(T, 5.0), np.linspace(-5, 5, T)], -1)
    scene = _scene(
        [*cars, parked, walker],
        types=[AgentType.VEHICLE, AgentType.VEHICLE, AgentType.VEHICLE, AgentType.PEDESTRIAN],
        track_ids=["veh0", "veh1", "parked0", "ped0"],
    )
    np.testing.assert_array_equal(vehicle_rows(scene), [0, 1])
    one = traffic_statistics(scene)
    both = TrafficStatistics.pool([one, one])
    assert len(both.speed) == 2 * len(one.speed) and both.vehicle_minutes == pytest.approx(2 * one.vehicle_minutes)
    assert both.lane_change_rate == 0.0 and np.isnan(TrafficStatistics.pool([]).lane_change_rate)
