"""A scene folder's generator manifest: written by ``generate``, copied into a split's meta by ``curate-hard``, and
``generate --for-split`` rebuilds exactly the split's scenes from it."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
import yaml

from surround_aug.cli import main
from surround_aug.io.load import scan
from surround_aug.io.procedural import NoiseConfig, ProceduralConfig
from surround_aug.io.procedural.manifest import config_from_dict, config_to_dict, read_manifest, split_indices
from surround_aug.io.scene_cache import MANIFEST, read_scene


def test_a_config_survives_the_round_trip_through_json():
    config = replace(
        ProceduralConfig(duration_s=17.5, situations=("cut_in", "changing_lane"), shoulder_width=1.0),
        noise=NoiseConfig.sensor_like(),
    )
    assert config_from_dict(json.loads(json.dumps(config_to_dict(config)))) == config
    with pytest.raises(ValueError, match=r"m.json: unknown ProceduralConfig field\(s\) \['lanes'\]"):
        config_from_dict({**config_to_dict(config), "lanes": 3}, "m.json")
    with pytest.raises(ValueError, match="m.json: shoulder_width"):
        config_from_dict({**config_to_dict(config), "shoulder_width": -1.0}, "m.json")


def test_split_indices_read_the_seed_and_indices_of_procedural_ids():
    ids = ["procedural-curve-s300000-i12", "procedural-intersection-s300000-i3", "procedural-curve-s300000-i12"]
    assert split_indices(ids) == (300000, [3, 12])
    with pytest.raises(ValueError, match="'USA_Lanker-1' is not a procedural one"):
        split_indices(["USA_Lanker-1"], "s.yaml")
    with pytest.raises(ValueError, match="2 seeds"):
        split_indices(["procedural-curve-s1-i0", "procedural-curve-s2-i0"])


def test_generate_for_split_rebuilds_just_the_splits_scenes(tmp_path, capsys):
    full = tmp_path / "full"
    args = ["generate", "--out", str(full), "-n", "5", "--seed", "7", "--duration", "12", "--shoulder-width", "1"]
    assert main([*args, "--situations", "cut_in,changing_lane"]) == 0
    record = read_manifest(full)
    assert record["seed"] == 7 and record["n"] == 5 and record["config"]["shoulder_width"] == 1.0
    scan_full = scan([full])
    assert (full / MANIFEST) in scan_full.companions and not scan_full.unknown  # not reported as a stray file
    names = sorted(p.name for p in full.glob("*.scene.npz"))
    picked = [names[1], names[3]]
    split = tmp_path / "split.yaml"
    scenarios = [{"scene_id": n.removesuffix(".scene.npz"), "start_step": 20, "type": "changing_lane"} for n in picked]
    split.write_text(yaml.safe_dump({"scenarios": scenarios, "meta": {"generator": record}}))
    again = tmp_path / "again"
    assert main(["generate", "--out", str(again), "--for-split", str(split)]) == 0
    assert sorted(p.name for p in again.glob("*.scene.npz")) == picked
    for name in picked:
        a, b = read_scene(full / name), read_scene(again / name)
        assert a.scene_id == b.scene_id and a.tags == b.tags
        np.testing.assert_array_equal(a.tracks.position, b.tracks.position)
        assert len(a.map.drivable_areas) == len(b.map.drivable_areas)
    indices = sorted(int(n.removesuffix(".scene.npz").rsplit("-i", 1)[1]) for n in picked)
    assert read_manifest(again)["indices"] == indices


def test_generate_for_split_names_what_is_missing(tmp_path, cli_error):
    split = tmp_path / "split.yaml"
    split.write_text(
        yaml.safe_dump({"scenarios": [{"scene_id": "procedural-curve-s1-i0", "start_step": 20, "type": "x"}]})
    )
    assert "split.yaml: no meta.generator" in cli_error(
        ["generate", "--out", str(tmp_path / "o"), "--for-split", str(split)]
    )
    assert "give -n N or --for-split SPLIT" in cli_error(["generate", "--out", str(tmp_path / "o")])


def test_a_datamodule_tests_on_a_split_built_from_its_generator_record(tmp_path):
    from planners.datamodule import DrivingDataModule
    from surround_aug.io.procedural import generate_scene
    from surround_aug.io.procedural.manifest import manifest, split_scenes

    config = ProceduralConfig(duration_s=17.5, shoulder_width=1.0)
    ids = [generate_scene(11, i, config).scene_id for i in (4, 1)]
    split = tmp_path / "split.yaml"
    scenarios = [{"scene_id": i, "start_step": 20, "type": "high_magnitude_speed"} for i in ids]
    split.write_text(yaml.safe_dump({"scenarios": scenarios, "meta": {"generator": manifest(11, range(6), config)}}))
    assert [s.scene_id for s in split_scenes(split)] == sorted(ids, key=lambda i: int(i.rsplit("-i", 1)[1]))
    data = DrivingDataModule(num_scenes=4, test_source="split", test_split=str(split))
    assert sorted(s.scene.scene_id for s in data.test_scenarios().scenarios) == sorted(ids)
    with pytest.raises(ValueError, match="test_source 'split' needs test_split"):
        DrivingDataModule(num_scenes=4, test_source="split")


def test_a_datamodule_generates_with_the_procedural_settings_it_is_given():
    """``procedural`` reaches the generator for training and for ``test_source: procedural`` (the maps of the
    shipped splits have 1 m shoulders: training on them too needs it); a bad field is named before any data."""
    from planners.datamodule import DrivingDataModule
    from surround_aug.io.procedural import generate_scene

    data = DrivingDataModule(
        num_scenes=3,
        procedural={"shoulder_width": 1.0, "duration_s": 17.5},
        test_source="procedural",
        test_num_scenes=2,
        val_fraction=0.0,
        test_fraction=0.0,
    )
    want = ProceduralConfig(duration_s=17.5, shoulder_width=1.0)
    scenes = [s for split in data.split_scenes().values() for s in split]
    assert sorted(s.scene_id for s in scenes) == sorted(generate_scene(0, i, want).scene_id for i in range(3))
    assert all("shoulder:1" in s.tags and s.tracks.num_steps == 176 for s in scenes)
    first = next(s for s in scenes if s.scene_id.endswith("-i0"))
    np.testing.assert_array_equal(first.tracks.position, generate_scene(0, 0, want).tracks.position)
    assert all("shoulder:1" in s.tags for s in data.test_scenes())
    plain = DrivingDataModule(num_scenes=2, val_fraction=0.0, test_fraction=0.0)
    assert "shoulder:1" not in plain.split_scenes()["train"][0].tags
    with pytest.raises(ValueError, match=r"data.procedural: unknown ProceduralConfig field\(s\) \['shoulders'\]"):
        DrivingDataModule(procedural={"shoulders": 1.0})
    with pytest.raises(ValueError, match="data.procedural: shoulder_width"):
        DrivingDataModule(procedural={"shoulder_width": -2.0})
