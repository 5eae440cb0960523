"""The featurizer and the contrastive augmenter on real scenes (CommonRoad NGSIM, Argoverse 2)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from planners.collate import collate, collate_contrastive
from planners.features import PlutoFeaturizer, SkipInvalid
from planners.features.pluto import ego_centred
from planners.pluto.contrastive import ContrastiveAugmenter, contrastive_features
from surround_aug.datatypes import SampleWindow
from surround_aug.reframe import recenter_on
from surround_aug.windows import make_sample, sample_steps

pytestmark = pytest.mark.data

WINDOW = SampleWindow(21, 30)  # most NGSIM scenes are shorter than 2 s + 8 s


def real_samples(shared_data):
    from surround_aug.io.argoverse2 import load_argoverse2
    from surround_aug.io.commonroad import load_commonroad

    root = shared_data / "commonroad_ngsim"
    with open(root / "manifest.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    scenes = []
    for location in ("lankershim", "us101"):  # the first two scenes of each location that hold a 7 s window
        long = [r["file"] for r in rows if r["location"] == location and float(r["duration_s"]) >= 7.0]
        scenes += [load_commonroad(root / name) for name in sorted(long)[:2]]
    scenes += [load_argoverse2(p) for p in sorted((shared_data / "argoverse2_sample").iterdir()) if p.is_dir()]
    samples = []
    for scene in scenes:
        steps = sample_steps(scene, WINDOW)
        for step in steps[:: max(1, len(steps) // 2)][:2]:
            s = make_sample(scene, int(step), WINDOW)
            samples.append(s)
            cur = s.current
            others = np.flatnonzero(s.tracks.valid[1:, cur] & s.tracks.valid[1:, cur + 1 :].all(1)) + 1
            if len(others):  # a surrounding vehicle as the ego (the paper's augmentation)
                samples.append(recenter_on(s, int(others[0])))
    return samples


@pytest.fixture(scope="module")
def samples(shared_data):
    out = real_samples(shared_data)
    if not out:
        pytest.skip("no sample window fits the real scenes")
    return out


def check_invariants(f, config, reframed: bool = False):
    """A featurized sample's invariants. ``reframed`` (a CIL positive: the anchor's features seen from the perturbed
    pose) keeps the anchor's agent order and polygons, so "nearest first" and "every polygon has a valid point"
    (a polygon may leave the map square with the shift) are the anchor's, not its own."""
    assert (f.ego_state[:3] == 0).all() and np.isfinite(f.ego_state).all()
    assert f.num_agents <= config.max_agents and f.agent_valid.all()
    if not reframed:
        dist = np.linalg.norm(f.agent_position, axis=-1)
        assert (np.diff(dist) >= -1e-4).all(), "agents nearest first"
        assert f.map_valid.any(-1).all(), "every polygon has a valid point"
    assert (np.abs(f.map_point_position[:, 0][f.map_valid]) < config.map_radius).all()
    assert f.num_reference_lines >= 1
    first = f.reference_position[:, 0]
    assert (np.linalg.norm(first, axis=-1) <= config.ref_max_start_distance + 1e-4).all()
    gaps = np.linalg.norm(np.diff(f.reference_position, axis=1), axis=-1)[f.reference_valid[:, 1:]]
    assert (gaps <= config.ref_line_spacing + 1e-4).all() and (gaps > 0.5).all()
    for name in ("agent_history", "agent_target", "ego_target", "map_point_position", "reference_future_projection"):
        assert np.isfinite(getattr(f, name)).all(), name
    np.testing.assert_allclose(f.ego_target[0, :2], 0.0, atol=5.0)  # 0.1 s from the origin


def test_real_samples_featurize_with_invariants(samples):
    featurizer = SkipInvalid(PlutoFeaturizer())
    items = [featurizer(s) for s in samples]
    assert featurizer.skipped <= len(samples) // 4, f"{featurizer.skipped} of {len(samples)} without a reference line"
    for item in items:
        if item is not None:
            check_invariants(item, featurizer.featurizer.config)
    assert any(it.augmented for it in items if it is not None)
    batch = collate(items)
    assert batch.batch_size + batch.num_skipped == len(samples)


def test_real_samples_contrastive_items(samples):
    featurizer, augmenter = PlutoFeaturizer(), ContrastiveAugmenter()
    items = [
        contrastive_features(ego_centred(s), featurizer, augmenter, np.random.default_rng(i))
        for i, s in enumerate(samples[:6])
    ]
    for it in items:
        check_invariants(it.anchor, featurizer.config)
        check_invariants(it.positive, featurizer.config, reframed=True)
        assert it.positive.num_polygons == it.anchor.num_polygons and it.positive.num_agents <= it.anchor.num_agents
        if it.negative_valid:
            check_invariants(it.negative, featurizer.config)
    batch = collate_contrastive(items)
    assert batch.concatenated().batch_size == 3 * len(items)


def test_cost_map_fill_matches_shapely_on_real_maps(samples):
    """The scanline fill of the drivable outlines (lane polygons, drivable areas) equals shapely's ``contains_xy``
    on the union of the same outlines repaired by ``make_valid``, at every pixel centre of a 100 m cost map."""
    import shapely

    from planners.features.cost_map import drivable_outlines, pixel_centres, ring_interiors, ring_polygons

    axis = pixel_centres(100, 1.0)
    xs, ys = np.meshgrid(axis, axis)
    filled = 0
    for sample in samples:
        points, offsets = drivable_outlines(ego_centred(sample).map, float(axis[-1]) + 1.0)
        expected = np.zeros(xs.shape, bool)
        if len(offsets) > 1:
            expected = shapely.contains_xy(shapely.union_all(ring_polygons(points, offsets)), xs, ys)
        np.testing.assert_array_equal(ring_interiors(points, offsets, axis), expected)
        filled += int(expected.sum())
    assert filled > 0.1 * len(samples) * xs.size  # the maps do hold drivable area
