"""The DataModule on nuPlan logs: a scenario filter, a split by log, nuPlan as the closed-loop test source, and
``surround-aug fit`` of the shipped nuPlan config on two fixture logs."""

from __future__ import annotations

import shutil
from pathlib import Path

import pytest
from fixtures import write_gpkg, write_log

from planners.datamodule import DrivingDataModule, scene_split

CONFIGS = Path(__file__).resolve().parents[2] / "examples" / "configs"
#: two log names whose hashes fall in different splits at val_fraction 0.5 (train, val)
LOGS = ["2021.06.07.12.54.00_veh-35_01843_02314", "2021.08.17.13.02.11_veh-40_00412_00987"]


@pytest.fixture(scope="module")
def two_logs(ngsim_scene, nuplan_fixture, tmp_path_factory) -> Path:
    """A nuPlan tree with two logs of the fixture's drive (other tokens), beside the fixture's maps."""
    scene, ego, route = ngsim_scene
    root = tmp_path_factory.mktemp("two_logs")
    shutil.copytree(nuplan_fixture.maps_root, root / "maps")
    lane_fid, roadblock = write_gpkg(root / "scratch.gpkg", scene)  # the fids the fixture's map holds
    mini = root / "nuplan-v1.1" / "splits" / "mini"
    mini.mkdir(parents=True)
    for i, log in enumerate(LOGS):
        write_log(mini / f"{log}.db", scene, ego, lane_fid, roadblock, route, token_seed=7 + i)
    (root / "scratch.gpkg").unlink()
    return mini


def _filter(tmp_path: Path, text: str) -> str:
    path = tmp_path / "filter.yaml"
    path.write_text(text)
    return str(path)


def test_a_scenario_filter_chooses_the_scenarios(two_logs, tmp_path) -> None:
    every = DrivingDataModule(source="nuplan", paths=[str(two_logs)], val_fraction=0.0, test_fraction=0.0)
    assert len(every.split_scenes()["train"]) == 4  # two tagged types per log
    only = _filter(tmp_path, "scenario_types: [stationary_in_traffic]\nlog_names: [" + LOGS[1] + "]\n")
    data = DrivingDataModule(
        source="nuplan", paths=[str(two_logs)], scenario_filter=only, val_fraction=0.0, test_fraction=0.0
    )
    (scene,) = data.split_scenes()["train"]
    assert scene.tags == ("stationary_in_traffic",) and Path(scene.source_file).stem == LOGS[1]


def test_the_split_is_by_log(two_logs) -> None:
    data = DrivingDataModule(source="nuplan", paths=[str(two_logs)], val_fraction=0.5, test_fraction=0.0)
    scenes = data._load_scenes()
    want = {Path(s.source_file).name: scene_split(Path(s.source_file).name, 0.5, 0.0) for s in scenes}
    got = {Path(s.source_file).name: split for split, part in data.split_scenes().items() for s in part}
    assert got == want  # both scenes of a log in the log's split
    assert sorted(want.values()) == ["train", "val"]  # these two log names hash to different splits


def test_nuplan_is_a_closed_loop_test_source(two_logs, tmp_path) -> None:
    only = _filter(tmp_path, "scenario_types: [starting_left_turn]\n")
    data = DrivingDataModule(test_source="nuplan", test_paths=[str(two_logs)], scenario_filter=only)
    scenarios = data.test_scenarios()
    assert len(scenarios) == 2  # one per log


def test_a_scenario_filter_without_nuplan_logs_is_refused(tmp_path) -> None:
    only = _filter(tmp_path, "scenario_types: [starting_left_turn]\n")
    with pytest.raises(ValueError, match="scenario_filter .* none of the 4 scenes of data.source procedural"):
        DrivingDataModule(num_scenes=4, scenario_filter=only)._load_scenes()  # generated scenes
    with pytest.raises(ValueError, match="scenario_filter .* none of the 0 scenes of data.paths"):
        DrivingDataModule(source="cache", paths=[str(tmp_path)], scenario_filter=only)._load_scenes()


@pytest.mark.e2e
def test_fit_with_the_shipped_nuplan_config(two_logs, tmp_path, monkeypatch) -> None:
    from planners.cli import lightning_main

    monkeypatch.chdir(tmp_path)
    only = _filter(tmp_path, "scenario_types: [starting_left_turn, stationary_in_traffic]\n")
    argv = [
        "fit", "--config", str(CONFIGS / "nuplan_per_scene.yaml"), "--data.paths", f"[{two_logs}]",
        "--data.scenario_filter", only, "--data.val_fraction", "0.5", "--data.test_fraction", "0.0",
        "--data.batch_size", "4", "--data.num_workers", "0", "--trainer.max_epochs", "1",
        "--trainer.limit_train_batches", "2", "--trainer.enable_progress_bar", "false",
    ]  # fmt: skip
    assert lightning_main(argv) == 0
    assert list((tmp_path / "runs").rglob("last.ckpt"))
