"""A resumable runner: each cell runs as its own process, finished cells are skipped.

Layout of an experiment folder::

    DIR/grid.yaml                 the grid that was run (copied)
    DIR/test_scenes/, DIR/hard_split.yaml   the held-out test set, built once (grid key ``test_set``)
    DIR/cells/<cell_id>/cell.json the cell's settings
    DIR/cells/<cell_id>/result.json   written last: summary metrics, timing, hardware
    DIR/cells/<cell_id>/scenarios.csv per-scenario closed-loop metrics
    DIR/cells/<cell_id>/log.txt   the cell process's output

An unfinished cell (no ``result.json``) whose ``cell.json`` holds the grid's settings and whose fit left a
``checkpoints/last.ckpt`` resumes that fit from it (the weights come out as a fit that ran through would give,
``planners.resume``), so a long cell can span sessions. Any other unfinished cell is rerun from an empty folder:
whatever an interrupted run left there is removed first. So is a finished cell whose ``cell.json`` holds other
training settings than the grid now gives that cell id (the grid changed): it is never reported as finished.

A cell that another experiment folder already ran with the same training settings and the same
test set (``reuse=``) is copied instead of rerun; its ``result.json`` names the source in
``reused_from`` and keeps the source's timing and code version.
"""

from __future__ import annotations

import hashlib
import json
import os
import shutil
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from tqdm import tqdm

from planners.experiments.cell import LAST_CHECKPOINT
from planners.experiments.grid import Cell, Grid

RESULT_FILE = "result.json"
TEST_SCENES, HARD_SPLIT = "test_scenes", "hard_split.yaml"


def _cli_args(options: dict[str, Any]) -> list[str]:
    args: list[str] = []
    for key, value in options.items():
        flag = f"-{key}" if len(key) == 1 else f"--{key.replace('_', '-')}"
        args += [flag, str(value)]
    return args


def _copy_test_set(grid: Grid, out: Path, sources: Sequence[Path]) -> None:
    """Copy a finished test set built from the same recipe (generation is seeded, curation deterministic)."""
    from planners.experiments.grid import load_grid

    for source in map(Path, sources):
        if not (source / f"{TEST_SCENES}.done").is_file() or not (source / "grid.yaml").is_file():
            continue
        if _has_split(grid.test_set) and not (source / HARD_SPLIT).is_file():
            continue
        if load_grid(source / "grid.yaml").test_set != grid.test_set:
            continue
        shutil.rmtree(out / TEST_SCENES, ignore_errors=True)
        shutil.copytree(source / TEST_SCENES, out / TEST_SCENES)
        if "curate" in grid.test_set:
            shutil.copyfile(source / HARD_SPLIT, out / HARD_SPLIT)
        (out / f"{TEST_SCENES}.done").write_text(f"copied from {source}\n")
        return


def _copy_archived_split(grid: Grid, out: Path, sources: Sequence[Path]) -> None:
    """Copy the curated split of an archive (a ``reuse`` folder with this recipe and a ``hard_split.yaml``, but no
    scenes, as ``docs/results/*`` keeps them): the scenes regenerate bit for bit from the seed, but curation
    depends on the code that scored it, so a split curated again may differ, and the archive's cells would not match
    (their test set's fingerprint holds the split)."""
    from planners.experiments.grid import load_grid

    for source in map(Path, sources):
        if not (source / HARD_SPLIT).is_file() or not (source / "grid.yaml").is_file():
            continue
        if load_grid(source / "grid.yaml").test_set == grid.test_set:
            shutil.copyfile(source / HARD_SPLIT, out / HARD_SPLIT)
            return


def _has_split(recipe: dict[str, Any] | None) -> bool:
    """Whether a test-set recipe ends in a split file (curated here, or shipped)."""
    return bool(recipe) and ("curate" in recipe or "split" in recipe)


def shipped_split(grid: Grid) -> Path:
    """The grid's shipped split file (``test_set.split``, relative to the grid file); an error naming both when it
    is not there."""
    raw = Path(str(grid.test_set["split"]))
    path = raw if raw.is_absolute() or grid.path is None else Path(grid.path).parent / raw
    if not path.is_file():
        raise FileNotFoundError(f"grid '{grid.path}': test_set.split {raw} is not there ({path})")
    return path


def prepare_test_set(grid: Grid, out: Path, reuse: Sequence[Path] = ()) -> dict[str, Any]:
    """Build the grid's held-out test set once (scenes, then the hard split) and return the cell settings
    that point at it; ``{}`` when the grid has none. Finished steps are skipped on resume; a finished
    test set in a ``reuse`` folder with the same recipe is copied instead of rebuilt."""
    if not grid.test_set:
        return {}
    scenes, split = out / TEST_SCENES, out / HARD_SPLIT
    cli = [sys.executable, "-m", "surround_aug.cli"]
    done = out / f"{TEST_SCENES}.done"  # beside the folder: inside it, loaders would report a stray file
    if not done.is_file():
        _copy_test_set(grid, out, reuse)
    if not done.is_file():
        if "generate" in grid.test_set:
            gen = dict(grid.test_set["generate"] or {})
            subprocess.run([*cli, "generate", "--out", str(scenes), *_cli_args(gen)], check=True)
        else:  # a shipped split alone: just its scenes, from the generator settings in its meta
            split_file = str(shipped_split(grid))
            subprocess.run([*cli, "generate", "--out", str(scenes), "--for-split", split_file], check=True)
        done.write_text("ok\n")
    settings: dict[str, Any] = {"test_source": "cache", "test_paths": [str(scenes)]}
    if "curate" in grid.test_set:
        if not split.is_file():
            _copy_archived_split(grid, out, reuse)
        if not split.is_file():
            cur = dict(grid.test_set["curate"] or {})
            tmp = split.with_suffix(".tmp.yaml")
            subprocess.run([*cli, "curate-hard", str(scenes), "--out", str(tmp), *_cli_args(cur)], check=True)
            tmp.replace(split)
        settings["test_split"] = str(split)
    elif "split" in grid.test_set:
        source = shipped_split(grid)
        if not split.is_file() or split.read_bytes() != source.read_bytes():
            shutil.copyfile(source, split)
        settings["test_split"] = str(split)
    return settings


def is_done(cell_dir: Path) -> bool:
    """A cell is finished when its result file exists and parses."""
    try:
        json.loads((cell_dir / RESULT_FILE).read_text())
    except (OSError, ValueError):
        return False
    return True


#: Cell settings that name where the test set lies, not what it holds; the test set's identity is
#: compared by content (:func:`test_set_fingerprint`) instead.
LOCATION_KEYS = {"variant", "test_paths", "test_split"}


#: A running cell's folder holds the PID of its process (the runner removes it when the process ends).
LOCK_FILE = "running.pid"


def live_owner(cell_dir: Path) -> int | None:
    """PID of the live cell process that holds ``cell_dir`` (its ``running.pid``), or None (no lock, or the process
    is gone: a stale lock from a runner that was killed)."""
    try:
        pid = int((Path(cell_dir) / LOCK_FILE).read_text().split()[0])
        os.kill(pid, 0)
    except (OSError, ValueError, IndexError):
        return None
    try:  # a reused PID of an unrelated process is not an owner
        cmdline = Path(f"/proc/{pid}/cmdline").read_bytes()
    except OSError:
        return pid
    return pid if b"planners.experiments.cell" in cmdline or b"cell.json" in cmdline else None


def release(cell_dir: Path) -> None:
    """Remove a cell's lock."""
    (Path(cell_dir) / LOCK_FILE).unlink(missing_ok=True)


def _stop_group(proc: subprocess.Popen, grace_s: float = 10.0) -> None:
    """SIGTERM a cell's process group (the cell and its DataLoader workers), SIGKILL after ``grace_s``."""
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=grace_s)
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        proc.wait()
    except ProcessLookupError:
        pass


def test_set_fingerprint(recipe: dict[str, Any] | None, folder: Path) -> str:
    """sha256 of a test-set recipe (grid key ``test_set``) and, when it curates or ships a split, the
    ``hard_split.yaml`` in ``folder``; ``""`` for a grid without a generated test set."""
    if not recipe:
        return ""
    split = Path(folder) / HARD_SPLIT
    curated = split.read_bytes() if _has_split(recipe) and split.is_file() else b""
    return hashlib.sha256(json.dumps(recipe, sort_keys=True).encode() + b"\0" + curated).hexdigest()


def folder_test_set_fingerprint(folder: Path) -> str | None:
    """:func:`test_set_fingerprint` of a finished experiment folder (from its copied ``grid.yaml``);
    None when the folder has no ``grid.yaml``."""
    from planners.experiments.grid import load_grid

    grid_file = Path(folder) / "grid.yaml"
    if not grid_file.is_file():
        return None
    return test_set_fingerprint(load_grid(grid_file).test_set, folder)


def training_settings(params: dict[str, Any]) -> str:
    """A cell's settings without its name and test-set location, as canonical JSON."""
    return json.dumps({k: v for k, v in params.items() if k not in LOCATION_KEYS}, sort_keys=True)


def reusable_cells(sources: Sequence[Path], test_fingerprint: str) -> dict[str, Path]:
    """Every finished cell under ``sources`` whose folder has this test set, keyed by its training
    settings (:func:`training_settings`); the first source (and cell id) wins a tie. Read once per run."""
    found: dict[str, Path] = {}
    for source in sources:
        if folder_test_set_fingerprint(source) != test_fingerprint:
            continue
        for cell_json in sorted(Path(source).glob("cells/*/cell.json")):
            if not is_done(cell_json.parent):
                continue
            try:
                settings = training_settings(json.loads(cell_json.read_text())["params"])
            except (ValueError, KeyError, TypeError) as err:
                raise ValueError(
                    f"{cell_json}: not a cell file with 'params' ({err}); cannot compare it for --reuse"
                ) from err
            found.setdefault(settings, cell_json.parent)
    return found


def copy_reused(source: Path, cell: Cell, cell_dir: Path) -> None:
    """Copy a finished cell's results into ``cell_dir`` under this grid's cell id, variant name and
    settings (the same training settings; this folder's test-set location)."""
    cell_dir.mkdir(parents=True, exist_ok=True)
    for table in sorted(source.glob("scenarios*.csv")):  # scenarios.csv, scenarios_pure_learning.csv
        shutil.copyfile(table, cell_dir / table.name)
    result = json.loads((source / RESULT_FILE).read_text())
    origin = result.get("reused_from", str(source))  # a copy of a copy names the cell that ran
    (cell_dir / "cell.json").write_text(json.dumps({**json.loads(cell.to_json()), "reused_from": origin}, indent=1))
    result.update(cell_id=cell.cell_id, variant=cell.variant, params=cell.params, reused_from=origin)
    (cell_dir / RESULT_FILE).write_text(json.dumps(result, indent=1))  # last: marks the cell finished


def _stored_settings(cell_dir: Path) -> str | None:
    """:func:`training_settings` of the ``cell.json`` in ``cell_dir``; None when it is missing or unreadable."""
    try:
        return training_settings(json.loads((Path(cell_dir) / "cell.json").read_text())["params"])
    except (OSError, ValueError, KeyError, TypeError):
        return None


def has_other_settings(cell_dir: Path, cell: Cell) -> bool:
    """Whether a finished cell in ``cell_dir`` ran with other training settings than ``cell`` (its ``cell.json``
    differs: the grid changed under the same cell id), so it must run again; a cell without ``cell.json`` counts
    as matching."""
    stored = _stored_settings(cell_dir)
    return stored is not None and stored != training_settings(cell.params)


def has_same_settings(cell_dir: Path, cell: Cell) -> bool:
    """Whether ``cell_dir`` holds a ``cell.json`` with the training settings of ``cell`` (an unreadable or missing
    one does not: an interrupted fit resumes only under the settings it started with)."""
    return _stored_settings(cell_dir) == training_settings(cell.params)


def default_command(cell_json: Path, cell_dir: Path) -> list[str]:
    return [sys.executable, "-m", "planners.experiments.cell", str(cell_json), str(cell_dir)]


def run_grid(
    grid: Grid,
    out: Path,
    *,
    jobs: int = 1,
    command=default_command,
    only: Sequence[str] | None = None,
    reuse: Sequence[Path] = (),
) -> dict[str, str]:
    """Run the unfinished cells of ``grid`` under ``out`` with ``jobs`` processes at a time.

    ``command(cell_json, cell_dir) -> argv`` builds each cell's process. Returns
    ``{cell_id: "done" | "skipped" | "reused" | "failed (rc N)"}``; ``reuse`` lists experiment folders
    whose finished, identical cells (same training settings, same test set) are copied, not rerun.
    Threads are split between jobs and their loader workers (``OMP_NUM_THREADS`` = cores // jobs // 2,
    at least 1) so parallel cells do not oversubscribe.
    """
    out = Path(out)
    (out / "cells").mkdir(parents=True, exist_ok=True)
    if grid.path and Path(grid.path).is_file():
        shutil.copyfile(grid.path, out / "grid.yaml")
    test_settings = prepare_test_set(grid, out, reuse)
    # Each cell with this folder's test-set settings, as its cell.json records it.
    cells = [
        Cell(c.cell_id, c.variant, c.axes, {**c.params, **test_settings})
        for c in grid.cells
        if only is None or c.cell_id in only
    ]
    catalogue = reusable_cells(reuse, test_set_fingerprint(grid.test_set, out)) if reuse else {}
    status: dict[str, str] = {}
    todo = []
    for cell in cells:
        cell_dir = out / "cells" / cell.cell_id
        if is_done(cell_dir) and not has_other_settings(cell_dir, cell):
            status[cell.cell_id] = "skipped"
        elif (source := catalogue.get(training_settings(cell.params))) is not None:
            copy_reused(source, cell, cell_dir)
            status[cell.cell_id] = "reused"
        else:
            todo.append(cell)
    # One compute thread per cell: its DataLoader workers use the other cores, and more intra-op threads
    # oversubscribe small CPU models badly (measured: 2 threads on 2 cores ran an epoch ~10x slower).
    threads = max(1, (os.cpu_count() or 1) // max(1, jobs) // 2)
    env = {**os.environ, "OMP_NUM_THREADS": str(threads), "SURROUND_AUG_THREADS": str(threads)}
    running: list[tuple[Cell, subprocess.Popen, float, object]] = []
    bar = tqdm(total=len(todo), desc=f"{grid.name}: cells", unit="cell")
    pending = list(todo)

    def stop(signum, frame):  # SIGTERM / SIGINT: end the cells (each its own process group) and leave them unfinished
        for cell, proc, _, log in running:
            _stop_group(proc)
            log.close()
            release(out / "cells" / cell.cell_id)
            status[cell.cell_id] = "interrupted"
        running.clear()
        raise KeyboardInterrupt if signum == signal.SIGINT else SystemExit(128 + signum)

    main_thread = threading.current_thread() is threading.main_thread()  # signal handlers live on the main thread
    previous = {sig: signal.signal(sig, stop) for sig in (signal.SIGTERM, signal.SIGINT)} if main_thread else {}
    try:
        while pending or running:
            while pending and len(running) < jobs:
                cell = pending.pop(0)
                cell_dir = out / "cells" / cell.cell_id
                owner = live_owner(cell_dir)
                if owner is not None:  # another runner's cell is writing here: never delete it
                    status[cell.cell_id] = f"busy (pid {owner} is running it)"
                    bar.update(1)
                    continue
                # An unfinished cell with the same settings and an end-of-epoch checkpoint resumes its fit from it
                # (planners.experiments.cell). Any other unfinished cell starts from scratch: checkpoints and logs
                # of other settings would otherwise sit beside this run's.
                resumable = (cell_dir / LAST_CHECKPOINT).is_file() and has_same_settings(cell_dir, cell)
                if not resumable:
                    shutil.rmtree(cell_dir, ignore_errors=True)
                cell_dir.mkdir(parents=True, exist_ok=True)
                cell_json = cell_dir / "cell.json"
                cell_json.write_text(cell.to_json())
                log = open(cell_dir / "log.txt", "a" if resumable else "w")  # noqa: SIM115 - closed when it ends
                proc = subprocess.Popen(
                    command(cell_json, cell_dir), stdout=log, stderr=subprocess.STDOUT, env=env, start_new_session=True
                )
                (cell_dir / LOCK_FILE).write_text(f"{proc.pid}\n")
                running.append((cell, proc, time.time(), log))
            time.sleep(0.2)
            for item in list(running):
                cell, proc, _, log = item
                rc = proc.poll()
                if rc is None:
                    continue
                log.close()
                running.remove(item)
                release(out / "cells" / cell.cell_id)
                ok = rc == 0 and is_done(out / "cells" / cell.cell_id)
                where = out / "cells" / cell.cell_id / "log.txt"
                status[cell.cell_id] = "done" if ok else f"failed (rc {rc}; see {where})"
                bar.update(1)
                bar.set_postfix_str(f"last: {cell.cell_id} {'ok' if ok else 'FAILED'}")
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    bar.close()
    return status
