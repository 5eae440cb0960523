"""The closed-loop test under real 2-process DDP (gloo, CPU) gives the answers of one process: the same per-scenario
CSV and CLS-NR, each scenario scored exactly once and the CSV written once, on an uneven split (5 scenarios on 2
ranks) and on fewer scenarios than ranks (1: an empty rank)."""

from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[2]
SPLIT = ROOT / "examples" / "splits" / "procedural_hard.yaml"


def _split(tmp_path: Path, n: int) -> Path:
    """``n`` scenarios of the shipped hard split, one from every 20th (types and scores vary), with its generator
    record."""
    doc = yaml.safe_load(SPLIT.read_text())
    doc["scenarios"] = doc["scenarios"][::20][:n]
    path = tmp_path / f"split{n}.yaml"
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def _test(tmp_path: Path, split: Path, devices: int) -> tuple[list[dict], Path]:
    out = tmp_path / f"run{devices}"
    argv = [
        sys.executable, "-m", "surround_aug.cli", "test",
        "--config", str(ROOT / "examples" / "configs" / "closed_loop_pdm.yaml"),
        "--data.test_source", "split", "--data.test_split", str(split), "--data.test_batch_size", "1",
        "--trainer.devices", str(devices), "--trainer.strategy", "ddp" if devices > 1 else "auto",
        "--trainer.logger.init_args.save_dir", str(out),
    ]  # fmt: skip
    env = {**os.environ, "PYTHONPATH": str(ROOT)}  # this checkout's code in every rank
    proc = subprocess.run(argv, capture_output=True, text=True, timeout=900, cwd=tmp_path, env=env)
    assert proc.returncode == 0, proc.stderr[-3000:]
    tables = list(out.rglob("scenarios.csv"))
    assert len(tables) == 1, tables  # written once, by rank 0
    with open(tables[0]) as fh:
        return list(csv.DictReader(fh)), tables[0]


@pytest.mark.e2e
@pytest.mark.parametrize("n", [5, 1], ids=["uneven_5_on_2_ranks", "empty_rank_1_on_2"])
def test_two_processes_score_every_scenario_once_as_one_process_does(tmp_path, n):
    split = _split(tmp_path, n)
    one, _ = _test(tmp_path, split, 1)
    two, _ = _test(tmp_path, split, 2)
    assert len(one) == n and [r["scenario_id"] for r in two] == [r["scenario_id"] for r in one]
    assert two == one  # every sub-score, exactly
    if n > 1:
        assert len({r["score"] for r in one}) > 1  # varied scores: a wrong pairing would show
