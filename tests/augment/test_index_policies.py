"""SelectionIndex (flat arrays, workers, disk cache) and the PerScene / PerEgo draw plans."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest
from augment_scenes import WINDOW, road_scene

import surround_aug.index as index_module
from surround_aug.datasets import CachedSceneDataset, SceneSampleDataset
from surround_aug.index import SelectionIndex
from surround_aug.io.scene_cache import write_scenes
from surround_aug.policies import PerEgo, PerScene
from surround_aug.selection.candidates import SelectionConfig, candidate_stats
from surround_aug.selection.filters import FilterConfig

ALL_FILTERS = SelectionConfig(filters=FilterConfig.parse("disp,comf,ttc"))


@pytest.fixture(scope="module")
def base(road_scenes):
    return SceneSampleDataset(road_scenes, WINDOW)


def test_base_dataset_index_and_fingerprint(road_scenes, base, tmp_path):
    # 46 steps, window 11 + 20, stride 5: current steps 10, 15, 20, 25 per scene
    assert len(base) == 4 * len(road_scenes)
    np.testing.assert_array_equal(base.current_steps[:4], [10, 15, 20, 25])
    assert base.scene_id_of(5) == road_scenes[1].scene_id
    sample = base[5]
    assert sample.expert_row == 0 and sample.provenance.current_step == 15
    assert base.fingerprint() == SceneSampleDataset(road_scenes, WINDOW).fingerprint()
    assert base.fingerprint() != SceneSampleDataset(road_scenes[:-1], WINDOW).fingerprint()
    assert (
        base.fingerprint()
        != SceneSampleDataset([road_scene(s + 1) for s in range(4)] + road_scenes[-1:], WINDOW).fingerprint()
    )
    paths = write_scenes(road_scenes, tmp_path / "cache")
    cached = CachedSceneDataset(paths, WINDOW, cache_size=2)
    assert len(cached) == len(base) and cached.scene_id_of(5) == base.scene_id_of(5)
    for i in (0, 7, 13, 2):
        np.testing.assert_array_equal(cached[i].tracks.position, base[i].tracks.position)
    assert len(cached._cache) == 2
    fp = cached.fingerprint()
    assert fp == CachedSceneDataset(paths, WINDOW).fingerprint()
    write_scenes([road_scene(0, road_scenes[0].scene_id, num_steps=51)], tmp_path / "cache")
    assert CachedSceneDataset(paths, WINDOW).fingerprint() != fp


def test_index_matches_candidate_stats_per_sample(base):
    idx = SelectionIndex.build(base, ALL_FILTERS, progress=False)
    assert len(idx) == len(base)
    for i in range(len(base)):
        ref = candidate_stats(base[i], ALL_FILTERS)
        got = idx.stats_of(i)
        for name in (
            "rows",
            "heading_deviation",
            "displacement",
            "comfort_violations",
            "ttc_violations",
            "passes_filters",
            "observed_heading_deviation",
        ):
            np.testing.assert_array_equal(getattr(got, name), getattr(ref, name), err_msg=name)
        assert got.expert_displacement == ref.expert_displacement
        assert idx.scene_ids[i] == base.scene_id_of(i)
    # the lonely scene has no eligible vehicle; the others have the three road vehicles
    np.testing.assert_array_equal(idx.pool_sizes, [3] * 16 + [0] * 4)


def test_index_identical_for_any_worker_count(base):
    ref = SelectionIndex.build(base, ALL_FILTERS, progress=False)
    par = SelectionIndex.build(base, ALL_FILTERS, num_workers=2, chunk_size=3, progress=False)
    for name in index_module._ARRAYS:
        np.testing.assert_array_equal(getattr(par, name), getattr(ref, name), err_msg=name)


def test_index_cache_reused_invalidated_and_rebuilt_when_corrupt(base, tmp_path, monkeypatch):
    calls = []
    real = index_module._compute_range

    def counting(*args, **kw):
        calls.append(args[2:4])
        return real(*args, **kw)

    monkeypatch.setattr(index_module, "_compute_range", counting)
    first = SelectionIndex.build(base, ALL_FILTERS, cache_dir=tmp_path, progress=False)
    assert len(calls) == 1 and not first.from_cache
    second = SelectionIndex.build(base, ALL_FILTERS, cache_dir=tmp_path, progress=False)
    assert len(calls) == 1 and second.from_cache  # no pass the second time
    np.testing.assert_array_equal(second.heading_deviation, first.heading_deviation)
    other = SelectionConfig(radius=30.0, filters=ALL_FILTERS.filters)
    SelectionIndex.build(base, other, cache_dir=tmp_path, progress=False)
    assert len(calls) == 2  # a parameter changed: a new key, a new pass
    files = sorted(tmp_path.glob("selection-index-*.npz"))
    assert len(files) == 2
    for f in files:
        f.write_bytes(b"not an npz at all")
    with pytest.warns(UserWarning, match="unreadable"):
        rebuilt = SelectionIndex.build(base, ALL_FILTERS, cache_dir=tmp_path, progress=False)
    assert len(calls) == 3 and not rebuilt.from_cache
    np.testing.assert_array_equal(rebuilt.rows, first.rows)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert SelectionIndex.build(base, ALL_FILTERS, cache_dir=tmp_path, progress=False).from_cache


def test_index_error_names_the_item():
    class Broken(SceneSampleDataset):
        def __getitem__(self, index):
            if index == 2:
                raise KeyError("boom")
            return super().__getitem__(index)

    with pytest.raises(RuntimeError, match=r"base item 2 \(scene 'road-0'\).*boom"):
        SelectionIndex.build(Broken([road_scene(0)], WINDOW), progress=False)


@pytest.fixture(scope="module")
def index(base):
    return SelectionIndex.build(base, SelectionConfig(), progress=False)


def test_per_scene_plan_counts_probabilities_and_determinism(index):
    plan = PerScene(n_s=2, tau=0.5).plan(index, seed=3, epoch=1)
    counts = np.bincount(plan.base_index, minlength=len(index))
    np.testing.assert_array_equal(counts, np.minimum(2, index.pool_sizes))
    for i in range(len(index)):
        rows = plan.row[plan.base_index == i]
        assert len(set(rows.tolist())) == len(rows)
        assert set(rows.tolist()) <= set(index.stats_of(i).rows.tolist())
    # probabilities are the softmax of h / tau over the sample's pool
    st = index.stats_of(0)
    p = np.exp(st.heading_deviation / 0.5) / np.exp(st.heading_deviation / 0.5).sum()
    for r, q in zip(plan.row[plan.base_index == 0], plan.probability[plan.base_index == 0], strict=True):
        assert q == pytest.approx(p[st.rows.tolist().index(r)])
    again = PerScene(n_s=2, tau=0.5).plan(index, seed=3, epoch=1)
    np.testing.assert_array_equal(again.row, plan.row)
    epochs = {tuple(PerScene(1, 0.5).plan(index, 3, e).row.tolist()) for e in range(6)}
    assert len(epochs) > 1  # re-drawn each epoch


def test_per_scene_draw_depends_only_on_seed_epoch_and_index(index):
    """A sample's draw is the same whatever the other samples are (here: a sub-index)."""
    full = PerScene(1, 0.5).plan(index, 5, 2)
    keep = 8
    arrays = {n: getattr(index, n) for n in index_module._ARRAYS}
    arrays.update(offsets=index.offsets[: keep + 1], observed_offsets=index.observed_offsets[: keep + 1])
    sub = SelectionIndex(**arrays, config=index.config)
    part = PerScene(1, 0.5).plan(sub, 5, 2)
    np.testing.assert_array_equal(part.row, full.row[full.base_index < keep])


def test_per_scene_tau_limits(index):
    st_rows = [index.stats_of(i) for i in range(16)]
    greedy = PerScene(1, 1e-6).plan(index, 0, 0)
    for i, s in enumerate(st_rows):  # tau -> 0: the largest heading deviation
        assert greedy.row[greedy.base_index == i][0] == s.rows[np.argmax(s.heading_deviation)]
    uniform = PerScene(3, math.inf).plan(index, 0, 0)
    np.testing.assert_allclose(uniform.probability, 1 / 3)
    assert len(PerScene(0).plan(index, 0, 0)) == 0


def test_per_ego_pool_size_and_default_n_e(index):
    plan = PerEgo(tau=0.5).plan(index, 1, 0)
    assert len(plan) == len(index)  # N_e defaults to the number of expert samples (16 <= 48 pooled)
    pairs = set(zip(plan.base_index.tolist(), plan.row.tolist(), strict=True))
    assert len(pairs) == len(plan)  # without replacement over the pooled candidates
    assert np.all(np.diff(plan.base_index) >= 0)
    pooled_h = index.heading_deviation[index.passes_filters]
    z = np.exp(pooled_h / 0.5).sum()
    cand = {
        (int(b), int(r)): h for b, r, h in zip(index.candidate_sample, index.rows, index.heading_deviation, strict=True)
    }
    for b, r, p in zip(plan.base_index, plan.row, plan.probability, strict=True):
        assert p == pytest.approx(np.exp(cand[(int(b), int(r))] / 0.5) / z)
    assert len(PerEgo(n_e=5).plan(index, 1, 0)) == 5
    assert len(PerEgo(n_e=1000).plan(index, 1, 0)) == int(index.pool_sizes.sum())  # capped by the pool
    np.testing.assert_array_equal(PerEgo().plan(index, 1, 0).row, plan.row)
