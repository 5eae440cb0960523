"""The ``causal`` labels a written PLUTO cache holds (what PLUTO's contrastive negatives read), on hand-built
scenes with known answers: the leading agent and its distance, the interaction label, the free path where a
leading agent may be inserted, and the ego waiting at a red light."""

from __future__ import annotations

import numpy as np
from feature_scenes import CURRENT, constant_velocity, highway_sample, red_light_sample, sample_from

import planners.features.pluto_cache_writer as writer
from planners.pluto.contrastive import interaction_labels
from surround_aug.datatypes.builders import straight_road
from surround_aug.io.pluto_cache import REAR_AXLE_TO_CENTER


def _causal(sample):
    data, _ = writer.sample_to_feature(sample)
    return data, data["causal"]


def _row(data, sample, track: str) -> int:
    """The cache's agent index of the sample's track ``track`` (the cache orders agents by distance)."""
    written = data["agent"]["position"][:, CURRENT] + [REAR_AXLE_TO_CENTER, 0.0]
    rows = np.flatnonzero(sample.tracks.track_id == track)
    mine = sample.tracks.position[rows[0], CURRENT] - sample.tracks.position[0, CURRENT]
    return int(np.argmin(np.linalg.norm(written - mine, axis=-1)))


def test_the_leader_is_leading_at_its_arc_length_and_interacts():
    """Ego at 10 m/s; a leader 16 m ahead at 8 m/s on the same lane; two cars on the next lane."""
    s = highway_sample(ego_speed=10.0, lead_gap=16.0)
    data, causal = _causal(s)
    lead = _row(data, s, "1")
    assert causal["leading_agent_mask"].tolist() == [i == lead for i in range(4)]
    np.testing.assert_allclose(causal["leading_distance"][lead], 16.0, atol=1e-6)
    assert causal["leading_distance"][np.arange(4) != lead].tolist() == [0.0, 0.0, 0.0]
    # ego at 10 t, leader at 16 + 8 t: the first exactly coinciding pair is the ego at 2.0 s, the leader at 0.5 s
    expected = np.zeros(4)
    expected[lead] = 15.0
    np.testing.assert_array_equal(causal["interaction_label"], expected)
    assert causal["interaction_label"].dtype == np.float64
    full = interaction_labels(s.tracks, CURRENT, 40, 4.0)
    assert full[1] == 15 and full[[0, 2, 3]].tolist() == [0, 0, 0]
    # no room for an inserted leader: from 10^2 / 10 + 2.4 + 3 = 15.4 m to min(33.3, 16) - 3 = 13 m
    assert causal["free_path_points"].shape == (0,)
    assert causal["is_waiting_for_red_light_without_lead"] is False


def test_the_free_path_runs_along_the_ego_path_between_its_bounds():
    """Ego at 15 m/s alone on its lane: free from 15^2 / 10 + 2.4 + 3 = 27.9 m to 15^2 / 3 - 3 = 72 m ahead of its
    box centre; the cache's frame is the rear axle, 1.461 m behind it."""
    s = sample_from([constant_velocity(0.0, 0.0, 15.0), constant_velocity(-30.0, 3.5, 15.0)], straight_road(2))
    _, causal = _causal(s)
    free = causal["free_path_points"]
    assert free.ndim == 2 and free.shape[1] == 3 and free.dtype == np.float64
    arc = free[:, 0] - REAR_AXLE_TO_CENTER
    assert arc.min() >= 27.9 - 1e-9 and arc.min() < 27.9 + 1.0  # reference lines are sampled every 1 m
    assert arc.max() <= 72.0 + 1e-9 and arc.max() > 72.0 - 1.0
    np.testing.assert_allclose(np.diff(arc), 1.0, atol=1e-9)
    np.testing.assert_allclose(free[:, 1:], 0.0, atol=1e-9)  # on the lane's centreline, heading along it
    assert not causal["leading_agent_mask"].any()
    assert causal["interaction_label"].tolist() == [0.0, 0.0]


def test_waiting_at_a_red_light_with_no_leader():
    """Ego stopped 5 m before a red connector of its route: waiting; the red lane 5 m ahead leaves no free path."""
    _, causal = _causal(red_light_sample())
    assert causal["is_waiting_for_red_light_without_lead"] is True
    assert causal["free_path_points"].shape == (0,)
    moving = red_light_sample(ego_speed=8.0)  # not waiting above 2 m/s
    assert _causal(moving)[1]["is_waiting_for_red_light_without_lead"] is False
