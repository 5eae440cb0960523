"""What an exact resume of ``trainer.fit(ckpt_path=...)`` needs beyond Lightning's checkpoint.

Lightning restores the weights, the optimiser, the schedulers and the epoch counter, but not the random state.
Two pieces make a fit resumed from an end-of-epoch checkpoint give the same weights as one that ran through:

- :class:`RandomStateCheckpoint` stores torch's global random state (CPU and CUDA) in the checkpoint and puts it
  back on resume: the model's own randomness (``nn.Dropout``) draws from it.
- The training order comes from ``planners.datamodule.EpochShuffle``, a permutation seeded by (seed, epoch), and
  the data's own draws (augmentation, contrastive positives and negatives) from generators seeded by
  (seed, epoch, index) (``surround_aug.rng.generator_for``): neither depends on the epochs before.

:class:`FitClock` carries the training time across resumes.
"""

from __future__ import annotations

import time
from typing import Any

import lightning as L
import torch


class RandomStateCheckpoint(L.Callback):
    """Save torch's global random state (CPU, and CUDA where used) in every checkpoint and restore it when a fit
    resumes from one. Only torch's: the project draws nothing from python's or numpy's global generators."""

    def state_dict(self) -> dict[str, Any]:
        """Tensors only, so the checkpoint still loads with ``torch.load(weights_only=True)``."""
        state: dict[str, Any] = {"torch": torch.get_rng_state()}
        if torch.cuda.is_available() and torch.cuda.is_initialized():
            state["torch_cuda"] = torch.cuda.get_rng_state_all()
        return state

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        if "torch" not in state_dict:
            raise KeyError("RandomStateCheckpoint state lacks 'torch': not a checkpoint this callback wrote")
        torch.set_rng_state(state_dict["torch"])
        if "torch_cuda" in state_dict and torch.cuda.is_available():
            torch.cuda.set_rng_state_all(state_dict["torch_cuda"])


class FitClock(L.Callback):
    """Wall-clock seconds of ``trainer.fit``, carried across resumes in the checkpoint.

    ``fit_s`` = the seconds stored in the checkpoint a fit resumed from (the training up to that checkpoint) + this
    run's. Time an interrupted run spent after its last checkpoint is not counted: that training was thrown away.
    ``resumed_at_epochs`` lists the epoch at which each resume started.
    """

    def __init__(self) -> None:
        self.carried_s = 0.0
        self.resumed_at_epochs: list[int] = []
        self._start: float | None = None
        self._restored = False

    @property
    def fit_s(self) -> float:
        return self.carried_s + (time.perf_counter() - self._start if self._start is not None else 0.0)

    def start(self) -> None:
        """Start the clock now (before ``trainer.fit``, so that the data set-up counts, as it did before resumes
        existed); otherwise it starts at ``on_fit_start``."""
        self._start = time.perf_counter()

    def on_fit_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if self._start is None:
            self._start = time.perf_counter()

    def on_train_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if self._restored:  # the epoch counter is restored by now
            self.resumed_at_epochs.append(int(trainer.current_epoch))
            self._restored = False

    def state_dict(self) -> dict[str, Any]:
        return {"fit_s": self.fit_s, "resumed_at_epochs": list(self.resumed_at_epochs)}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        self.carried_s = float(state_dict["fit_s"])
        self.resumed_at_epochs = list(state_dict["resumed_at_epochs"])
        self._restored = True
