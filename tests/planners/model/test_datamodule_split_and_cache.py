"""DrivingDataModule splits by log (the scenes of one file of several go to one split together; a one-scene file or a
generated scene by its own id, as before) and keeps the training selection index on disk (built once, read back)."""

from __future__ import annotations

import numpy as np
import pytest

from planners.datamodule import DrivingDataModule, scene_split, split_keys
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.index import SelectionIndex


def _scene(scene_id: str, source_file: str = ""):
    t = np.arange(30) * 0.1
    positions = np.stack([np.stack([10.0 * t + 5 * k, np.zeros_like(t)], -1) for k in range(2)])
    return scene_from_tracks(tracks_from_positions(positions, 0.1), straight_road(1), scene_id=scene_id,
                             source_file=source_file)  # fmt: skip


def test_split_keys_group_the_scenes_of_a_file_of_several() -> None:
    scenes = [
        _scene("t1", "/data/logs/2021.05.12.db"),
        _scene("t2", "/elsewhere/2021.05.12.db"),  # the same log name under another folder: the same log
        _scene("b", "/data/USA_US101-1_1_T-1.xml"),  # a file of one scene
        _scene("g"),  # generated: no file
    ]
    assert split_keys(scenes, "log") == ["2021.05.12.db", "2021.05.12.db", "b", "g"]
    assert split_keys(scenes, "scene") == ["t1", "t2", "b", "g"]
    with pytest.raises(ValueError, match="split_by"):
        split_keys(scenes, "window")  # type: ignore[arg-type]


def test_the_entries_of_a_pluto_cache_split_by_their_log_folder() -> None:
    """Every cache entry's file is ``feature.gz``: the log is the ``<log>`` folder of
    ``<log>/<type>/<token>/feature.gz``, not the file name (which would put the whole cache in one split)."""
    scenes = [
        _scene("a1", "/cache/log-a/stopping/0011/feature.gz"),
        _scene("a2", "/cache/log-a/following/0012/feature.gz"),
        _scene("b1", "/cache/log-b/stopping/0021/feature.gz"),
        _scene("b2", "/cache/log-b/stopping/0022/feature.gz"),
        _scene("c1", "/cache/log-c/stopping/0031/feature.gz"),  # the only entry of its log: its own id
    ]
    assert split_keys(scenes, "log") == ["log-a", "log-a", "log-b", "log-b", "c1"]


def test_every_log_lands_in_one_split_and_single_scene_files_keep_their_split(monkeypatch) -> None:
    logs = [[_scene(f"log{i}_token{j}", f"/db/log{i}.db") for j in range(4)] for i in range(30)]
    singles = [_scene(f"single{i}", f"/xml/single{i}.xml") for i in range(20)]
    scenes = [s for log in logs for s in log] + singles
    for split_by in ("log", "scene"):
        data = DrivingDataModule(val_fraction=0.3, test_fraction=0.2, split_by=split_by)
        monkeypatch.setattr(data, "_load_scenes", lambda: scenes)
        where = {s.scene_id: split for split, part in data.split_scenes().items() for s in part}
        for s in singles:
            assert where[s.scene_id] == scene_split(s.scene_id, 0.3, 0.2)
        per_log = [{where[s.scene_id] for s in log} for log in logs]
        if split_by == "log":
            assert all(len(splits) == 1 for splits in per_log)
            assert {next(iter(x)) for x in per_log} == {"train", "val", "test"}
        else:  # by window: some log is spread over splits (what the log split prevents)
            assert any(len(splits) > 1 for splits in per_log)


SMALL = dict(
    num_scenes=6, stride=20, val_fraction=0.3, test_fraction=0.0, augment=True, contrastive=False, max_agents=8,
    max_polygons=16, points_per_polyline=5, max_ref_points=20, max_ref_lines=2, cost_map_size=0,
)  # fmt: skip


def test_the_selection_index_is_built_once_and_read_back(tmp_path, monkeypatch) -> None:
    first = DrivingDataModule(**SMALL, index_cache_dir=str(tmp_path))
    first.setup("fit")
    (cached,) = tmp_path.glob("selection-index-*.npz")

    def no_build(*args, **kwargs):
        raise AssertionError("the index was rebuilt, not read from the cache")

    monkeypatch.setattr(SelectionIndex, "_compute", staticmethod(no_build))
    second = DrivingDataModule(**SMALL, index_cache_dir=str(tmp_path))
    second.setup("fit")
    a, b = first.datasets["train"].index, second.datasets["train"].index
    assert np.array_equal(a.pool_sizes, b.pool_sizes) and np.array_equal(a.scene_ids, b.scene_ids)
    assert len(first.datasets["train"]) == len(second.datasets["train"])
    # another selection setting is another index
    with pytest.raises(AssertionError, match="rebuilt"):
        DrivingDataModule(**SMALL, index_cache_dir=str(tmp_path), selection_radius=30.0).setup("fit")


def test_no_index_cache_writes_nothing(tmp_path, monkeypatch) -> None:
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    DrivingDataModule(**SMALL, index_cache=False).setup("fit")
    assert not list(tmp_path.rglob("*.npz"))
    DrivingDataModule(**SMALL).setup("fit")  # on by default, under $XDG_CACHE_HOME
    assert len(list((tmp_path / "surround_aug" / "index").glob("selection-index-*.npz"))) == 1
