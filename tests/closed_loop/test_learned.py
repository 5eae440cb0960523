"""The learned planner (PlutoModule) through the closed-loop test loop."""

from __future__ import annotations

import dataclasses
import json

import lightning as L
import numpy as np
import pytest
import torch
import yaml

from planners.metrics.report import read_per_scenario_csv
from planners.pluto.module import PlutoModule
from tests.closed_loop.test_loop import _datamodule, _test


def test_tester_adds_no_checkpoint_keys():
    keys = PlutoModule(preset="cpu").state_dict().keys()
    assert not [k for k in keys if k.startswith("closed_loop")]  # old checkpoints still load strictly


def test_learned_batch_gives_the_same_rows_as_one_at_a_time(tmp_path):
    torch.manual_seed(0)
    net = PlutoModule(preset="cpu").net
    rows = {}
    for b in (3, 1):
        module = PlutoModule(net=net, preset="cpu", closed_loop_horizon_s=2.0, closed_loop_out=str(tmp_path / str(b)))
        _test(module, _datamodule(3, batch_size=b, seed=2))
        rows[b] = read_per_scenario_csv(tmp_path / str(b) / "scenarios.csv")
    for batched, single in zip(rows[3], rows[1], strict=True):
        assert batched["scenario_id"] == single["scenario_id"]
        for key in ("ego_progress_along_expert_route", "drivable_area_compliance", "score"):
            np.testing.assert_allclose(batched[key], single[key], atol=1e-4, err_msg=f"{batched['scenario_id']} {key}")


@pytest.mark.parametrize("post_processing", [False, True])
def test_post_processing_flag_reaches_the_policy(tmp_path, post_processing):
    module = PlutoModule(
        preset="cpu", closed_loop_horizon_s=1.0, closed_loop_out=str(tmp_path), post_processing=post_processing
    )
    _test(module, _datamodule(2, batch_size=2))
    assert (module.closed_loop_policy.post_process is not None) == post_processing
    report = json.loads((tmp_path / "summary.json").read_text())
    assert report["planner"] == ("pluto_refine" if post_processing else "pluto")
    assert report["aggregate"]["num_scenarios"] == 2


def test_learned_needs_a_featurizer(tmp_path):
    module = PlutoModule(preset="cpu", closed_loop_horizon_s=1.0, closed_loop_out=str(tmp_path))
    loader = _datamodule(1, batch_size=1).test_dataloader()
    trainer = L.Trainer(accelerator="cpu", logger=False, enable_progress_bar=False, enable_checkpointing=False)
    with pytest.raises(ValueError, match="featurizer"):
        trainer.test(module, dataloaders=loader, verbose=False)


@pytest.mark.e2e
def test_fit_then_closed_loop_test_through_the_cli(tmp_path):
    from surround_aug.cli import main

    logs = tmp_path / "logs.yaml"
    logs.write_text(
        yaml.safe_dump(
            {
                "trainer": {
                    "logger": [
                        {
                            "class_path": "lightning.pytorch.loggers.CSVLogger",
                            "init_args": {"save_dir": str(tmp_path / "csv")},
                        }
                    ]
                }
            }
        )
    )
    common = [
        "--config",
        "examples/configs/baseline.yaml",
        "--config",
        str(logs),
        "--data.num_scenes",
        "8",
        "--data.num_workers",
        "0",
        "--trainer.enable_progress_bar",
        "false",
    ]
    root = tmp_path / "fit"
    assert (
        main(
            [
                "fit",
                *common,
                "--trainer.max_epochs",
                "1",
                "--trainer.limit_train_batches",
                "1",
                "--trainer.limit_val_batches",
                "1",
                "--trainer.default_root_dir",
                str(root),
            ]
        )
        == 0
    )
    ckpt = next(tmp_path.rglob("last.ckpt"))
    out = tmp_path / "test"
    assert (
        main(
            [
                "test",
                *common,
                "--ckpt_path",
                str(ckpt),
                "--render",
                "1",
                "--data.test_source",
                "procedural",
                "--data.test_num_scenes",
                "3",
                "--data.test_batch_size",
                "3",
                "--model.closed_loop_horizon_s",
                "2",
                "--model.closed_loop_out",
                str(out),
                "--trainer.default_root_dir",
                str(tmp_path / "test_root"),
            ]
        )
        == 0
    )
    rows = read_per_scenario_csv(out / "scenarios.csv")
    assert len(rows) == 3
    report = json.loads((out / "summary.json").read_text())
    # the default test planner is PLUTO's post-processing (the paper's inference), and the summary says so
    assert report["planner"] == "pluto_refine" and report["inference"] == "post-processing"
    assert report["aggregate"]["num_scenarios"] == 3
    assert report["aggregate"]["cls_nr"] == pytest.approx(np.mean([r["score"] for r in rows]))
    assert "| pluto_refine |" in (out / "summary.md").read_text()
    assert len(list((out / "render").glob("*.png"))) == 1


def test_the_planner_drives_without_the_training_only_cost_map():
    """The test featurizer drops the cost map (the network never reads it): the same closed-loop driving as with it."""
    from planners.closed_loop.loop import inference_featurizer, learned_policy
    from planners.datamodule import DrivingDataModule
    from planners.features.pluto import SkipInvalid
    from planners.sim import ClosedLoopScenario, rollout
    from planners.sim.synthetic import road_scene

    dm = DrivingDataModule(cost_map_size=40, max_agents=8, max_polygons=16, max_ref_points=40)
    full = dm.featurizer
    lean = inference_featurizer(full)
    assert full.config.cost_map_size == 40 and lean.config.cost_map_size == 0
    assert dataclasses.replace(lean.config, cost_map_size=40) == full.config  # nothing else changed
    other = object()
    assert inference_featurizer(other) is other
    assert inference_featurizer(lean) is lean
    torch.manual_seed(0)
    module = PlutoModule(preset="cpu", max_epochs=1).eval()
    rng = np.random.default_rng(3)
    scenarios = [ClosedLoopScenario.from_scene(road_scene(rng, scene_id=f"r{i}")) for i in range(2)]
    policy = learned_policy(module, dm, post_processing=True)
    assert policy.featurizer.featurizer.config.cost_map_size == 0
    with_map = learned_policy(module, dm, post_processing=True)
    with_map.featurizer = SkipInvalid(full)
    lean_run, full_run = (rollout(p, scenarios, horizon_s=1.0) for p in (policy, with_map))
    for a, b in zip(lean_run, full_run, strict=True):
        np.testing.assert_array_equal(a.ego_rear_axle, b.ego_rear_axle)
        np.testing.assert_array_equal(a.ego_velocity, b.ego_velocity)
