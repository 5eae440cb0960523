"""The default callbacks run on a trainer without a logger (``--trainer.logger false``): the learning-rate monitor
skips instead of refusing to start, and logs the rate where a logger is there."""

from __future__ import annotations

import lightning as L
from lightning.pytorch.demos.boring_classes import BoringModel

from planners.cli import LearningRateLog


def test_the_learning_rate_log_skips_without_a_logger(tmp_path) -> None:
    trainer = L.Trainer(
        logger=False, callbacks=[LearningRateLog()], max_epochs=1, limit_train_batches=2, limit_val_batches=0,
        enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False, default_root_dir=tmp_path,
    )  # fmt: skip
    trainer.fit(BoringModel())
    assert trainer.current_epoch == 1


def test_the_learning_rate_log_logs_with_a_logger(tmp_path) -> None:
    monitor = LearningRateLog(logging_interval="epoch")
    trainer = L.Trainer(
        logger=L.pytorch.loggers.CSVLogger(tmp_path), callbacks=[monitor], max_epochs=1, limit_train_batches=2,
        limit_val_batches=0, enable_checkpointing=False, enable_progress_bar=False, enable_model_summary=False,
    )  # fmt: skip
    trainer.fit(BoringModel())
    assert monitor.lrs and all(len(v) == 1 for v in monitor.lrs.values())  # BoringModel's SGD rate, once
