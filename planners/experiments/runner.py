"""A resumable runner: each cell runs as its own process, finished cells are skipped.

Layout of an experiment folder::

    DIR/grid.yaml                 the grid that was run (copied)
    DIR/test_scenes/, DIR/hard_split.yaml   the held-out test set, built once (grid key ``test_set``)
    DIR/cells/<cell_id>/cell.json the cell's settings
    DIR/cells/<cell_id>/result.json   written last: summary metrics, timing, hardware
    DIR/cells/<cell_id>/scenarios.csv per-scenario closed-loop metrics
    DIR/cells/<cell_id>/log.txt   the cell process's output
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from planners.experiments.grid import Cell, Grid

RESULT_FILE = "result.json"
TEST_SCENES, HARD_SPLIT = "test_scenes", "hard_split.yaml"


def _cli_args(options: dict[str, Any]) -> list[str]:
    args: list[str] = []
    for key, value in options.items():
        flag = f"-{key}" if len(key) == 1 else f"--{key.replace('_', '-')}"
        args += [flag, str(value)]
    return args


def prepare_test_set(grid: Grid, out: Path) -> dict[str, Any]:
    """Build the grid's held-out test set once (scenes, then the hard split) and return the cell settings
    that point at it; ``{}`` when the grid has none. Finished steps are skipped on resume."""
    if not grid.test_set:
        return {}
    scenes, split = out / TEST_SCENES, out / HARD_SPLIT
    cli = [sys.executable, "-m", "surround_aug.cli"]
    done = out / f"{TEST_SCENES}.done"  # beside the folder: inside it, loaders would report a stray file
    if not done.is_file():
        gen = dict(grid.test_set.get("generate") or {})
        subprocess.run([*cli, "generate", "--out", str(scenes), *_cli_args(gen)], check=True)
        done.write_text("ok\n")
    settings: dict[str, Any] = {"test_source": "cache", "test_paths": [str(scenes)]}
    if "curate" in grid.test_set:
        if not split.is_file():
            cur = dict(grid.test_set["curate"] or {})
            tmp = split.with_suffix(".tmp.yaml")
            subprocess.run([*cli, "curate-hard", "--data", str(scenes), "--out", str(tmp), *_cli_args(cur)], check=True)
            tmp.replace(split)
        settings["test_split"] = str(split)
    return settings


def is_done(cell_dir: Path) -> bool:
    """A cell is finished when its result file exists and parses."""
    try:
        json.loads((cell_dir / RESULT_FILE).read_text())
    except (OSError, ValueError):
        return False
    return True


def default_command(cell_json: Path, cell_dir: Path) -> list[str]:
    return [sys.executable, "-m", "planners.experiments.cell", str(cell_json), str(cell_dir)]


def run_grid(
    grid: Grid,
    out: Path,
    *,
    jobs: int = 1,
    command=default_command,
    only: Sequence[str] | None = None,
) -> dict[str, str]:
    """Run the unfinished cells of ``grid`` under ``out`` with ``jobs`` processes at a time.

    ``command(cell_json, cell_dir) -> argv`` builds each cell's process. Returns
    ``{cell_id: "done" | "skipped" | "failed (rc N)"}``. Threads are split between jobs and their loader
    workers (``OMP_NUM_THREADS`` = cores // jobs // 2, at least 1) so parallel cells do not oversubscribe.
    """
    out = Path(out)
    (out / "cells").mkdir(parents=True, exist_ok=True)
    if grid.path and Path(grid.path).is_file():
        shutil.copyfile(grid.path, out / "grid.yaml")
    test_settings = prepare_test_set(grid, out)
    cells: list[Cell] = [c for c in grid.cells if only is None or c.cell_id in only]
    status: dict[str, str] = {}
    todo = []
    for cell in cells:
        cell_dir = out / "cells" / cell.cell_id
        if is_done(cell_dir):
            status[cell.cell_id] = "skipped"
        else:
            todo.append(cell)
    # One compute thread per cell: its DataLoader workers use the other cores, and more intra-op threads
    # oversubscribe small CPU models badly (measured: 2 threads on 2 cores ran an epoch ~10x slower).
    threads = max(1, (os.cpu_count() or 1) // max(1, jobs) // 2)
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "SURROUND_AUG_THREADS": str(threads)}
    running: list[tuple[Cell, subprocess.Popen, float, object]] = []
    bar = tqdm(total=len(todo), desc=f"{grid.name}: cells", unit="cell")
    pending = list(todo)
    while pending or running:
        while pending and len(running) < jobs:
            cell = pending.pop(0)
            cell_dir = out / "cells" / cell.cell_id
            cell_dir.mkdir(parents=True, exist_ok=True)
            cell_json = cell_dir / "cell.json"
            cell_json.write_text(
                Cell(cell.cell_id, cell.variant, cell.axes, {**cell.params, **test_settings}).to_json()
            )
            log = open(cell_dir / "log.txt", "w")  # noqa: SIM115 - closed when the process ends
            proc = subprocess.Popen(command(cell_json, cell_dir), stdout=log, stderr=subprocess.STDOUT, env=env)
            running.append((cell, proc, time.time(), log))
        time.sleep(0.2)
        for item in list(running):
            cell, proc, _, log = item
            rc = proc.poll()
            if rc is None:
                continue
            log.close()
            running.remove(item)
            ok = rc == 0 and is_done(out / "cells" / cell.cell_id)
            status[cell.cell_id] = "done" if ok else f"failed (rc {rc}; see {out / 'cells' / cell.cell_id / 'log.txt'})"
            bar.update(1)
            bar.set_postfix_str(f"last: {cell.cell_id} {'ok' if ok else 'FAILED'}")
    bar.close()
    return status
