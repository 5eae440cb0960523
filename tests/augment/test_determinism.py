"""Determinism of SurroundAugDataset: the same seed gives the same samples (contents, not only ids) for
``num_workers`` 0, 1 and 2 and after a resume, with and without ``transform=``; a crash inside a worker
keeps its context (item, base index, scene, step, row)."""

from __future__ import annotations

import hashlib

import numpy as np
import pytest
import torch
from augment_scenes import WINDOW
from torch.utils.data import DataLoader

from surround_aug.dataset import SurroundAugDataset
from surround_aug.datasets import SceneSampleDataset
from surround_aug.datatypes.sample import Sample
from surround_aug.policies import PerEgo, PerScene
from surround_aug.selection.filters import FilterConfig


@pytest.fixture(scope="module")
def base(road_scenes):
    return SceneSampleDataset(road_scenes, WINDOW)


def sample_digest(s: Sample) -> tuple:
    """Identity and a hash of every reframed array of a sample (ego track, all tracks, map, pose, route)."""
    h = hashlib.sha256()
    for arr in (
        s.tracks.position,
        s.tracks.heading,
        s.tracks.velocity,
        s.tracks.valid,
        s.scene_from_sample,
        s.route_lanes,
        s.map.centerlines.points,
        s.map.left_boundaries.points,
    ):
        h.update(np.ascontiguousarray(arr).tobytes())
    p = s.provenance
    return p.scene_id, p.current_step, p.ego_track_id, round(p.probability, 12), s.expert_row, h.hexdigest()


def featurize(s: Sample) -> dict[str, torch.Tensor]:
    """A small featurizer (module level, so workers can pickle it): ego future and the agents' current xy."""
    cur = s.current
    return {
        "ego_future": torch.from_numpy(s.tracks.position[0, cur + 1 :].copy()),
        "agents_now": torch.from_numpy(np.where(s.tracks.valid[:, cur, None], s.tracks.position[:, cur], 0.0)),
        "probability": torch.tensor(s.provenance.probability),
    }


def feature_digest(f: dict[str, torch.Tensor]) -> str:
    h = hashlib.sha256()
    for k in sorted(f):
        h.update(k.encode())
        h.update(f[k].numpy().tobytes())
    return h.hexdigest()


def epoch_items(ds: SurroundAugDataset, epoch: int, workers: int) -> list:
    ds.set_epoch(epoch)
    g = torch.Generator().manual_seed(100 + epoch)
    digest = sample_digest if ds.transform is None else feature_digest
    loader = DataLoader(
        ds, batch_size=3, shuffle=True, generator=g, num_workers=workers, collate_fn=lambda b: [digest(x) for x in b]
    )
    return [x for batch in loader for x in batch]


@pytest.mark.parametrize("transform", [None, featurize], ids=["samples", "transform"])
@pytest.mark.parametrize("policy", [PerScene(n_s=2), PerEgo()], ids=["per_scene", "per_ego"])
def test_same_samples_for_any_worker_count_and_after_resume(base, policy, transform):
    ds = SurroundAugDataset(
        base, policy, filters=FilterConfig.parse("disp", d_min=1.0), seed=11, transform=transform, progress=False
    )
    assert len(ds.plan) > 0
    runs = {0: [epoch_items(ds, e, 0) for e in (0, 1)]}
    assert len(set(runs[0][0])) == len(ds)  # every item distinct: the digest sees the reframing
    assert runs[0][0] != runs[0][1]
    for w in (1, 2):
        assert epoch_items(ds, 1, w) == runs[0][1]
    # Resume: a fresh dataset (other seed) restored from epoch 1's state reproduces epoch 1 exactly.
    ds.set_epoch(1)
    fresh = SurroundAugDataset(
        base, policy, filters=FilterConfig.parse("disp", d_min=1.0), seed=3, transform=transform, progress=False
    )
    fresh.load_state_dict(ds.state_dict())
    assert epoch_items(fresh, 1, 2) == runs[0][1]
    # and a different seed is a different draw (the test can fail)
    other = SurroundAugDataset(
        base, policy, filters=FilterConfig.parse("disp", d_min=1.0), seed=12, transform=transform, progress=False
    )
    assert sorted(epoch_items(other, 0, 0)) != sorted(runs[0][0])


def test_filters_keyword_replaces_the_selection_filters(base):
    ds = SurroundAugDataset(base, PerScene(1), filters=FilterConfig.parse("disp", d_min=20.0), progress=False)
    assert ds.selection.filters.enabled == {"disp"} and ds.selection.filters.d_min == 20.0
    assert ds.stats["passing_vehicles"] == 0  # nobody moves 20 m in 1 s of history (see test_report_counts)


def _explode(sample: Sample):
    raise ValueError("featurizer exploded")


def test_worker_crash_carries_item_scene_step_and_row(base):
    ds = SurroundAugDataset(base, PerScene(1), transform=_explode, progress=False)
    item = ds.num_originals + 2
    b, row, _ = ds.describe(item)
    sid, step = ds.index.scene_ids[b], int(ds.index.current_steps[b])
    loader = DataLoader(torch.utils.data.Subset(ds, [item]), batch_size=1, num_workers=1, collate_fn=list)
    with pytest.raises(RuntimeError) as err:
        next(iter(loader))
    msg = str(err.value)
    assert "DataLoader worker process 0" in msg
    assert f"SurroundAugDataset item {item}: base index {b}, scene '{sid}', current step {step}" in msg
    assert f"selected row {row}: ValueError: featurizer exploded" in msg
