"""One experiment cell as its own process: fit the planner, then the closed-loop test loop.

``python -m planners.experiments.cell CELL_JSON CELL_DIR`` reads the cell's settings,
routes each key to the DataModule, the LightningModule or the Trainer by their typed
signatures (an unknown key is an error, never ignored), fits with the best-validation
checkpoint, runs ``trainer.test`` (the batched closed-loop simulator) from it, and writes
``result.json`` last, so a cell without it is unfinished and runs again on resume. An interrupted fit resumes from
its ``checkpoints/last.ckpt`` (written every epoch) and ends with the weights of a fit that ran through: the
checkpoint carries torch's random state and the training shuffle is seeded by (seed, epoch) (``planners.resume``); the
result's ``timing.resumed_at_epochs`` lists the epochs it resumed at, and ``fit_s`` counts the training it kept.

A cell that drives with PLUTO's post-processing also drives the same checkpoint with pure learning (the argmax
candidate): ``closed_loop_pure_learning`` in ``result.json``, its per-scenario scores in
``scenarios_pure_learning.csv``. Both inferences come from one training run, so their difference is paired by
seed and scenario. ``python -m planners.experiments.cell --pure-learning CELL_DIR`` adds them to a finished cell
that predates this (the code that ran it is recorded in that record's ``code``).
"""

from __future__ import annotations

import inspect
import json
import os
import platform
import shutil
import sys
import time
from pathlib import Path
from typing import Any

import yaml

from planners.experiments.validation import best_validation
from planners.resume import FitClock, RandomStateCheckpoint
from surround_aug.atomic import write_bytes_atomic

#: Cell keys that are not constructor arguments.
META_KEYS = {"variant"}
#: Cell keys renamed on the way to the DataModule (the paper's "scenarios" are scenes here).
RENAMED = {"size": "num_scenes"}
#: Trainer arguments a cell may set.
#: The Trainer settings every cell uses beside its own (``run_cell``; written into its ``config.yaml``).
CELL_TRAINER = {"gradient_clip_val": 5.0, "enable_progress_bar": False, "enable_model_summary": False}
TRAINER_KEYS = {"max_epochs", "limit_train_batches", "limit_val_batches", "accelerator", "precision", "devices"}


def route_params(params: dict[str, Any]) -> tuple[dict[str, Any], dict[str, Any], dict[str, Any]]:
    """Split a cell's flat settings into (DataModule, PlutoModule, Trainer) keyword arguments."""
    from planners.datamodule import DrivingDataModule
    from planners.pluto.module import PlutoModule

    data_keys = set(inspect.signature(DrivingDataModule.__init__).parameters) - {"self"}
    model_keys = set(inspect.signature(PlutoModule.__init__).parameters) - {"self", "net"}
    data, model, trainer = {}, {}, {}
    for key, value in params.items():
        if key in META_KEYS:
            continue
        key = RENAMED.get(key, key)
        placed = False
        if key in data_keys:
            data[key], placed = value, True
        if key in model_keys:
            model[key], placed = value, True
        if key in TRAINER_KEYS:
            trainer[key], placed = value, True
        if not placed:
            raise ValueError(f"cell setting '{key}' is not an argument of the DataModule, the model or the Trainer")
    # The window and the reference-line length are shared by data and model (as the CLI links them).
    for key, target in (("history_steps", "history_steps"), ("future_steps", "future_steps")):
        if key in data:
            model.setdefault(target, data[key])
    if "ref_line_length" in data:
        model.setdefault("ref_length", data["ref_line_length"])
    return data, model, trainer


#: Model arguments the CLI links from the trainer or the data (planners.cli.PlutoCLI), so a config leaves them out.
LINKED_MODEL_KEYS = ("max_epochs", "future_steps", "history_steps", "ref_length")


def cell_config(params: dict[str, Any]) -> dict[str, Any]:
    """The complete LightningCLI config of a cell: ``surround-aug fit --config config.yaml`` trains what
    :func:`run_cell` trains (the same seed, data, model and trainer settings), and ``surround-aug test --config
    config.yaml --ckpt_path CKPT`` drives its checkpoint through the same closed loop."""
    data, model, trainer = route_params(params)
    return {
        "seed_everything": int(data.get("seed", 0)),
        "trainer": {**CELL_TRAINER, **{"accelerator": "auto", "devices": 1, **trainer}},
        "model": {k: v for k, v in model.items() if k not in LINKED_MODEL_KEYS},
        "data": data,
    }


def code_version() -> str:
    """The git commit of the code that ran (with ``+dirty`` for uncommitted changes), or ``unknown``."""
    import subprocess

    root = Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(
            ["git", "-C", str(root), "rev-parse", "--short", "HEAD"], capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            ["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
            capture_output=True,
            text=True,
            check=True,
        ).stdout.strip()
    except (OSError, subprocess.CalledProcessError):
        return "unknown"
    return commit + ("+dirty" if dirty else "")


def hardware() -> dict[str, Any]:
    import torch

    return {
        "machine": platform.machine(),
        "processor": platform.processor() or platform.machine(),
        "cpu_count": os.cpu_count(),
        "torch_threads": torch.get_num_threads(),
        "cuda": torch.cuda.get_device_name(0) if torch.cuda.is_available() else None,
        "python": platform.python_version(),
        "torch": torch.__version__,
    }


#: The checkpoint an interrupted cell resumes its fit from (Lightning's ``save_last``, written every epoch).
LAST_CHECKPOINT = Path("checkpoints") / "last.ckpt"


def resume_checkpoint(cell_dir: Path) -> Path | None:
    """``CELL_DIR/checkpoints/last.ckpt`` when an interrupted fit left one, else None."""
    path = Path(cell_dir) / LAST_CHECKPOINT
    return path if path.is_file() else None


def run_cell(cell: dict[str, Any], cell_dir: Path) -> dict[str, Any]:
    """Fit + closed-loop test of one cell; returns (and writes) its result."""
    import lightning as L
    import torch
    from lightning.pytorch.callbacks import ModelCheckpoint
    from lightning.pytorch.loggers import CSVLogger

    from planners.datamodule import DrivingDataModule
    from planners.pluto.module import PlutoModule

    code = code_version()  # at the start: a commit made while the cell runs is not the code that ran
    threads = int(os.environ.get("SURROUND_AUG_THREADS", "1"))
    torch.set_num_threads(threads)
    cell_dir = Path(cell_dir)
    params = cell["params"]
    data_kw, model_kw, trainer_kw = route_params(params)
    seed = int(data_kw.get("seed", 0))
    L.seed_everything(seed, workers=True)
    model_kw["closed_loop_out"] = str(cell_dir / "closed_loop")
    datamodule = DrivingDataModule(**data_kw)
    module = PlutoModule(**model_kw)
    checkpoint = ModelCheckpoint(dirpath=cell_dir / "checkpoints", monitor="val/loss", mode="min", save_last=True)
    clock = FitClock()
    config = cell_config(params)
    cell_dir.mkdir(parents=True, exist_ok=True)
    (cell_dir / "config.yaml").write_text(yaml.safe_dump(config, sort_keys=False))  # rerun with surround-aug fit
    trainer = L.Trainer(
        default_root_dir=cell_dir,
        logger=CSVLogger(cell_dir, name="logs"),
        callbacks=[checkpoint, RandomStateCheckpoint(), clock],
        **config["trainer"],
    )
    resume = resume_checkpoint(cell_dir)
    if resume is not None:
        print(f"resuming the fit from {resume}", flush=True)
    clock.start()
    trainer.fit(module, datamodule=datamodule, ckpt_path=str(resume) if resume is not None else None)
    fit_s = clock.fit_s
    best = checkpoint.best_model_path or checkpoint.last_model_path
    t1 = time.perf_counter()
    trainer.test(module, datamodule=datamodule, ckpt_path=best or None)
    test_s = time.perf_counter() - t1
    table = json.loads((cell_dir / "closed_loop" / "summary.json").read_text())
    shutil.copyfile(cell_dir / "closed_loop" / "scenarios.csv", cell_dir / "scenarios.csv")
    summary = {key.lower(): float(value) / 100.0 for key, value in table["table"].items()}
    pure = None
    if module.hparams.post_processing and best:
        pure = pure_learning_test(cell_dir, best, datamodule, code, trainer_kw)
    result = {
        "cell_id": cell["cell_id"],
        "variant": cell["variant"],
        "axes": cell["axes"],
        "params": params,
        "summary": summary,
        "closed_loop": table,
        "checkpoint": best,
        "data": datamodule.summary(),
        "open_loop": best_validation(cell_dir),
        "timing": {
            "fit_s": fit_s,
            "test_s": test_s,
            "total_s": fit_s + test_s,
            "resumed_at_epochs": clock.resumed_at_epochs,
        },
        "hardware": hardware(),
        "code": code,
    }
    if pure is not None:
        result["closed_loop_pure_learning"] = pure
    (cell_dir / "result.json").write_text(json.dumps(result, indent=1, default=str))
    return result


def pure_learning_test(
    cell_dir: Path, checkpoint: str, datamodule: Any, code: str, trainer_kw: dict[str, Any] | None = None
) -> dict[str, Any]:
    """The closed-loop test of ``checkpoint`` with pure-learning inference (``post_processing=False``), written to
    ``CELL_DIR/closed_loop_pure_learning/`` and ``CELL_DIR/scenarios_pure_learning.csv``; returns its summary
    (the closed-loop ``summary.json``) with ``summary`` (fractions, as a cell's), ``test_s`` and ``code``."""
    import lightning as L

    from planners.pluto.module import PlutoModule

    out = Path(cell_dir) / "closed_loop_pure_learning"
    module = PlutoModule.load_from_checkpoint(
        checkpoint, map_location="cpu", post_processing=False, closed_loop_out=str(out)
    )
    keep = {k: v for k, v in (trainer_kw or {}).items() if k in ("accelerator", "precision", "devices")}
    trainer = L.Trainer(
        default_root_dir=cell_dir,
        logger=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        **{"accelerator": "auto", "devices": 1, **keep},
    )
    start = time.perf_counter()
    trainer.test(module, datamodule=datamodule)
    table = json.loads((out / "summary.json").read_text())
    shutil.copyfile(out / "scenarios.csv", Path(cell_dir) / "scenarios_pure_learning.csv")
    table["summary"] = {key.lower(): float(value) / 100.0 for key, value in table["table"].items()}
    table["test_s"] = time.perf_counter() - start
    table["code"] = code
    return table


def add_pure_learning(cell_dir: Path) -> dict[str, Any]:
    """Add the pure-learning closed-loop test to a finished post-processing cell (``result.json`` rewritten
    atomically with ``closed_loop_pure_learning``); an error naming the file if the cell is unfinished, drove pure
    learning already, or lost its checkpoint."""
    import torch

    from planners.datamodule import DrivingDataModule

    cell_dir = Path(cell_dir)
    path = cell_dir / "result.json"
    if not path.is_file():
        raise FileNotFoundError(f"{path}: no result.json (the cell has not finished)")
    result = json.loads(path.read_text())
    if not result.get("params", {}).get("post_processing", True):
        raise ValueError(f"{path}: the cell already drives with pure learning (post_processing: false)")
    checkpoint = Path(str(result.get("checkpoint", "")))
    if not checkpoint.is_file():
        raise FileNotFoundError(f"{path}: its checkpoint {checkpoint} is not there")
    torch.set_num_threads(int(os.environ.get("SURROUND_AUG_THREADS", "1")))
    data_kw, _, trainer_kw = route_params(result["params"])
    datamodule = DrivingDataModule(**data_kw)
    result["closed_loop_pure_learning"] = pure_learning_test(
        cell_dir, str(checkpoint), datamodule, code_version(), trainer_kw
    )
    write_bytes_atomic(path, json.dumps(result, indent=1, default=str).encode("utf-8"))
    return result


def test_on_split(cell_dir: Path, split: Path) -> dict[str, Any]:
    """Drive a finished cell's checkpoint, with the inference it was tested with, over another split (a shipped
    one: its scenes generated from ``meta.generator``). Writes ``CELL_DIR/on_<split stem>/`` (``scenarios.csv``,
    ``summary.json``) and returns the summary; ``result.json`` is left as it is."""
    import lightning as L
    import torch

    from planners.datamodule import DrivingDataModule
    from planners.pluto.module import PlutoModule

    cell_dir, split = Path(cell_dir), Path(split)
    result = json.loads((cell_dir / "result.json").read_text())
    checkpoint = Path(str(result.get("checkpoint", "")))
    if not checkpoint.is_file():
        raise FileNotFoundError(f"{cell_dir / 'result.json'}: its checkpoint {checkpoint} is not there")
    torch.set_num_threads(int(os.environ.get("SURROUND_AUG_THREADS", "1")))
    params = {k: v for k, v in result["params"].items() if k not in ("test_paths", "test_split", "test_source")}
    data_kw, _, _ = route_params(params)
    datamodule = DrivingDataModule(**{**data_kw, "test_source": "split", "test_split": str(split)})
    out = cell_dir / f"on_{split.stem}"
    module = PlutoModule.load_from_checkpoint(checkpoint, map_location="cpu", closed_loop_out=str(out))
    trainer = L.Trainer(default_root_dir=cell_dir, logger=False, enable_progress_bar=False, enable_model_summary=False)
    start = time.perf_counter()
    trainer.test(module, datamodule=datamodule)
    summary = json.loads((out / "summary.json").read_text())
    summary["test_s"], summary["code"], summary["split"] = time.perf_counter() - start, code_version(), str(split)
    (out / "summary.json").write_text(json.dumps(summary, indent=2, default=str))
    return summary


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) >= 2 and argv[0] == "--pure-learning":
        for folder in argv[1:]:
            add_pure_learning(Path(folder))
        return 0
    if len(argv) >= 3 and argv[0] == "--on-split":
        for folder in argv[2:]:
            table = test_on_split(Path(folder), Path(argv[1]))["table"]
            print(f"{folder}: {argv[1]}: CLS-NR {table.get('Score', table)}")
        return 0
    if len(argv) != 2:
        print(
            "usage: python -m planners.experiments.cell CELL_JSON CELL_DIR\n"
            "       python -m planners.experiments.cell --pure-learning CELL_DIR [CELL_DIR ...]\n"
            "       python -m planners.experiments.cell --on-split SPLIT CELL_DIR [CELL_DIR ...]",
            file=sys.stderr,
        )
        return 2
    cell = json.loads(Path(argv[0]).read_text())
    run_cell(cell, Path(argv[1]))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
