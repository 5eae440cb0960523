"""PDM-Closed-style planner and IDM through the closed loop."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from planners.rule_based.idm import IDMConfig, idm_acceleration
from planners.rule_based.pdm_closed import IDMPolicy, PDMClosedPolicy
from planners.sim import rollout
from planners.sim.synthetic import road_scene
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.geometry.boxes import box_corners, boxes_overlap


def _stopped_car_scene(gap: float = 50.0):
    t = np.arange(171) * 0.1
    # The logged expert brakes smoothly to a stop; only its first 2 s (history + initial state) matter to PDM.
    v = np.clip(10.0 - 0.8 * np.clip(t - 2.0, 0, None), 0, None)
    x_exp = np.concatenate([[0.0], np.cumsum(v[:-1] * 0.1)]) - 20.0
    x_car = np.full_like(t, x_exp[20] + gap)
    pos = np.stack([np.stack([x_exp, np.zeros_like(t)], -1), np.stack([x_car, np.zeros_like(t)], -1)])
    tracks = tracks_from_positions(pos, 0.1, heading=np.zeros((2, len(t))))
    return scene_from_tracks(tracks, straight_road(2), route_lanes=np.array([0]))


def test_idm_hand_values():
    cfg = IDMConfig()
    # Free road at the target speed: no acceleration; from rest: full accel_max.
    assert idm_acceleration(torch.tensor(10.0), torch.tensor(10.0), torch.tensor(np.inf), torch.tensor(0.0), cfg) == 0.0
    assert idm_acceleration(torch.tensor(0.0), torch.tensor(10.0), torch.tensor(np.inf), torch.tensor(0.0), cfg) == 1.5
    # 10 m/s, 20 m behind a stopped car: s* = 1 + 15 + 100 / (2 sqrt(4.5)) = 27.785; 1.5 (1 - 1/16 - (s*/20)^2).
    a = idm_acceleration(torch.tensor(10.0), torch.tensor(20.0), torch.tensor(20.0), torch.tensor(0.0), cfg)
    s_star = 1.0 + 15.0 + 100.0 / (2.0 * np.sqrt(4.5))
    assert a.item() == pytest.approx(max(-3.0, 1.5 * (1 - 1 / 16 - (s_star / 20.0) ** 2)))


@pytest.mark.parametrize("policy", [PDMClosedPolicy(), IDMPolicy()], ids=["pdm", "idm"])
def test_stops_behind_stopped_car_without_collision(policy):
    scene = _stopped_car_scene()
    ep = rollout(policy, [scene], horizon_s=15.0)[0]
    car = scene.tracks.position[1, 20]
    ego = box_corners(ep.ego_center, ep.ego_heading, 5.176, 2.297)
    other = box_corners(car, 0.0, 4.8, 2.0)
    assert not boxes_overlap(ego, other[None]).any()
    gap = car[0] - 2.4 - (ep.ego_center[:, 0] + 5.176 / 2)
    assert gap.min() > 0.5
    assert abs(ep.ego_velocity[-1, 0]) < 0.3  # came to rest
    assert gap[-1] < 6.0  # and stopped close behind, not far away
    assert np.abs(ep.ego_rear_axle[:, 1]).max() < 1.2  # stayed in its lane


def test_pdm_keeps_pace_on_free_road():
    rng = np.random.default_rng(5)
    scene = road_scene(rng, radius=np.inf, vehicles_per_lane=0, expert_speed=10.0)
    ep = rollout(PDMClosedPolicy(), [scene], horizon_s=6.0)[0]
    assert ep.ego_velocity[-1, 0] > 11.0  # accelerates towards the 15 m/s limit
    assert np.abs(ep.ego_rear_axle[:, 1] - 3.5).max() < 1.1  # within the lateral offsets of its lane


def test_rect_overlap_matches_corner_sat():
    from planners.rule_based.pdm_closed import rect_overlap

    rng = np.random.default_rng(0)
    n = 4000
    ca, cb = rng.uniform(-4, 4, (n, 2)), rng.uniform(-4, 4, (n, 2))
    ha, hb = rng.uniform(-np.pi, np.pi, n), rng.uniform(-np.pi, np.pi, n)
    la, wa, lb, wb = (rng.uniform(0.5, 5, n) for _ in range(4))
    want = boxes_overlap(box_corners(ca, ha, la, wa), box_corners(cb, hb, lb, wb))
    got = rect_overlap(*(torch.as_tensor(x) for x in (cb - ca, ha, hb, la, wa, lb, wb))).numpy()
    assert 0.1 < want.mean() < 0.9
    np.testing.assert_array_equal(got, want)
