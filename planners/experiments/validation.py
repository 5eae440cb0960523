"""Open-loop validation metrics of a cell at its best checkpoint (the epoch of least ``val/loss``)."""

from __future__ import annotations

import csv
import math
from pathlib import Path

#: metrics.csv column -> key in a cell's ``open_loop`` record (minADE / minFDE in m, miss rate in [0, 1]).
VALIDATION_COLUMNS = {
    "val/loss": "val_loss",
    "val/min_ade": "val_min_ade",
    "val/min_fde": "val_min_fde",
    "val/miss_rate": "val_miss_rate",
}
#: Columns kept when the log has them (cells trained before top-1 ADE / FDE were logged have not).
OPTIONAL_COLUMNS = {"val/top1_ade": "val_top1_ade", "val/top1_fde": "val_top1_fde"}


def best_validation(cell_dir: Path) -> dict[str, float] | None:
    """``{"epoch", "val_loss", "val_min_ade", "val_min_fde", "val_miss_rate"}`` (and ``val_top1_ade``,
    ``val_top1_fde`` where logged: the argmax candidate's errors) of the validation row with the
    least ``val/loss`` in ``cell_dir/logs/version_*/metrics.csv`` (the row the checkpoint callback kept); None
    when the cell has no such log or no finite validation row. Every version is read: a fit resumed after an
    interruption logs its epochs in a new version (the runner empties the folder of a cell that starts over)."""
    logs = sorted(Path(cell_dir).glob("logs/version_*/metrics.csv"), key=lambda p: int(p.parent.name[8:]))
    if not logs:
        return None
    best: dict[str, float] | None = None
    for row in (row for log in logs for row in _rows(log)):
        try:
            values = {key: float(row[col]) for col, key in VALIDATION_COLUMNS.items()}
        except (KeyError, ValueError):  # a train or test row: the val columns are empty
            continue
        if not all(math.isfinite(v) for v in values.values()):
            continue
        if best is None or values["val_loss"] < best["val_loss"]:
            extra = {key: float(row[col]) for col, key in OPTIONAL_COLUMNS.items() if row.get(col)}
            best = {"epoch": float(row["epoch"]), **values, **extra}
    return best


def _rows(log: Path) -> list[dict[str, str]]:
    with log.open() as fh:
        return list(csv.DictReader(fh))
