"""End to end through the CLI: a 2-epoch fit with and without augmentation, then validate from the checkpoint."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from planners.cli import lightning_main

CONFIGS = Path(__file__).resolve().parents[3] / "examples" / "configs"


def _tiny(data: list[str]) -> list[str]:
    return [
        *data,
        "--data.batch_size",
        "4",
        "--data.num_workers",
        "0",
        "--trainer.max_epochs",
        "2",
        "--trainer.limit_train_batches",
        "2",
        "--trainer.limit_val_batches",
        "1",
        "--trainer.enable_progress_bar",
        "false",
    ]


def _commonroad(shared_data: Path) -> list[str]:
    return [
        "--data.source",
        "commonroad",
        "--data.paths",
        f"[{shared_data / 'commonroad_ngsim' / 'us101'}]",
        "--data.stride",
        "20",
        "--data.val_fraction",
        "0.2",
        "--data.test_fraction",
        "0.2",
    ]


PROCEDURAL = ["--data.num_scenes", "12", "--data.val_fraction", "0.2", "--data.test_fraction", "0.2"]


def _fit_then_validate(config: str, data: list[str], root: Path) -> None:
    assert lightning_main(["fit", "--config", str(CONFIGS / config), *_tiny(data)]) == 0
    name = config.removesuffix(".yaml")
    run = root / "runs" / name / "version_0"
    checkpoint = run / "checkpoints" / "last.ckpt"
    assert checkpoint.is_file() and (run / "config.yaml").is_file()
    import torch

    saved = torch.load(checkpoint, map_location="cpu", weights_only=False)["hyper_parameters"]
    assert saved["max_epochs"] == 2  # the cosine schedule runs over trainer.max_epochs (linked), not its default
    rows = list(csv.DictReader(open(root / "runs" / "csv" / name / "version_0" / "metrics.csv")))
    assert {r["epoch"] for r in rows if r.get("val/loss")} == {"0", "1"}
    assert any(r.get("train/reg_loss_epoch") for r in rows)
    assert (
        lightning_main(["validate", "--config", str(CONFIGS / config), *_tiny(data), "--ckpt_path", str(checkpoint)])
        == 0
    )


@pytest.mark.e2e
@pytest.mark.parametrize("config", ["baseline.yaml", "per_scene_disp.yaml", "per_scene_disp_ttc_collision.yaml"])
def test_procedural_fit_then_validate_from_checkpoint(config: str, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    _fit_then_validate(config, PROCEDURAL, tmp_path)


@pytest.mark.e2e
@pytest.mark.data
def test_commonroad_fit_then_validate_from_checkpoint(shared_data: Path, tmp_path, monkeypatch) -> None:
    monkeypatch.chdir(tmp_path)
    _fit_then_validate("per_scene.yaml", _commonroad(shared_data), tmp_path)
