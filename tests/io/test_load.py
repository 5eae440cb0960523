"""Format detection, folder expansion, the loader registry and unknown-file reporting."""

from __future__ import annotations

import gzip
import logging

import pytest
from cr_xml import scenario
from test_argoverse2 import write_scenario
from test_scene_cache import rich_scene

from surround_aug.errors import DataFormatError
from surround_aug.io.load import LOADERS, detect_format, load_scenes, scan, scene_files
from surround_aug.io.scene_cache import write_scene


@pytest.fixture()
def tree(tmp_path):
    (tmp_path / "cr" / "deep").mkdir(parents=True)
    (tmp_path / "cr" / "a.xml").write_text(scenario())
    (tmp_path / "cr" / "deep" / "b.xml.gz").write_bytes(gzip.compress(scenario().encode()))
    (tmp_path / "cr" / "notes.xml").write_text("<notes/>")
    (tmp_path / "README.md").write_text("hello")
    write_scene(rich_scene("cached"), tmp_path / "c.scene.npz")
    (tmp_path / "av2").mkdir()
    write_scenario(tmp_path / "av2")
    return tmp_path


def test_scene_files_expands_and_detects(tree, caplog):
    with caplog.at_level(logging.WARNING):
        found = scan([tree])
    got = [(p.relative_to(tree).as_posix(), f) for p, f in found.files]
    assert got == [
        ("av2/scenario_abc-123.parquet", "argoverse2"),
        ("c.scene.npz", "scene_cache"),
        ("cr/a.xml", "commonroad"),
        ("cr/deep/b.xml.gz", "commonroad"),
    ]
    assert sorted(p.name for p in found.unknown) == ["README.md", "notes.xml"]  # counted, not silently skipped
    assert [p.name for p in found.companions] == ["log_map_archive_abc-123.json"]
    assert "skipped 2 file(s) of no known format" in caplog.text
    assert scene_files([tree]) == found.files


def test_load_scenes(tree):
    scenes = list(load_scenes([tree]))
    assert [s.source for s in scenes] == ["argoverse2", "commonroad", "commonroad", "commonroad"]
    assert scenes[1].scene_id == "cached"


def test_explicit_unknown_file_is_an_error(tree):
    with pytest.raises(ValueError, match=r"README\.md' is not a scene file of any known format"):
        scene_files([tree / "README.md"])
    with pytest.raises(FileNotFoundError):
        scene_files([tree / "nope.xml"])


def test_broken_cache_is_reported_not_skipped(tree):
    (tree / "bad.scene.npz").write_bytes(b"garbage")
    assert detect_format(tree / "bad.scene.npz") == "scene_cache"
    with pytest.raises(DataFormatError, match=r"bad\.scene\.npz"):
        list(load_scenes([tree / "bad.scene.npz"]))


def test_registry_names():
    assert set(LOADERS) == {"scene_cache", "commonroad", "argoverse2", "nuplan", "pluto_cache"}
    assert all(loader.name == name for name, loader in LOADERS.items())
