"""``surround-aug fit | validate | test --config FILE``: LightningCLI over PlutoModule and DrivingDataModule.

Defaults: gradient clipping 5.0, TensorBoard + CSV logs and checkpoints (best 3 on ``val/loss`` and the last)
under ``runs/<experiment>/version_<n>/``, a progress bar, ``seed_everything 0``. The data window and the
reference-line length are linked into the model (``data.future_steps -> model.future_steps``,
``data.history_steps -> model.history_steps``, ``data.ref_line_length -> model.ref_length``), so the label bin
width and the decoder horizon always match the features.
"""

from __future__ import annotations

from lightning.pytorch.callbacks import LearningRateMonitor, ModelCheckpoint
from lightning.pytorch.cli import LightningArgumentParser, LightningCLI

from planners.datamodule import DrivingDataModule
from planners.pluto.module import PlutoModule

TRAINER_DEFAULTS = {
    "gradient_clip_val": 5.0,
    "default_root_dir": "runs",
    "logger": [
        {"class_path": f"lightning.pytorch.loggers.{name}", "init_args": {"save_dir": save_dir, "name": "pluto"}}
        for name, save_dir in (("TensorBoardLogger", "runs"), ("CSVLogger", "runs/csv"))
    ],
}


def default_callbacks() -> list:
    """Checkpoints (best 3 on ``val/loss`` and the last) and the learning-rate monitor, added to every run."""
    return [
        ModelCheckpoint(monitor="val/loss", mode="min", save_top_k=3, save_last=True,
                        filename="epoch{epoch:02d}-step{step}", auto_insert_metric_name=False),
        LearningRateMonitor(logging_interval="epoch"),
    ]


class PlutoCLI(LightningCLI):
    """LightningCLI with the data -> model argument links."""

    def add_arguments_to_parser(self, parser: LightningArgumentParser) -> None:
        parser.link_arguments("data.future_steps", "model.future_steps")
        parser.link_arguments("data.history_steps", "model.history_steps")
        parser.link_arguments("data.ref_line_length", "model.ref_length")


def lightning_main(argv: list[str]) -> int:
    """Run ``fit`` / ``validate`` / ``test`` (``argv[0]``) with LightningCLI; returns the exit status."""
    PlutoCLI(
        PlutoModule,
        DrivingDataModule,
        args=argv,
        trainer_defaults={**TRAINER_DEFAULTS, "callbacks": default_callbacks()},
        seed_everything_default=0,
        save_config_kwargs={"overwrite": True},
        parser_kwargs={"prog": "surround-aug"},
    )
    return 0
