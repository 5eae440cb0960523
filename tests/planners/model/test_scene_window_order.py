"""``scene_window_order`` and ``EpochShuffle(scene_window=K)``: a permutation whose runs of K scenes are
contiguous, a pure function of (seed, epoch), and the items' scenes read vectorized equal the per-item ones."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.datamodule import EpochShuffle, item_scene_ids, scene_window_order


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 9), min_size=0, max_size=60), st.integers(1, 5), st.integers(0, 2**31))
def test_runs_of_k_scenes_are_contiguous(scenes, window, seed):
    scene_of = np.asarray([f"s{k}" for k in scenes])
    order = scene_window_order(scene_of, window, np.random.default_rng(seed))
    assert sorted(order.tolist()) == list(range(len(scenes)))  # a permutation
    visited = scene_of[order]
    # cut the order where the set of scenes seen in the current run would exceed `window`: every scene then
    # lies in exactly one run, and there are as many runs as ceil(scenes / window)
    runs, current = [], []
    for sid in visited.tolist():
        if sid not in current and len(current) == window:
            runs.append(current)
            current = []
        if sid not in current:
            current.append(sid)
    if current:
        runs.append(current)
    flat = [sid for run in runs for sid in run]
    assert len(flat) == len(set(flat)) == len(set(scenes))
    assert len(runs) == -(-len(set(scenes)) // window)


def test_hand_computed_window_of_one_groups_each_scene():
    scene_of = np.asarray(["a", "b", "a", "c", "b", "a"])
    order = scene_window_order(scene_of, 1, np.random.default_rng(0))
    visited = "".join(scene_of[order])
    assert sorted(visited) == sorted("abacba")
    assert visited.count("a") == 3 and "aaa" in visited and "bb" in visited  # each scene's items together


class _Items:
    """A dataset of items whose scene is ``scenes[i]`` (through ``scene_id_of`` only)."""

    def __init__(self, scenes):
        self.scenes = list(scenes)

    def __len__(self):
        return len(self.scenes)

    def scene_id_of(self, i):
        return self.scenes[i]


def test_the_sampler_is_a_function_of_seed_and_epoch():
    data = _Items(f"s{i % 7}" for i in range(40))
    a, b = EpochShuffle(data, 3, scene_window=2), EpochShuffle(data, 3, scene_window=2)
    a.set_epoch(4)
    list(b)  # iterating epoch 0 first changes nothing for epoch 4
    b.set_epoch(4)
    assert list(a) == list(b)
    b.set_epoch(5)
    assert list(a) != list(b)
    assert sorted(a) == list(range(40)) and len(a) == 40


def test_item_scene_ids_needs_a_scene_lookup():
    with pytest.raises(TypeError, match="cannot group its items"):
        item_scene_ids([1, 2, 3])
    with pytest.raises(ValueError, match="scene_window must be >= 0"):
        EpochShuffle(_Items(["a"]), 0, scene_window=-1)


def test_surround_aug_item_scene_ids_equal_the_per_item_lookup():
    from planners.datamodule import DrivingDataModule

    data = DrivingDataModule(
        num_scenes=6, stride=40, val_fraction=0.0, test_fraction=0.0, augment=True, contrastive=False,
        max_agents=8, max_polygons=16, points_per_polyline=5, max_ref_points=20, max_ref_lines=2, cost_map_size=0,
        index_cache=False,
    )  # fmt: skip
    data.setup("fit")
    train = data.datasets["train"]
    assert len(train) > train.num_originals  # augmented items too
    ids = train.item_scene_ids()
    assert ids.tolist() == [train.scene_id_of(i) for i in range(len(train))]
