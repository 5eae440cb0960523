"""The closed loop as the Lightning test loop: reference planners, batching invariance, tables, renders, CLI."""

from __future__ import annotations

import json

import lightning as L
import numpy as np
import pytest
import yaml

from planners.closed_loop.data import scenarios_from_scenes, scenarios_from_split
from planners.closed_loop.planners import ReferencePlannerModule
from planners.datamodule import DrivingDataModule
from planners.metrics.report import read_per_scenario_csv
from surround_aug.errors import DataFormatError
from surround_aug.io.procedural.generator import generate_scenes

FEATURES = dict(
    max_agents=16, max_polygons=32, points_per_polyline=11, ref_line_spacing=2.0, max_ref_points=60, max_ref_lines=4
)


def _datamodule(num_scenes: int, batch_size: int, seed: int = 1, **kw) -> DrivingDataModule:
    return DrivingDataModule(
        source="procedural",
        num_scenes=4,
        val_fraction=0.5,
        test_fraction=0.0,
        test_source="procedural",
        test_num_scenes=num_scenes,
        test_seed=seed,
        test_batch_size=batch_size,
        **FEATURES,
        **kw,
    )


def _test(module: L.LightningModule, dm: DrivingDataModule) -> dict:
    trainer = L.Trainer(
        accelerator="cpu",
        logger=False,
        enable_progress_bar=False,
        enable_checkpointing=False,
        enable_model_summary=False,
    )
    return trainer.test(module, datamodule=dm, verbose=False)[0]


def test_log_replay_scores_high_without_collisions(tmp_path, capsys):
    module = ReferencePlannerModule("log_replay", closed_loop_out=str(tmp_path))
    logged = _test(module, _datamodule(8, batch_size=3))
    said = capsys.readouterr().out
    assert f"wrote scenarios.csv, summary.json and summary.md (8 scenarios) to {tmp_path}" in said
    rows = read_per_scenario_csv(tmp_path / "scenarios.csv")
    assert len(rows) == 8 and len({r["scenario_id"] for r in rows}) == 8  # 8 scenarios, 3 + 3 + 2 batches
    assert logged["test/cls_nr"] >= 0.9
    assert all(r["no_ego_at_fault_collisions"] == 1.0 for r in rows)
    assert logged["test/cls_nr"] == pytest.approx(np.mean([r["score"] for r in rows]))
    report = json.loads((tmp_path / "summary.json").read_text())
    assert report["table"]["Score"] == pytest.approx(100 * logged["test/cls_nr"])
    assert report["aggregate"]["num_scenarios"] == 8 and report["planner"] == "log_replay"
    md = (tmp_path / "summary.md").read_text()
    assert "| Score | Collisions | TTC | Drivable | Comfort | Progress |" in md and "| log_replay |" in md


def test_constant_velocity_is_worse_than_log_replay_on_curved_routes(tmp_path):
    dm = _datamodule(8, batch_size=8)
    replay = _test(ReferencePlannerModule("log_replay", closed_loop_out=str(tmp_path / "a")), dm)
    straight = _test(ReferencePlannerModule("constant_velocity", closed_loop_out=str(tmp_path / "b")), dm)
    assert straight["test/cls_nr"] < replay["test/cls_nr"]


@pytest.mark.parametrize("planner", ["pdm_closed", "constant_velocity"])
def test_batch_gives_the_same_rows_as_one_at_a_time(tmp_path, planner):
    rows = {}
    for b in (3, 1):
        module = ReferencePlannerModule(planner, closed_loop_horizon_s=2.0, closed_loop_out=str(tmp_path / str(b)))
        _test(module, _datamodule(3, batch_size=b, seed=2))
        rows[b] = read_per_scenario_csv(tmp_path / str(b) / "scenarios.csv")
    assert [r["scenario_id"] for r in rows[3]] == [r["scenario_id"] for r in rows[1]]
    for batched, single in zip(rows[3], rows[1], strict=True):
        for key, value in batched.items():
            if key not in ("scenario_id", "scenario_type"):
                np.testing.assert_allclose(value, single[key], atol=1e-6, err_msg=f"{batched['scenario_id']} {key}")


def test_render_writes_the_k_worst(tmp_path, capsys):
    module = ReferencePlannerModule(
        "constant_velocity", closed_loop_horizon_s=4.0, render=2, closed_loop_out=str(tmp_path)
    )
    _test(module, _datamodule(3, batch_size=3))
    assert f"rendered the 2 lowest-scoring scenarios to {tmp_path / 'render'}" in capsys.readouterr().out
    rows = sorted(read_per_scenario_csv(tmp_path / "scenarios.csv"), key=lambda r: (r["score"], r["scenario_id"]))
    files = sorted(p.name for p in (tmp_path / "render").iterdir())
    assert len(files) == 2
    for i, (name, row) in enumerate(zip(files, rows[:2], strict=True)):
        assert name.startswith(f"{i:02d}_{row['scenario_id'].replace('@', '_')}") and name.endswith(".png")


def test_scenarios_from_split(tmp_path):
    scenes = list(generate_scenes(2, 5))
    a, b = scenes[0].scene_id, scenes[1].scene_id
    split = tmp_path / "split.yaml"
    split.write_text(
        yaml.safe_dump(
            {
                "scenarios": [
                    {"scene_id": a, "start_step": 20, "type": "following_lane_with_lead"},
                    {"scene_id": a, "start_step": 20, "type": "starting_straight"},
                    {"scene_id": b, "start_step": 30, "type": "stationary"},
                ],
                "meta": {"horizon_s": 6.0},
            }
        )
    )
    got = scenarios_from_split(split, scenes)
    assert [(s.scenario_id, s.scenario_type, s.expert_row) for s in got] == [
        (f"{a}@20", "following_lane_with_lead", scenes[0].expert_index),
        (f"{b}@30", "stationary", 0),
    ]
    assert got.skipped == {"split entries repeating a window under another type": 1}
    with pytest.raises(DataFormatError, match="split.yaml.*scenarios\\[0\\].scene_id"):
        scenarios_from_split(split, scenes[1:])


def test_scenes_that_cannot_start_are_counted():
    scenes = list(generate_scenes(2, 5))
    got = scenarios_from_scenes(scenes, start_step=scenes[0].num_steps - 1)
    assert len(got) == 0 and sum(got.skipped.values()) == 2


def test_cli_reference_planner_with_render(tmp_path):
    from surround_aug.cli import main

    out = tmp_path / "out"
    rc = main(
        [
            "test",
            "--config",
            "examples/configs/closed_loop_pdm.yaml",
            "--model",
            "LogReplayPlanner",
            "--render",
            "1",
            "--model.closed_loop_out",
            str(out),
            "--model.closed_loop_horizon_s",
            "3",
            "--data.test_num_scenes",
            "2",
            "--trainer.logger",
            "false",
            "--trainer.enable_progress_bar",
            "false",
            "--trainer.default_root_dir",
            str(tmp_path),
        ]
    )
    assert rc == 0
    assert {p.name for p in out.iterdir()} == {"scenarios.csv", "summary.json", "summary.md", "render"}
    assert len(list((out / "render").glob("*.png"))) == 1
    assert json.loads((out / "summary.json").read_text())["planner"] == "log_replay"
