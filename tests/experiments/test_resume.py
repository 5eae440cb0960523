"""A fit interrupted after an epoch and resumed from its last checkpoint ends with the weights of a fit that ran
through (the cell's resume path: torch's random state in the checkpoint, a shuffle seeded per epoch)."""

from __future__ import annotations

import json
from pathlib import Path

import lightning as L
import pytest
import torch
from lightning.pytorch.callbacks import ModelCheckpoint

from planners.datamodule import DrivingDataModule, EpochShuffle
from planners.experiments.cell import resume_checkpoint, route_params
from planners.pluto.module import PlutoModule
from planners.resume import FitClock, RandomStateCheckpoint

PARAMS = {
    "source": "procedural",
    "size": 8,
    "seed": 3,
    "stride": 60,
    "val_fraction": 0.25,
    "batch_size": 2,
    "num_workers": 0,
    "max_epochs": 3,
    "warmup_epochs": 1,
    "limit_train_batches": 3,
    "limit_val_batches": 1,
    "accelerator": "cpu",
    "contrastive": True,
    "state_dropout": 0.75,
    "cost_map_size": 0,
    "collision_weight": 0.0,
}


class _Interrupt(Exception):
    pass


class _StopAfter(L.Callback):
    """Raise as epoch ``epoch + 1`` starts, after epoch ``epoch``'s checkpoint was written (the checkpoint callback
    runs last at an epoch's end)."""

    def __init__(self, epoch: int) -> None:
        self.epoch = epoch

    def on_train_epoch_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        if trainer.current_epoch == self.epoch + 1:
            raise _Interrupt


def _fit(folder: Path, stop_after: int | None = None) -> tuple[dict[str, torch.Tensor], FitClock]:
    data_kw, model_kw, trainer_kw = route_params(PARAMS)
    L.seed_everything(PARAMS["seed"], workers=True)
    datamodule, module = DrivingDataModule(**data_kw), PlutoModule(**model_kw)
    clock = FitClock()
    checkpoint = ModelCheckpoint(dirpath=folder / "checkpoints", monitor="val/loss", mode="min", save_last=True)
    callbacks = [checkpoint, RandomStateCheckpoint(), clock]
    if stop_after is not None:
        callbacks.append(_StopAfter(stop_after))
    trainer = L.Trainer(
        default_root_dir=folder,
        logger=False,
        callbacks=callbacks,
        gradient_clip_val=5.0,
        enable_progress_bar=False,
        enable_model_summary=False,
        devices=1,
        **trainer_kw,
    )
    resume = resume_checkpoint(folder)
    trainer.fit(module, datamodule=datamodule, ckpt_path=str(resume) if resume else None)
    return {k: v.detach().clone() for k, v in module.state_dict().items()}, clock


@pytest.mark.e2e
def test_a_resumed_fit_ends_with_the_weights_of_one_that_ran_through(tmp_path: Path) -> None:
    through, clock = _fit(tmp_path / "through")
    assert clock.resumed_at_epochs == []
    with pytest.raises(_Interrupt):
        _fit(tmp_path / "resumed", stop_after=0)
    assert resume_checkpoint(tmp_path / "resumed") is not None
    resumed, clock = _fit(tmp_path / "resumed")
    assert clock.resumed_at_epochs == [1]
    assert clock.fit_s > 0.0
    assert resumed.keys() == through.keys()
    different = [k for k in through if not torch.equal(through[k], resumed[k])]
    assert different == []


@pytest.mark.e2e
def test_without_the_random_state_the_resumed_fit_differs(tmp_path: Path) -> None:
    """The check above can fail: dropping the checkpoint's random state changes the resumed weights."""
    through, _ = _fit(tmp_path / "through")
    with pytest.raises(_Interrupt):
        _fit(tmp_path / "resumed", stop_after=0)
    checkpoint = resume_checkpoint(tmp_path / "resumed")
    state = torch.load(checkpoint, weights_only=False)
    key = next(k for k in state["callbacks"] if "RandomStateCheckpoint" in k)
    torch.manual_seed(12345)
    state["callbacks"][key]["torch"] = torch.get_rng_state()
    torch.save(state, checkpoint)
    resumed, _ = _fit(tmp_path / "resumed")
    assert any(not torch.equal(through[k], resumed[k]) for k in through)


def test_an_epochs_order_depends_on_the_seed_and_epoch_only() -> None:
    """Epoch 2's order is the same after iterating epochs 0 and 1 (wholly or in part) as from a fresh sampler."""
    data = list(range(23))
    through = EpochShuffle(data, seed=7)
    orders = []
    for epoch in range(3):
        through.set_epoch(epoch)
        orders.append(list(through))
    next(iter(through))  # a partly iterated epoch changes nothing
    fresh = EpochShuffle(data, seed=7)
    fresh.set_epoch(2)
    assert list(fresh) == orders[2]
    assert orders[0] != orders[1] != orders[2]
    assert all(sorted(order) == data for order in orders)  # a permutation: every item once per epoch
    other = EpochShuffle(data, seed=8)
    other.set_epoch(2)
    assert list(other) != orders[2]


def test_a_checkpoint_without_the_random_state_is_refused() -> None:
    with pytest.raises(KeyError, match="RandomStateCheckpoint state lacks 'torch'"):
        RandomStateCheckpoint().load_state_dict({"fit_s": 1.0})


def test_the_fit_clock_carries_the_checkpoint_time() -> None:
    clock = FitClock()
    clock.load_state_dict({"fit_s": 120.0, "resumed_at_epochs": [2]})
    assert clock.fit_s == pytest.approx(120.0)
    assert json.loads(json.dumps(clock.state_dict())) == {"fit_s": pytest.approx(120.0), "resumed_at_epochs": [2]}
