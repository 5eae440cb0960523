"""PlutoModule: single-batch overfit, contrastive batches, plan(), checkpoint round trip."""

from __future__ import annotations

import dataclasses

import lightning as L
import pytest
import torch
from pluto_synthetic import QUIET, make_batch
from torch.utils.data import DataLoader

from planners.collate import ContrastiveBatch
from planners.pluto.model import PlutoConfig, PlutoNet
from planners.pluto.module import PlutoModule


def _loader(item, n: int) -> DataLoader:
    return DataLoader([item] * n, batch_size=None, collate_fn=lambda x: x)


def _total_loss(module: PlutoModule, batch) -> float:
    module.eval()
    with torch.no_grad():
        losses = module._supervised_losses(batch, module.net(batch))
    module.train()
    return float(sum(losses.values()))


def test_single_batch_overfits() -> None:
    torch.manual_seed(0)
    config = PlutoConfig(
        dim=32,
        num_heads=2,
        encoder_depth=1,
        decoder_depth=1,
        history_depth=1,
        num_modes=3,
        num_freq=8,
        dropout=0.0,
        drop_path=0.0,
        state_dropout=0.0,
        future_steps=20,
    )
    batch = make_batch(b=4, n=3, m=4, s=1, r=2, f=20, seed=4)
    module = PlutoModule(
        net=PlutoNet(config), lr=3e-3, warmup_epochs=0, max_epochs=1, weight_decay=0.0, collision_weight=0.0
    )
    before = _total_loss(module, batch)
    L.Trainer(max_steps=300, **QUIET).fit(module, _loader(batch, 300))
    after = _total_loss(module, batch)
    assert after < before / 10, (before, after)


@pytest.mark.parametrize("precision", ["32-true", "bf16-mixed"])
def test_the_optimizer_is_fused_except_under_mixed_precision_and_gradients_clip(precision) -> None:
    """A fused AdamW where Lightning allows one: under its mixed-precision plugin, which refuses to clip a fused
    optimizer's gradients, the step runs un-fused and clips (``gradient_clip_val`` as the training configs)."""
    torch.manual_seed(0)
    batch = make_batch(b=2, n=2, m=3, s=1, r=2, f=20, seed=4)
    module = PlutoModule(preset="cpu", future_steps=20, warmup_epochs=0, max_epochs=1, collision_weight=0.0)
    trainer = L.Trainer(max_steps=2, precision=precision, gradient_clip_val=5.0, **QUIET)
    trainer.fit(module, _loader(batch, 2))
    assert trainer.optimizers[0].defaults["fused"] is (True if precision == "32-true" else None)
    assert trainer.global_step == 2


def test_plan_picks_the_best_scored_candidate() -> None:
    torch.manual_seed(0)
    module = PlutoModule(preset="cpu", future_steps=30).eval()
    batch = make_batch(b=3, r=3, f=30, seed=5)
    plan = module.plan(batch)
    trajectory, candidates, scores = plan.trajectory, plan.candidates, plan.scores
    assert trajectory.shape == (3, 30, 3) and candidates.shape == (3, 3, 6, 30, 3) and scores.shape == (3, 3, 6)
    for i in range(3):
        r, k = divmod(int(scores[i].argmax()), scores.shape[2])
        torch.testing.assert_close(trajectory[i], candidates[i, r, k])
    assert (candidates[..., 2].abs() <= torch.pi + 1e-6).all()
    # the agent forecasts: now (step 0) = the encoded agents' current poses, then the prediction head's, ego frame
    n = batch.agent_position.shape[1]
    assert plan.agent_poses.shape == (3, n, 31, 3) and plan.agent_size.shape == (3, n, 2)
    torch.testing.assert_close(plan.agent_poses[:, :, 0, :2], batch.agent_position)
    torch.testing.assert_close(plan.agent_size, batch.agent_shape.flip(-1))  # (length, width)
    out = module.net(batch)
    torch.testing.assert_close(
        plan.agent_poses[:, :, 1:, :2], out.prediction[..., :2] + batch.agent_position[:, :, None]
    )
    assert torch.equal(plan.agent_valid, batch.agent_mask & batch.agent_valid)


def test_contrastive_batch_trains_and_logs_every_term() -> None:
    torch.manual_seed(0)
    anchor = make_batch(b=3, f=30, seed=6)
    positive = dataclasses.replace(anchor, ego_state=anchor.ego_state + 0.1)
    negative = dataclasses.replace(anchor, agent_mask=torch.zeros_like(anchor.agent_mask))
    batch = ContrastiveBatch(anchor, positive, negative, torch.tensor([True, False, True]))
    module = PlutoModule(preset="cpu", future_steps=30, collision_weight=0.0)
    trainer = L.Trainer(max_steps=2, **QUIET)
    trainer.fit(module, _loader(batch, 2))
    metrics = trainer.callback_metrics
    for name in ("reg", "cls", "prediction", "contrastive"):
        assert torch.isfinite(metrics[f"train/{name}_loss"]), name
    assert metrics["train/contrastive_loss"] > 0


def test_zero_weight_switches_a_term_off() -> None:
    torch.manual_seed(0)
    batch = make_batch(b=2, f=30, seed=7)
    module = PlutoModule(preset="cpu", future_steps=30, prediction_weight=0.0, cls_weight=0.0, collision_weight=0.0)
    trainer = L.Trainer(max_steps=1, **QUIET)
    trainer.fit(module, _loader(batch, 1))
    metrics = trainer.callback_metrics
    assert metrics["train/loss"].item() == pytest.approx(metrics["train/reg_loss"].item(), rel=1e-5)


def test_checkpoint_round_trip_gives_identical_outputs(tmp_path) -> None:
    torch.manual_seed(0)
    batch = make_batch(b=2, f=30, seed=8)
    module = PlutoModule(preset="cpu", future_steps=30, lr=5e-4, collision_weight=0.0)
    trainer = L.Trainer(max_steps=2, **QUIET)
    trainer.fit(module, _loader(batch, 2))
    path = tmp_path / "model.ckpt"
    trainer.save_checkpoint(path)
    loaded = PlutoModule.load_from_checkpoint(path).eval()
    module.eval()
    assert loaded.hparams.future_steps == 30 and loaded.hparams.lr == 5e-4
    a, b = module.plan(batch), loaded.plan(batch)
    for x, y in zip(a, b, strict=True):
        assert torch.equal(x, y)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"collision_weight": -1.0}, "loss weights must be >= 0"),
        ({"contrastive_weight": float("nan")}, "loss weights must be >= 0"),
        ({"state_dropout": 1.0}, "state_dropout must be in"),
        ({"state_dropout": -0.2}, "state_dropout must be in"),
        ({"contrastive_temperature": 0.0}, "contrastive_temperature must be > 0"),
        ({"contrastive_negatives": "all"}, "contrastive_negatives must be one of"),
    ],
)
def test_bad_training_settings_get_a_one_line_error(kwargs, match) -> None:
    with pytest.raises(ValueError, match=match) as info:
        PlutoModule(preset="cpu", **kwargs)
    assert "\n" not in str(info.value)


def test_every_preset_trains_with_state_dropout() -> None:
    module = PlutoModule(preset="cpu")
    assert module.net.config.state_dropout == 0.75
    assert PlutoModule(preset="cpu", state_dropout=0.0).net.config.state_dropout == 0.0
