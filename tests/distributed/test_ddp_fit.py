"""``surround-aug fit`` under real 2-process DDP (gloo, CPU) with SurroundAugDataset: the two ranks together train on
exactly one process's draw of each epoch, the draw changes with the epoch, a resume from a checkpoint draws the
same, and the metrics logged at the end of validation are one process's validation of the same checkpoint."""

from __future__ import annotations

import csv
import json
import math
import os
import subprocess
import sys
from collections import Counter
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CONFIG = ROOT / "examples" / "configs" / "per_scene.yaml"
#: a tiny per-scene fit with CIL (the shipped config's data and model, fewer scenes and smaller batches): 41
#: training items (15 windows, up to 2 surrounding vehicles each; odd, so the training shards are padded) and 9
#: validation items
TINY = [
    "--data.num_scenes", "8", "--data.stride", "10", "--data.val_fraction", "0.4", "--data.test_fraction", "0.0",
    "--data.n_s", "2", "--data.batch_size", "4", "--data.num_workers", "0", "--trainer.enable_progress_bar", "false",
    "--trainer.callbacks+=draw_log.DrawLog",
]  # fmt: skip


def _run(cwd: Path, command: str, devices: int, *extra: str) -> Path:
    """One ``surround-aug`` run in ``cwd``; returns its CSV log folder."""
    cwd.mkdir(parents=True, exist_ok=True)
    argv = [
        sys.executable, "-m", "surround_aug.cli", command, "--config", str(CONFIG), *TINY,
        "--trainer.devices", str(devices), "--trainer.strategy", "ddp" if devices > 1 else "auto", *extra,
    ]  # fmt: skip
    # this checkout's code in every rank, and the DrawLog callback
    env = {**os.environ, "PYTHONPATH": os.pathsep.join([str(ROOT), str(Path(__file__).parent)])}
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=900, cwd=cwd, env=env)
    assert proc.returncode == 0, proc.stderr[-4000:]
    (log,) = sorted((cwd / "runs" / "csv" / "per_scene").glob("version_*"))[-1:]
    return log


def _draws(cwd: Path, rank: int) -> list[dict]:
    path = cwd / "draws" / f"rank{rank}.jsonl"
    return [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []


def _key(row: dict) -> tuple:
    return row["scene"], row["aug"], row["item"]


def _of_epoch(rows: list[dict], epoch: int) -> list[tuple]:
    return [_key(r) for r in rows if r["epoch"] == epoch]


def _val_metrics(log: Path) -> dict[str, float]:
    """The ``val/*`` values of the last row that has them in a CSV log."""
    rows = [r for r in csv.DictReader(open(log / "metrics.csv")) if r.get("val/loss")]
    return {k: float(v) for k, v in rows[-1].items() if k.startswith("val/") and v != ""}


@pytest.fixture(scope="module")
def runs(tmp_path_factory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("ddp_fit")
    out = {"one": root / "one", "two": root / "two", "resumed": root / "resumed", "validate": root / "validate"}
    _run(out["one"], "fit", 1, "--trainer.max_epochs", "2")
    log = _run(out["two"], "fit", 2, "--trainer.max_epochs", "2")
    checkpoints = log.parents[2] / "per_scene" / "version_0" / "checkpoints"
    (first,) = checkpoints.glob("epoch00-*.ckpt")
    _run(out["resumed"], "fit", 2, "--trainer.max_epochs", "2", "--ckpt_path", str(first))
    out["two_log"] = log
    out["validate_log"] = _run(out["validate"], "validate", 1, "--ckpt_path", str(checkpoints / "last.ckpt"))
    return out


@pytest.mark.e2e
def test_two_ranks_train_on_one_processs_draw_of_every_epoch(runs) -> None:
    one = _draws(runs["one"], 0)
    two = [_draws(runs["two"], 0), _draws(runs["two"], 1)]
    for epoch in (0, 1):
        single = Counter(_of_epoch(one, epoch))
        ranks = [Counter(_of_epoch(rows, epoch)) for rows in two]
        assert all(ranks) and set(ranks[0] | ranks[1]) == set(single)
        # DistributedSampler pads the training shards to equal length: the union holds the draw once plus the repeats
        padding = (ranks[0] + ranks[1]) - single
        n = sum(single.values())
        assert single - (ranks[0] + ranks[1]) == Counter() and sum(padding.values()) == 2 * math.ceil(n / 2) - n
        assert n % 2 == 1  # the padded case
    assert any(r["aug"] for r in one)  # surrounding vehicles are drawn
    assert set(_of_epoch(one, 0)) != set(_of_epoch(one, 1))  # and re-drawn each epoch


@pytest.mark.e2e
def test_a_resumed_two_process_fit_draws_what_the_uninterrupted_one_drew(runs) -> None:
    for rank in (0, 1):
        resumed = _draws(runs["resumed"], rank)
        assert {r["epoch"] for r in resumed} == {1}  # it started at epoch 1
        assert _of_epoch(resumed, 1) == _of_epoch(_draws(runs["two"], rank), 1)  # the same items in the same order


@pytest.mark.e2e
def test_validation_metrics_of_two_processes_are_one_processs_validation_of_the_checkpoint(runs) -> None:
    # the validation set makes 3 batches of 4 here (the last one short): rank 0 takes batches 0 and 2, rank 1 batch 1
    two, one = _val_metrics(runs["two_log"]), _val_metrics(runs["validate_log"])
    assert {"val/loss", "val/reg_loss", "val/min_ade", "val/top1_ade", "val/skipped"} <= set(two)
    assert set(two) == set(one)
    for name in two:
        assert two[name] == pytest.approx(one[name], rel=1e-5, abs=1e-7), name
