"""Every example script runs as it is, in its small mode (``--smoke``), from a fresh process."""

from __future__ import annotations

import math
import subprocess
import sys
from pathlib import Path

import pytest

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"
SCRIPTS = sorted(EXAMPLES.glob("*.py"))


def test_every_example_has_a_smoke_mode() -> None:
    assert SCRIPTS, f"no example scripts under {EXAMPLES}"
    for script in SCRIPTS:
        assert "--smoke" in script.read_text(), f"{script.name} has no --smoke mode for CI"


@pytest.mark.e2e
@pytest.mark.parametrize("script", SCRIPTS, ids=[s.stem for s in SCRIPTS])
def test_the_example_runs(script: Path, tmp_path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, str(script), "--smoke"], capture_output=True, text=True, timeout=600, cwd=tmp_path
    )
    assert proc.returncode == 0, proc.stderr[-3000:]
    if script.stem == "wrap_your_dataset":
        assert "surrounding vehicles), mean loss" in proc.stdout  # trained on drawn vehicles
    if script.stem == "train_from_pluto_cache":  # the drop-in item is PLUTO's dict, then the fit ran
        assert "PLUTO's feature dict (agent, angle, causal" in proc.stdout
        assert "ego row at the origin: True" in proc.stdout
        assert "trained 1 epoch(s)" in proc.stdout
    if script.stem == "train_side_by_side":  # a row per metric: baseline, augmented, both finite
        (row,) = [line.split() for line in proc.stdout.splitlines() if line.startswith("val/min_ade")]
        assert len(row) == 3 and all(math.isfinite(float(v)) for v in row[1:])
