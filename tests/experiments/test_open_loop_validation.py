from pathlib import Path

import pytest

from planners.experiments.validation import best_validation

HEADER = "epoch,step,train/loss_step,val/loss,val/min_ade,val/min_fde,val/miss_rate,test/cls_nr\n"


def _write_log(cell_dir: Path, version: int, rows: list[str]) -> None:
    log = cell_dir / "logs" / f"version_{version}" / "metrics.csv"
    log.parent.mkdir(parents=True)
    log.write_text(HEADER + "".join(r + "\n" for r in rows))


def test_the_row_of_least_validation_loss_is_kept(tmp_path: Path):
    _write_log(
        tmp_path,
        0,
        [
            "0,10,5.0,,,,,",  # a train row: no validation columns
            "0,10,,4.0,1.5,3.0,0.5,",
            "1,20,,nan,0.1,0.1,0.1,",  # a non-finite validation row is skipped, not the best
            "2,30,,3.5,1.2,2.4,0.25,",
            "3,40,,3.9,1.0,2.0,0.2,",  # a lower ADE but a higher loss: not the checkpoint's epoch
            "3,40,,,,,,0.6",  # the test row
        ],
    )
    assert best_validation(tmp_path) == pytest.approx(
        {"epoch": 2.0, "val_loss": 3.5, "val_min_ade": 1.2, "val_min_fde": 2.4, "val_miss_rate": 0.25}
    )


def test_a_resumed_fit_reads_every_log_version_and_no_log_is_none(tmp_path: Path):
    assert best_validation(tmp_path) is None
    # A fit interrupted after epoch 1 and resumed at epoch 2 logs its epochs in two versions.
    _write_log(tmp_path, 0, ["0,10,,3.0,1.1,2.2,0.3,", "1,20,,2.0,0.9,1.8,0.1,"])
    _write_log(tmp_path, 1, ["2,30,,2.5,0.8,1.6,0.1,"])
    assert best_validation(tmp_path)["epoch"] == 1.0  # the least loss, in the first version
    _write_log(tmp_path, 10, ["3,40,,1.5,0.7,1.4,0.1,"])  # a later resume
    assert best_validation(tmp_path)["epoch"] == 3.0
    _write_log(tmp_path / "train_only", 0, ["0,10,5.0,,,,,"])
    assert best_validation(tmp_path / "train_only") is None
