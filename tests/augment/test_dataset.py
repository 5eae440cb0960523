"""SurroundAugDataset: items, provenance, determinism across workers and resume, reporting, errors."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from augment_scenes import WINDOW
from torch.utils.data import DataLoader, DistributedSampler

from surround_aug.dataset import SurroundAugDataset, provenance_arrays
from surround_aug.datasets import SceneSampleDataset
from surround_aug.policies import PerEgo, PerScene
from surround_aug.selection.candidates import SelectionConfig
from surround_aug.selection.filters import FilterConfig


@pytest.fixture(scope="module")
def base(road_scenes):
    return SceneSampleDataset(road_scenes, WINDOW)


def ids(batch):
    return [(s.provenance.scene_id, s.provenance.current_step, s.provenance.ego_track_id) for s in batch]


def epoch_ids(ds, epoch, workers):
    ds.set_epoch(epoch)
    g = torch.Generator().manual_seed(100 + epoch)
    loader = DataLoader(ds, batch_size=4, shuffle=True, generator=g, num_workers=workers, collate_fn=ids)
    return [x for b in loader for x in b]


def test_items_originals_then_augmented_with_provenance(base):
    ds = SurroundAugDataset(base, PerScene(n_s=2), seed=1, progress=False)
    assert len(ds) == 20 + 32  # 16 samples with 3 eligible vehicles -> 2 each; the lonely scene none
    orig = ds[3]
    assert not orig.provenance.augmented and orig.provenance.probability == 1.0
    assert orig.expert_row == 0 and orig.provenance.ego_track_id == orig.provenance.expert_track_id
    np.testing.assert_allclose(orig.tracks.position[0, WINDOW.current], 0.0, atol=1e-9)
    np.testing.assert_allclose(orig.scene_from_sample[:2], base[3].tracks.position[0, WINDOW.current], atol=1e-9)
    for item in range(20, len(ds)):
        b, row, p = ds.describe(item)
        s = ds[item]
        src = base[b]
        assert s.provenance.augmented and s.provenance.scene_id == src.provenance.scene_id
        assert s.provenance.ego_track_id == src.tracks.track_id[row]
        assert s.provenance.expert_track_id == src.tracks.track_id[0]
        assert s.expert_row == row and s.provenance.probability == pytest.approx(p)
        assert 0 < p < 1
        np.testing.assert_allclose(s.tracks.position[0, WINDOW.current], 0.0, atol=1e-9)
        assert abs(s.tracks.heading[0, WINDOW.current]) < 1e-9
    arr = provenance_arrays(ds)
    assert [ds.describe(i) for i in (0, 25)] == [
        (int(arr["base_index"][i]), int(arr["row"][i]), float(arr["probability"][i])) for i in (0, 25)
    ]


def test_include_original_false_and_transform(base):
    ds = SurroundAugDataset(base, PerScene(1), include_original=False, transform=lambda s: s.provenance, progress=False)
    assert len(ds) == 16
    assert all(ds[i].augmented for i in range(len(ds)))
    assert ds.stats["originals"] == 0 and ds.stats["augmented"] == 16


def test_report_counts(base):
    cfg = SelectionConfig(filters=FilterConfig.parse("disp", d_min=20.0))
    ds = SurroundAugDataset(base, PerScene(1), selection=cfg, progress=False)
    s = ds.stats
    assert s["samples"] == 20 and s["samples_without_eligible"] == 4 and s["scenes_without_eligible"] == 1
    assert s["scenes"] == 5 and s["eligible_vehicles"] == 48
    # 1 s of history (11 steps of 0.1 s) at <= 13 m/s: no vehicle moves 20 m, so all are filtered out
    assert s["passing_vehicles"] == 0 and s["filtered_out_by"] == {"disp": 48} and s["filtered_out"] == 48
    assert s["samples_all_filtered_out"] == 16 and s["augmented"] == 0 and len(ds) == 20
    text = ds.report()
    assert "4 samples with no eligible vehicle (1 scenes)" in text and "16 with all filtered out" in text


@pytest.mark.parametrize("policy", [PerScene(1), PerEgo()])
def test_same_ids_for_any_worker_count_and_after_resume(base, policy):
    ds = SurroundAugDataset(base, policy, seed=7, progress=False)
    runs = {w: [epoch_ids(ds, e, w) for e in range(3)] for w in (0, 1, 2)}
    assert runs[0] == runs[1] == runs[2]
    assert runs[0][0] != runs[0][1]  # epochs differ
    # resume mid-training: a fresh dataset restored from the state after epoch 1
    ds.set_epoch(1)
    state = ds.state_dict()
    fresh = SurroundAugDataset(base, policy, seed=0, progress=False)
    fresh.load_state_dict(state)
    assert fresh.seed == 7 and fresh.epoch == 1
    assert epoch_ids(fresh, 1, 0) == runs[0][1] and epoch_ids(fresh, 2, 2) == runs[0][2]
    with pytest.raises(ValueError, match="policy"):
        SurroundAugDataset(base, PerScene(2), progress=False).load_state_dict(state)


def test_freeze_draw_keeps_epoch_zero(base):
    ds = SurroundAugDataset(base, PerScene(1), seed=2, freeze_draw=True, progress=False)
    first = ds.plan.row.copy()
    for e in (1, 2, 3):
        ds.set_epoch(e)
        np.testing.assert_array_equal(ds.plan.row, first)


def test_distributed_sampler_ranks_partition_the_items(base):
    per_rank = []
    for rank in (0, 1):
        ds = SurroundAugDataset(base, PerScene(1), seed=4, progress=False)  # built independently on each rank
        sampler = DistributedSampler(ds, num_replicas=2, rank=rank, shuffle=True, seed=4)
        sampler.set_epoch(1)
        ds.set_epoch(1)
        per_rank.append([x for b in DataLoader(ds, batch_size=3, sampler=sampler, collate_fn=ids) for x in b])
    assert len(per_rank[0]) == len(per_rank[1]) == 18
    all_items = set(epoch_ids(ds, 1, 0))
    assert set(per_rank[0]) | set(per_rank[1]) == all_items


def test_errors_name_the_base_index_scene_and_step(base):
    def broken(sample):
        raise ValueError("featurizer failed")

    ds = SurroundAugDataset(base, PerScene(1), transform=broken, progress=False)
    with pytest.raises(RuntimeError, match=r"base index 6, scene 'road-1', current step 20.*featurizer failed"):
        ds[6]
    with pytest.raises(IndexError):
        ds[len(ds)]
