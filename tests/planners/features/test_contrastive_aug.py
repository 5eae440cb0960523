"""Contrastive augmentations: the positive's GT future in the perturbed frame, negatives, determinism."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from feature_scenes import CURRENT, DT, constant_velocity, highway_sample, red_light_sample, sample_from
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.collate import collate_contrastive
from planners.features import PlutoFeaturizer
from planners.pluto.contrastive import (
    ContrastiveAugmenter,
    ContrastiveConfig,
    contrastive_features,
    ego_path,
    interaction_labels,
)
from surround_aug.datatypes.builders import straight_road, tracks_from_positions
from surround_aug.datatypes.enums import TrafficLight

FEATURIZER = PlutoFeaturizer()


def fixed_noise(x=0.0, y=0.0, yaw=0.0, v=0.0, **kw) -> ContrastiveAugmenter:
    n = (x, y, yaw, v)
    return ContrastiveAugmenter(ContrastiveConfig(noise_low=n, noise_high=n, **kw))


def test_positive_re_expresses_the_gt_future_in_the_perturbed_frame():
    dx, dy, dyaw, dv = 0.6, -0.4, 0.2, 0.5
    s = sample_from([constant_velocity(0.0, 0.0, 10.0)], straight_road(2))
    positive, _ = fixed_noise(dx, dy, dyaw, dv)(s, np.random.default_rng(0))
    f = FEATURIZER(positive)
    # hand computation: the first future point (1, 0) seen from the pose (dx, dy, dyaw)
    c, sn = np.cos(dyaw), np.sin(dyaw)
    rel = np.asarray([1.0 - dx, 0.0 - dy])
    expected = [c * rel[0] + sn * rel[1], -sn * rel[0] + c * rel[1]]
    np.testing.assert_allclose(f.ego_target[0, :2], expected, atol=1e-5)
    np.testing.assert_allclose(f.ego_target[0, 2:4], [np.cos(-dyaw), np.sin(-dyaw)], atol=1e-6)
    np.testing.assert_allclose(f.ego_target[0, 4:6], [10.0 * c, -10.0 * sn], atol=1e-4)  # velocity, rotated
    np.testing.assert_allclose(f.ego_state[3], 10.0 + dv, atol=1e-4)  # speed noise
    np.testing.assert_allclose(f.ego_state[4:], 0.0, atol=1e-4)  # the history moved rigidly: no fake accel / yaw rate
    # the sample is ego-centred on the perturbed pose; in the original frame it sits at (dx, dy, dyaw)
    np.testing.assert_allclose(positive.tracks.position[0, CURRENT], 0.0, atol=1e-9)
    np.testing.assert_allclose(positive.scene_from_sample, [dx, dy, dyaw], atol=1e-9)


def test_noise_is_halved_while_the_ego_collides():
    # leader's rear 0.8 m ahead of the ego's front: +1.0 m collides, +0.5 m does not
    s = sample_from([constant_velocity(0.0, 0.0, 10.0), constant_velocity(5.6, 0.0, 10.0)], straight_road(1))
    aug = fixed_noise(1.0, drop_probability=0.0)
    np.testing.assert_allclose(aug.noise(s, np.random.default_rng(0)), [0.5, 0, 0, 0])
    blocked = fixed_noise(8.0, collision_tries=2)  # 8 m and 4 m both collide -> no noise
    np.testing.assert_allclose(blocked.noise(s, np.random.default_rng(0)), 0.0)
    positive, _ = aug(s, np.random.default_rng(0))
    np.testing.assert_allclose(FEATURIZER(positive).ego_target[0, 0], 1.0 - 0.5, atol=1e-5)


def test_positive_drops_only_non_interacting_agents():
    s = highway_sample()  # rows: ego, leader (leading), two agents on lane 1 (non-interacting)
    aug = fixed_noise(drop_probability=1.0, drop_fraction=(1.0, 1.0))
    positive, _ = aug(s, np.random.default_rng(3))
    assert positive.tracks.track_id.tolist() == ["0", "1"]


def test_interaction_labels_leader_positive_follower_not():
    s = highway_sample()
    labels = interaction_labels(s.tracks, CURRENT, 40, 4.0)
    # the leader (16 m ahead at 8 m/s) is reached by the ego: ego_step > agent_step; lane-1 agents never overlap
    assert labels[1] > 0 and labels[2] == 0 and labels[3] == 0
    follower = sample_from([constant_velocity(0.0, 0.0, 10.0), constant_velocity(-12.0, 0.0, 12.0)], straight_road(1))
    assert interaction_labels(follower.tracks, CURRENT, 40, 4.0)[1] < 0  # it reaches the ego's places later


def test_negative_drop_removes_the_leading_agent():
    s = highway_sample(ego_speed=10.0, lead_gap=16.0)  # too close ahead for an insertion; no red light
    _, negative = ContrastiveAugmenter()(s, np.random.default_rng(0))
    assert negative is not None
    assert "1" not in negative.tracks.track_id.tolist()
    assert negative.tracks.track_id.tolist() == ["0", "2", "3"]
    np.testing.assert_array_equal(negative.tracks.position[0], s.tracks.position[0] - s.tracks.position[0, CURRENT])


def test_negative_insertion_puts_a_slower_agent_on_the_ego_path():
    s = sample_from([constant_velocity(0.0, 0.0, 15.0), constant_velocity(-30.0, 3.5, 15.0)], straight_road(2))
    aug = ContrastiveAugmenter()
    span = aug.free_path(s, ego_path(s, aug.config), np.full(2, np.inf), np.zeros(0, np.int64))
    np.testing.assert_allclose(span, [15.0**2 / 10 + 2.4 + 3.0, 15.0**2 / 3.0 - 3.0])
    for seed in range(4):
        _, negative = aug(s, np.random.default_rng(seed))
        assert negative.tracks.num_agents == 3 and negative.tracks.track_id[-1] == "inserted:1"
        x, y = negative.tracks.position[-1, CURRENT]
        assert span[0] <= x <= span[1] and abs(y) < 1e-6
        speed = np.linalg.norm(negative.tracks.velocity[-1, CURRENT])
        assert speed <= 0.8 * 15.0 + 1e-6
        # the copy keeps its (scaled) motion: heading along the path, displacement along it
        np.testing.assert_allclose(negative.tracks.heading[-1, CURRENT], 0.0, atol=1e-9)
        step = negative.tracks.position[-1, CURRENT + 1] - negative.tracks.position[-1, CURRENT]
        np.testing.assert_allclose(step, [speed * DT, 0.0], atol=1e-6)


def test_negative_flips_the_red_light_the_ego_waits_at():
    s = red_light_sample()
    colours = set()
    for seed in range(8):
        positive, negative = ContrastiveAugmenter()(s, np.random.default_rng(seed))
        assert negative is not None
        np.testing.assert_array_equal(negative.traffic_lights[[0, 2, 3, 4]], s.traffic_lights[[0, 2, 3, 4]])
        assert len(set(negative.traffic_lights[1].tolist())) == 1
        colours.add(int(negative.traffic_lights[1, CURRENT]))
        assert (positive.traffic_lights == s.traffic_lights).all()
    assert colours == {TrafficLight.GREEN, TrafficLight.UNKNOWN}


def test_no_applicable_negative_gives_an_invalid_negative():
    s = sample_from([constant_velocity(0.0, 0.0, 3.0)], straight_road(1))  # alone, slow, no light
    _, negative = ContrastiveAugmenter()(s, np.random.default_rng(0))
    assert negative is None
    item = contrastive_features(s, FEATURIZER, ContrastiveAugmenter(), np.random.default_rng(0))
    assert item.negative_valid is False and item.negative is item.anchor
    batch = collate_contrastive([item])
    assert not batch.negative_valid.any()


def test_determinism_and_inputs_untouched():
    s = highway_sample()
    before = {f.name: getattr(s.tracks, f.name).copy() for f in dataclasses.fields(s.tracks)}
    aug = ContrastiveAugmenter()
    first = contrastive_features(s, FEATURIZER, aug, np.random.default_rng(42))
    second = contrastive_features(s, FEATURIZER, aug, np.random.default_rng(42))
    other = contrastive_features(s, FEATURIZER, aug, np.random.default_rng(7))
    for part in ("anchor", "positive", "negative"):
        for name in ("ego_target", "agent_position", "ego_state"):
            np.testing.assert_array_equal(getattr(getattr(first, part), name), getattr(getattr(second, part), name))
    assert not np.array_equal(first.positive.ego_target, other.positive.ego_target)
    for name, arr in before.items():
        np.testing.assert_array_equal(getattr(s.tracks, name), arr)


@pytest.mark.parametrize("seed", range(6))
def test_positive_noise_within_bounds(seed):
    s = sample_from([constant_velocity(0.0, 0.0, 10.0)], straight_road(1))
    noise = ContrastiveAugmenter().noise(s, np.random.default_rng(seed))
    assert (np.abs(noise) <= [1.0, 0.75, 0.35, 1.0]).all() and np.abs(noise).sum() > 0


def naive_labels(tracks, current, horizon, distance):
    """Per-agent loops over every pair of future steps (the reference for the vectorized kernel)."""
    from surround_aug.geometry.boxes import box_corners, boxes_overlap

    labels = np.zeros(tracks.num_agents, np.int64)
    steps = range(current + 1, min(current + 1 + horizon, tracks.num_steps))
    for a in range(1, tracks.num_agents):
        best = (np.inf, 0, 0)
        for i in steps:
            for j in steps:
                if tracks.valid[0, i] and tracks.valid[a, j]:
                    d = float(np.hypot(*(tracks.position[0, i] - tracks.position[a, j])))
                    if d < best[0]:
                        best = (d, i, j)
        d, i, j = best
        if d < distance:
            pair = ((0, i), (a, j))
            box = [box_corners(tracks.position[r, k], tracks.heading[r, k], *tracks.size[r, k]) for r, k in pair]
            if boxes_overlap(box[0], box[1]):
                labels[a] = i - j
    return labels


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 2**31 - 1))
def test_interaction_labels_match_a_naive_double_loop(seed):
    rng = np.random.default_rng(seed)
    a, t, cur = 5, 16, 3
    start = rng.uniform(-15, 15, (a, 1, 2))
    start[0] = 0
    vel = rng.uniform(-6, 6, (a, 1, 2))
    positions = start + vel * np.arange(t)[None, :, None] * DT * 3
    valid = rng.uniform(size=(a, t)) > 0.2
    valid[0, cur + 1 :] = True
    tracks = tracks_from_positions(positions, DT, valid=valid)
    np.testing.assert_array_equal(interaction_labels(tracks, cur, 8, 4.0), naive_labels(tracks, cur, 8, 4.0))


def test_insertion_copies_the_ego_when_no_agent_drives_at_its_speed():
    s = sample_from([constant_velocity(0.0, 0.0, 15.0), constant_velocity(-30.0, 3.5, 5.0)], straight_road(2))
    _, negative = ContrastiveAugmenter()(s, np.random.default_rng(1))
    assert negative.tracks.track_id[-1] == "inserted:0"
    ratio = np.linalg.norm(negative.tracks.velocity[-1], axis=-1) / 15.0  # the ego's constant speed, scaled
    assert np.ptp(ratio) < 1e-9 and 0.0 <= ratio[0] <= 0.8
    size = negative.tracks.size[-1, CURRENT] / s.tracks.size[0, CURRENT]
    assert abs(size[0] - size[1]) < 1e-12 and 0.9 <= size[0] <= 1.1


@pytest.mark.parametrize("seed", range(6))
def test_the_agents_only_negative_equals_a_full_featurization_of_the_negative_sample(seed):
    s = highway_sample()
    aug = ContrastiveAugmenter()
    item = contrastive_features(s, FEATURIZER, aug, np.random.default_rng(seed))
    anchor, lines = FEATURIZER.featurize(s)
    _, negative = aug(s, np.random.default_rng(seed), lines)
    assert negative is not None and item.negative_valid
    full = FEATURIZER(negative)
    for f in dataclasses.fields(full):
        got, want = getattr(item.negative, f.name), getattr(full, f.name)
        if isinstance(want, np.ndarray):
            np.testing.assert_array_equal(got, want, err_msg=f.name)
        else:
            assert got == want, f.name
    assert item.negative.agent_position.shape != anchor.agent_position.shape or not np.array_equal(
        item.negative.agent_position, anchor.agent_position
    )


def test_the_positive_cost_map_is_the_anchor_map_resampled_into_the_perturbed_frame():
    from planners.features.cost_map import drivable_sdf
    from planners.features.types import PlutoFeatureConfig

    featurizer = PlutoFeaturizer(PlutoFeatureConfig(cost_map_size=60, cost_map_resolution=1.0))
    s = highway_sample()
    aug = fixed_noise(0.8, -0.5, 0.2, 0.0, drop_probability=0.0)
    item = contrastive_features(s, featurizer, aug, np.random.default_rng(0))
    positive, _ = aug(s, np.random.default_rng(0))
    direct = drivable_sdf(positive.map, 60, 1.0)
    inner = np.s_[5:-5, 5:-5]  # away from the border the shift brings in
    # bilinear resampling of a 1 m SDF: within a pixel of the rasterised one (the lane edges are 1 m-quantised)
    assert np.abs(item.positive.cost_map[inner] - direct[inner]).max() <= 1.0
    assert np.abs(item.positive.cost_map[inner] - direct[inner]).mean() < 0.5  # half a pixel
    assert not np.array_equal(item.positive.cost_map, item.anchor.cost_map)


@pytest.mark.parametrize("pose", [(0.0, 0.0, 0.0), (2.5, -1.3, 0.4), (-30.0, 45.0, -2.9), (0.25, 0.5, np.pi / 2)])
def test_resample_sdf_equals_scipy_map_coordinates(pose):
    """The numpy bilinear resampling against scipy's ``map_coordinates(order=1, mode="nearest")`` on the same sample
    points, including poses that push most of the grid past the old one's edge; the identity pose returns the map."""
    from scipy.ndimage import map_coordinates

    from planners.features.cost_map import pixel_centres, resample_sdf

    sdf = np.random.default_rng(3).normal(0.0, 5.0, (40, 40)).astype(np.float32)
    axis = pixel_centres(40, 0.5)
    xs, ys = np.meshgrid(axis, axis)
    x, y, yaw = pose
    c, s = np.cos(yaw), np.sin(yaw)
    rows = (s * xs + c * ys + y) / 0.5 + 19.5
    cols = (c * xs - s * ys + x) / 0.5 + 19.5
    expected = map_coordinates(sdf.astype(np.float64), [rows, cols], order=1, mode="nearest")
    np.testing.assert_allclose(resample_sdf(sdf, 0.5, np.asarray(pose)), expected, rtol=0, atol=1e-5)
    if pose == (0.0, 0.0, 0.0):
        np.testing.assert_array_equal(resample_sdf(sdf, 0.5, np.zeros(3)), sdf)


#: Fields a re-framing must reproduce exactly when nothing is cropped: a second featurization of the positive sample
#: gives the same agents (nearest first may reorder them), map, static objects, ego state and target.
_FRAME_FIELDS = (
    "ego_state",
    "ego_target",
    "ego_target_valid",
    "map_point_position",
    "map_point_vector",
    "map_point_orientation",
    "map_polygon_center",
    "map_polygon_position",
    "map_polygon_orientation",
    "map_valid",
)


@pytest.mark.parametrize("pose", [(0.8, -0.5, 0.2, 0.7), (-1.0, 0.75, -0.35, -1.0), (0.3, 0.2, 0.05, 0.0)])
def test_the_positive_features_equal_a_featurization_of_the_positive_sample(pose):
    """PLUTO re-frames the built features; featurizing the perturbed sample again is the independent reference.
    Without crops that bind (a map square far larger than the road, no agent cap reached) both agree on every
    frame-dependent field; the agents agree as a set (the featurizer orders them by distance to the new ego)."""
    from planners.features.types import PlutoFeatureConfig

    featurizer = PlutoFeaturizer(PlutoFeatureConfig(map_radius=1000.0))  # the whole road inside the map square
    s = highway_sample()
    aug = fixed_noise(*pose, drop_probability=0.0)
    item = contrastive_features(s, featurizer, aug, np.random.default_rng(0))
    positive, _ = aug(s, np.random.default_rng(0))
    full = featurizer(positive)
    for name in _FRAME_FIELDS:
        np.testing.assert_allclose(getattr(item.positive, name), getattr(full, name), atol=2e-4, err_msg=name)
    order_got = np.lexsort(item.positive.agent_position.T)
    order_want = np.lexsort(full.agent_position.T)
    for name in ("agent_position", "agent_heading", "agent_velocity", "agent_history", "agent_target"):
        got, want = getattr(item.positive, name)[order_got], getattr(full, name)[order_want]
        np.testing.assert_allclose(got, want, atol=2e-4, err_msg=name)
    # the positive keeps the anchor's reference lines, moved with the frame: same shape, different coordinates
    assert item.positive.reference_position.shape == item.anchor.reference_position.shape
    if np.abs(pose[:3]).max() > 0:
        assert not np.allclose(item.positive.reference_position, item.anchor.reference_position)
    np.testing.assert_array_equal(item.positive.reference_future_projection, item.anchor.reference_future_projection)


def test_the_positive_features_drop_the_drawn_agents():
    s = highway_sample()  # rows: ego, leader (leading), two agents on lane 1 (non-interacting)
    aug = fixed_noise(drop_probability=1.0, drop_fraction=(1.0, 1.0))
    item = contrastive_features(s, FEATURIZER, aug, np.random.default_rng(3))
    assert item.anchor.num_agents == 3 and item.positive.num_agents == 1
    np.testing.assert_allclose(item.positive.agent_position, [[16.0, 0.0]], atol=1e-6)  # the leader, 16 m ahead
    assert np.isclose(item.anchor.agent_position, [16.0, 0.0]).all(-1).sum() == 1
