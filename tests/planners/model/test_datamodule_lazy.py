"""A scene cache as the DataModule's source is read lazily (one scene per item, from disk) and gives the training
items of the same scenes loaded into memory; its listing and index are built once and read back."""

from __future__ import annotations

import pytest

import surround_aug.datasets as datasets
from planners.datamodule import DrivingDataModule
from surround_aug.io.procedural.generator import generate_scenes
from surround_aug.io.scene_cache import write_scenes

SMALL = dict(
    stride=20, val_fraction=0.25, test_fraction=0.2, augment=True, contrastive=False, max_agents=8,
    max_polygons=16, points_per_polyline=5, max_ref_points=20, max_ref_lines=2, cost_map_size=0,
)  # fmt: skip


@pytest.fixture(scope="module")
def cache(tmp_path_factory):
    folder = tmp_path_factory.mktemp("scene_cache")
    write_scenes(generate_scenes(12, 0), folder)
    return folder


def _items(data: DrivingDataModule) -> tuple[dict, int]:
    """``{(scene id, current step): eligible pool size}`` of the training samples, and the item count. (Which
    vehicle each sample draws depends on its place in the base: the lazy base lists files by name.)"""
    train = data.datasets["train"]
    index = train.index
    keys = zip(index.scene_ids.tolist(), index.current_steps.tolist(), strict=True)
    return dict(zip(keys, index.pool_sizes.tolist(), strict=True)), len(train)


def test_a_scene_cache_is_read_lazily_and_trains_on_what_memory_would(cache, tmp_path) -> None:
    lazy = DrivingDataModule(source="cache", paths=[str(cache)], index_cache_dir=str(tmp_path), **SMALL)
    eager = DrivingDataModule(source="procedural", num_scenes=12, index_cache=False, **SMALL)
    splits = lazy.lazy_splits()
    assert splits is not None and eager.lazy_splits() is None
    assert {k: sorted(ds.scene_ids) for k, ds in splits.items()} == {
        k: sorted(s.scene_id for s in v) for k, v in eager.split_scenes().items()
    }
    lazy.setup("fit")
    eager.setup("fit")
    assert isinstance(lazy.datasets["train"].base, datasets.CachedSceneDataset)
    pools, count = _items(lazy)
    assert (pools, count) == _items(eager) and count > len(pools) > 12  # originals and surrounding vehicles
    assert lazy.dt == eager.dt == pytest.approx(0.1)
    assert lazy.summary()["train_scenes"] == eager.summary()["train_scenes"]
    assert len(lazy.test_scenes()) == len(eager.test_scenes())


def test_the_listing_and_the_index_are_read_back_without_opening_a_scene(cache, tmp_path, monkeypatch) -> None:
    DrivingDataModule(source="cache", paths=[str(cache)], index_cache_dir=str(tmp_path), **SMALL).setup("fit")
    assert len(list(tmp_path.glob("scene-listing-*.npz"))) == 1  # every file, once

    def no_read(path):
        raise AssertionError(f"read {path}")

    monkeypatch.setattr(datasets, "read_scene", no_read)
    again = DrivingDataModule(source="cache", paths=[str(cache)], index_cache_dir=str(tmp_path), **SMALL)
    again.setup("fit")  # the listing, the split and the selection index all come from the cache
    assert len(again.datasets["train"]) > 0
    with pytest.raises(RuntimeError, match="read"):
        again.datasets["train"][0]  # items read their scene on demand


def test_a_corrupt_listing_is_reported_and_rebuilt(cache, tmp_path) -> None:
    DrivingDataModule(source="cache", paths=[str(cache)], index_cache_dir=str(tmp_path), **SMALL).lazy_splits()
    (listing,) = tmp_path.glob("scene-listing-*.npz")
    listing.write_bytes(b"not an npz")
    with pytest.warns(UserWarning, match="scene listing .* is unreadable"):
        splits = DrivingDataModule(
            source="cache", paths=[str(cache)], index_cache_dir=str(tmp_path), **SMALL
        ).lazy_splits()
    assert sum(len(ds.paths) for ds in splits.values()) == 12


def _reads_in_order(data: DrivingDataModule, monkeypatch) -> tuple[int, int, int]:
    """Scene files read while the training items are taken in the loader sampler's order (one process), the
    number of training items and of training scenes."""
    train = data.datasets["train"]
    reads = []
    real = datasets.read_scene
    monkeypatch.setattr(datasets, "read_scene", lambda path, **kw: reads.append(path) or real(path, **kw))
    train.base._cache.clear()
    for item in data.train_dataloader().sampler:
        train.base[train.describe(item)[0]]  # the base sample an item reads (features are not needed here)
    return len(reads), len(train), len(set(train.item_scene_ids().tolist()))


def test_a_scene_window_order_reads_each_scene_once_per_epoch(cache, tmp_path, monkeypatch) -> None:
    """With ``shuffle_scene_window`` <= ``scene_cache_size`` each training scene is read once for all of its
    items (windows and augmented copies); the plain shuffle of the same items reads more."""
    common = dict(source="cache", paths=[str(cache)], index_cache_dir=str(tmp_path), scene_cache_size=2, **SMALL)
    windowed = DrivingDataModule(shuffle_scene_window=2, **common)
    windowed.setup("fit")
    reads, items, scenes = _reads_in_order(windowed, monkeypatch)
    assert reads == scenes < items
    plain = DrivingDataModule(**common)
    plain.setup("fit")
    plain_reads, plain_items, _ = _reads_in_order(plain, monkeypatch)
    assert plain_items == items and plain_reads > reads


def test_a_scene_window_wider_than_the_cache_warns_and_a_negative_one_is_refused(cache, tmp_path) -> None:
    with pytest.raises(ValueError, match="shuffle_scene_window must be >= 0"):
        DrivingDataModule(source="cache", paths=[str(cache)], shuffle_scene_window=-1, **SMALL)
    data = DrivingDataModule(
        source="cache", paths=[str(cache)], index_cache_dir=str(tmp_path), scene_cache_size=2,
        shuffle_scene_window=3, **SMALL,
    )  # fmt: skip
    with pytest.warns(UserWarning, match="shuffle_scene_window 3 > scene_cache_size 2"):
        data.setup("fit")
