"""A resumable runner: each cell runs as its own process, finished cells are skipped.

Layout of an experiment folder::

    DIR/grid.yaml                 the grid that was run (copied)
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

from tqdm import tqdm

from planners.experiments.grid import Cell, Grid

RESULT_FILE = "result.json"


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
    ``{cell_id: "done" | "skipped" | "failed (rc N)"}``. Threads are split between jobs
    (``OMP_NUM_THREADS`` = cores // jobs) so parallel cells do not oversubscribe.
    """
    out = Path(out)
    (out / "cells").mkdir(parents=True, exist_ok=True)
    if grid.path and Path(grid.path).is_file():
        shutil.copyfile(grid.path, out / "grid.yaml")
    cells: list[Cell] = [c for c in grid.cells if only is None or c.cell_id in only]
    status: dict[str, str] = {}
    todo = []
    for cell in cells:
        cell_dir = out / "cells" / cell.cell_id
        if is_done(cell_dir):
            status[cell.cell_id] = "skipped"
        else:
            todo.append(cell)
    threads = max(1, (os.cpu_count() or 1) // max(1, jobs))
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
            cell_json.write_text(cell.to_json())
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
