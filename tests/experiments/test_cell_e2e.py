"""End to end: one real experiment cell (fit, closed-loop test with post-processing, then the same checkpoint with
pure learning), and the pure-learning test added to a finished cell afterwards."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from planners.experiments.cell import add_pure_learning, run_cell

PARAMS = {
    "source": "procedural",
    "size": 10,
    "seed": 0,
    "stride": 60,
    "val_fraction": 0.2,
    "test_fraction": 0.2,
    "batch_size": 4,
    "num_workers": 0,
    "max_epochs": 1,
    "warmup_epochs": 1,
    "limit_train_batches": 2,
    "limit_val_batches": 1,
    "accelerator": "cpu",
    "closed_loop_horizon_s": 1.0,
    "test_batch_size": 4,
    "cost_map_size": 0,
    "collision_weight": 0.0,
    "post_processing": True,
}


def _scores(path: Path) -> dict[str, float]:
    with path.open() as fh:
        return {row["scenario_id"]: float(row["score"]) for row in csv.DictReader(fh)}


@pytest.mark.e2e
def test_a_post_processing_cell_also_drives_its_checkpoint_with_pure_learning(tmp_path: Path) -> None:
    cell = {"cell_id": "baseline__size10__seed0", "variant": "baseline", "axes": {"size": 10, "seed": 0}}
    result = run_cell({**cell, "params": PARAMS}, tmp_path / "cell")
    pure = result["closed_loop_pure_learning"]
    assert result["closed_loop"]["inference"] == "post-processing" and pure["inference"] == "pure learning"
    post_scores = _scores(tmp_path / "cell" / "scenarios.csv")
    pure_scores = _scores(tmp_path / "cell" / "scenarios_pure_learning.csv")
    assert post_scores and pure_scores.keys() == post_scores.keys()  # the same scenarios, so the pairs line up
    assert pure["summary"]["score"] == pytest.approx(sum(pure_scores.values()) / len(pure_scores))
    assert json.loads((tmp_path / "cell" / "result.json").read_text())["closed_loop_pure_learning"] == pure

    # Added afterwards to a finished cell (one from before the second test): the same numbers from the checkpoint.
    stored = json.loads((tmp_path / "cell" / "result.json").read_text())
    del stored["closed_loop_pure_learning"]
    (tmp_path / "cell" / "result.json").write_text(json.dumps(stored))
    again = add_pure_learning(tmp_path / "cell")["closed_loop_pure_learning"]
    assert again["summary"] == pytest.approx(pure["summary"])
    assert _scores(tmp_path / "cell" / "scenarios_pure_learning.csv") == pytest.approx(pure_scores)


def test_adding_pure_learning_names_what_is_missing(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="no result.json"):
        add_pure_learning(tmp_path)
    (tmp_path / "result.json").write_text(json.dumps({"params": {"post_processing": False}}))
    with pytest.raises(ValueError, match="already drives with pure learning"):
        add_pure_learning(tmp_path)
    (tmp_path / "result.json").write_text(json.dumps({"params": {}, "checkpoint": str(tmp_path / "gone.ckpt")}))
    with pytest.raises(FileNotFoundError, match="gone.ckpt is not there"):
        add_pure_learning(tmp_path)


@pytest.mark.e2e
def test_a_cell_is_reproduced_by_surround_aug_fit_and_test_from_its_own_config(tmp_path: Path, monkeypatch) -> None:
    from planners.cli import lightning_main

    params = {**PARAMS, "post_processing": False}
    cell = {"cell_id": "baseline__size10__seed0", "variant": "baseline", "axes": {"size": 10, "seed": 0}}
    result = run_cell({**cell, "params": params}, tmp_path / "cell")
    config = tmp_path / "cell" / "config.yaml"
    assert config.is_file()
    monkeypatch.chdir(tmp_path)
    out = tmp_path / "cli_closed_loop"
    assert lightning_main(["fit", "--config", str(config), "--trainer.default_root_dir", str(tmp_path / "cli")]) == 0
    (checkpoint,) = sorted(tmp_path.glob("runs/**/checkpoints/last.ckpt"))
    import torch

    ours = torch.load(checkpoint, map_location="cpu", weights_only=False)["state_dict"]
    cells = torch.load(result["checkpoint"], map_location="cpu", weights_only=False)["state_dict"]
    assert ours.keys() == cells.keys() and all(torch.equal(ours[k], cells[k]) for k in ours)  # the same fit
    test = ["test", "--config", str(config), "--ckpt_path", str(checkpoint), "--model.closed_loop_out", str(out)]
    assert lightning_main(test) == 0
    again = json.loads((out / "summary.json").read_text())
    assert again["table"] == pytest.approx(result["closed_loop"]["table"])
    assert _scores(out / "scenarios.csv") == pytest.approx(_scores(tmp_path / "cell" / "scenarios.csv"))
