"""``PlutoModule``: the LightningModule around an injected :class:`~planners.pluto.model.PlutoNet`.

Training uses PLUTO's losses (WTA regression, line x mode classification, agent prediction, and the contrastive
term when the batch is a :class:`~planners.collate.ContrastiveBatch`), AdamW with PLUTO's weight-decay split and a
per-epoch warm-up + cosine schedule. ``test`` is the closed loop (``planners.closed_loop``): each test batch is a
list of scenarios simulated with :meth:`PlutoModule.plan` as the policy.
"""

from __future__ import annotations

import math
from typing import Any, Literal

import torch
from lightning.pytorch.plugins.precision import MixedPrecision
from torch import nn
from torchmetrics import MeanMetric, SumMetric

from planners.closed_loop.loop import (
    ClosedLoopConfig,
    ClosedLoopTester,
    PlannerModule,
    learned_policy,
    log_batch_score,
)
from planners.collate import ContrastiveBatch, PlutoBatch
from planners.metrics.open_loop import MinADE, MinFDE, MissRate
from planners.pluto.losses import (
    CONTRASTIVE_NEGATIVES,
    assign_labels,
    collision_loss,
    contrastive_loss,
    heading_from_trajectory,
    planning_losses,
    prediction_loss,
)
from planners.pluto.model import PlutoNet, PlutoOutput, preset_config
from planners.sim.learned import LearnedPlannerPolicy, Plan
from planners.sim.scenarios import ClosedLoopScenario

#: Module types whose ``*weight`` parameters get weight decay (PLUTO: Linear/Conv/MHA); everything else gets 0.
DECAY_MODULES = (nn.Linear, nn.Conv1d, nn.MultiheadAttention)


def warmup_cosine_factor(epoch: int, lr: float, min_lr: float, warmup_epochs: int, max_epochs: int) -> float:
    """Multiplier of ``lr`` at ``epoch``: ``(epoch + 1) / warmup`` during warm-up, then cosine from ``lr`` to
    ``min_lr`` over the remaining epochs (PLUTO's ``WarmupCosLR``, stepped per epoch)."""
    if epoch < warmup_epochs:
        return (epoch + 1) / warmup_epochs
    span = max(max_epochs - warmup_epochs, 1)
    progress = min((epoch - warmup_epochs) / span, 1.0)
    return (min_lr + 0.5 * (lr - min_lr) * (1.0 + math.cos(math.pi * progress))) / lr


def decay_groups(net: nn.Module, weight_decay: float) -> list[dict]:
    """AdamW parameter groups: decay on weights of Linear/Conv1d/MHA; none on biases, norms, embeddings and
    free parameters."""
    decay, no_decay = [], []
    for module in net.modules():
        for name, param in module.named_parameters(recurse=False):
            if not param.requires_grad:
                continue
            (decay if isinstance(module, DECAY_MODULES) and name.endswith("weight") else no_decay).append(param)
    return [{"params": decay, "weight_decay": weight_decay}, {"params": no_decay, "weight_decay": 0.0}]


def adamw(net: nn.Module, lr: float, weight_decay: float, fused: bool = True) -> torch.optim.AdamW:
    """AdamW over :func:`decay_groups`; with ``fused``, fused (one kernel for every parameter; on CPU the un-fused
    per-tensor loop is most of an optimizer step for the ``cpu`` preset's 251 tensors) where every parameter is on a
    CPU or CUDA device. Lightning's mixed-precision plugin (``16-mixed``, ``bf16-mixed``) refuses gradient clipping
    with a fused optimizer, so :meth:`PlutoModule.configure_optimizers` passes ``fused=False`` there."""
    fused = fused and all(p.device.type in ("cpu", "cuda") for p in net.parameters())
    return torch.optim.AdamW(decay_groups(net, weight_decay), lr=lr, fused=fused or None)


def _slice_output(out: PlutoOutput, start: int, stop: int) -> PlutoOutput:
    return PlutoOutput(*(getattr(out, f)[start:stop] for f in PlutoOutput.__dataclass_fields__))


class PlutoModule(PlannerModule):
    """PLUTO-like planner training module.

    Args:
        net: the network; built from ``preset`` (with ``history_steps``, ``future_steps``, ``ref_length``
            overriding the preset) when None.
        preset: ``"cpu"`` (small, trains on 2 CPU cores) or ``"pluto"`` (the paper's ~4 M-parameter model).
        history_steps: H, steps of history including the current one (must match the data window).
        future_steps: F, planned steps (must match the data window).
        ref_length: reference-line length (m); mode bin width = ``ref_length / num_modes``.
        dt: sampling period of the data (s); the label endpoint is in whole seconds of ``round(1 / dt)`` steps
            (checked against ``DrivingDataModule.dt`` at setup).
        lr, weight_decay, warmup_epochs, max_epochs, min_lr: AdamW and the warm-up + cosine schedule (per epoch).
        reg_weight, cls_weight, prediction_weight, contrastive_weight: loss weights; 0 switches a term off.
        collision_weight: weight of the drivable-area (ESDF) auxiliary loss on the WTA trajectory (PLUTO: 1);
            > 0 needs batches with a cost map (``data.cost_map_size > 0``), 0 switches it off.
        contrastive_temperature: InfoNCE temperature.
        contrastive_negatives: ``pluto`` (default: the anchor's own negative only, PLUTO's triplet InfoNCE; it
            collapses to ln 2 at this budget but leaves the planner intact) or ``in_batch`` (every positive and
            valid negative of the batch competes with the anchor's positive; measured to wreck closed-loop driving
            at 1K, CLS-NR 1.3 against 54.0: docs/planner.md).
        state_dropout: probability of masking each of the ego's (v, a, steering) tokens in training; None = the
            preset's (0.75 in every preset, PLUTO's).
        speed_prior: plan each step's longitudinal displacement as the ego's speed x ``dt`` plus the head's output
            (``PlutoConfig.speed_prior``; cumulative-position presets only); None = the preset's.
        trajectory_knots: spline knots per trajectory channel (``PlutoConfig.trajectory_knots``; 0 = an output
            per step); None = the preset's.
        zero_init_heads: start the trajectory heads' last layers at zero (``PlutoConfig.zero_init_heads``); None =
            the preset's.
        top_k: candidates for minADE/minFDE/miss rate.
        miss_threshold: miss-rate FDE threshold (m).
        closed_loop_horizon_s, replan_interval_steps, render, render_format, closed_loop_out: the closed-loop
            ``test`` settings (:class:`~planners.closed_loop.loop.ClosedLoopConfig`): simulated seconds (clipped to
            each log), planner call interval in 0.1 s steps, K worst scenarios to render, ``png``/``gif``, and the
            output folder (None = the trainer's log dir).
        post_processing: closed loop with PLUTO's rule-based post-processing of the top candidates against the
            model's own agent predictions (spec §6; the default, as the paper ran PLUTO); False = "pure learning",
            the argmax-scored trajectory.
    """

    def __init__(
        self,
        net: PlutoNet | None = None,
        preset: str = "cpu",
        history_steps: int = 21,
        future_steps: int = 80,
        ref_length: float = 120.0,
        dt: float = 0.1,
        lr: float = 1e-3,
        weight_decay: float = 1e-4,
        warmup_epochs: int = 3,
        max_epochs: int = 25,
        min_lr: float = 1e-6,
        reg_weight: float = 1.0,
        cls_weight: float = 1.0,
        prediction_weight: float = 1.0,
        contrastive_weight: float = 1.0,
        collision_weight: float = 1.0,
        contrastive_temperature: float = 0.1,
        contrastive_negatives: Literal["in_batch", "pluto"] = "pluto",
        state_dropout: float | None = None,
        speed_prior: bool | None = None,
        trajectory_knots: int | None = None,
        zero_init_heads: bool | None = None,
        top_k: int = 6,
        miss_threshold: float = 2.0,
        closed_loop_horizon_s: float = 15.0,
        replan_interval_steps: int = 1,
        render: int = 0,
        render_format: Literal["png", "gif"] = "png",
        closed_loop_out: str | None = None,
        post_processing: bool = True,
    ) -> None:
        super().__init__()
        weights = {
            "reg_weight": reg_weight,
            "cls_weight": cls_weight,
            "prediction_weight": prediction_weight,
            "contrastive_weight": contrastive_weight,
            "collision_weight": collision_weight,
        }
        bad = {name: value for name, value in weights.items() if not value >= 0}  # also catches NaN
        if bad:
            raise ValueError(f"loss weights must be >= 0, got {bad}")
        if contrastive_temperature <= 0:
            raise ValueError(f"contrastive_temperature must be > 0, got {contrastive_temperature}")
        if contrastive_negatives not in CONTRASTIVE_NEGATIVES:
            raise ValueError(
                f"contrastive_negatives must be one of {CONTRASTIVE_NEGATIVES}, got {contrastive_negatives!r}"
            )
        self.save_hyperparameters(ignore=["net"])
        overrides: dict[str, Any] = {} if state_dropout is None else {"state_dropout": state_dropout}
        if speed_prior is not None:
            overrides["speed_prior"] = speed_prior
        if trajectory_knots is not None:
            overrides["trajectory_knots"] = trajectory_knots
        if zero_init_heads is not None:
            overrides["zero_init_heads"] = zero_init_heads
        self.net = net or PlutoNet(
            preset_config(
                preset,
                history_steps=history_steps,
                future_steps=future_steps,
                ref_length=ref_length,
                step_seconds=dt,
                **overrides,
            )
        )
        self.weights = {
            "reg": reg_weight,
            "cls": cls_weight,
            "prediction": prediction_weight,
            "contrastive": contrastive_weight,
            "collision": collision_weight,
        }
        # validation losses as torchmetrics weighted means (sum and weight reduced over DDP ranks): with whole
        # single-process batches per rank (planners/eval_shards.py) the logged values are one process's
        self.val_losses = nn.ModuleDict({name: MeanMetric() for name in (*self.weights, "total")})
        self.val_skipped = SumMetric()
        for stage in ("train", "val"):
            setattr(self, f"{stage}_min_ade", MinADE(top_k))
            setattr(self, f"{stage}_min_fde", MinFDE(top_k))
            # top-1: the argmax candidate, the trajectory pure-learning inference drives (minADE is over top_k)
            setattr(self, f"{stage}_top1_ade", MinADE(1))
            setattr(self, f"{stage}_top1_fde", MinFDE(1))
            setattr(self, f"{stage}_miss_rate", MissRate(top_k, miss_threshold))
        self.closed_loop = ClosedLoopTester(
            ClosedLoopConfig(
                closed_loop_horizon_s,
                replan_interval_steps,
                render,
                render_format,
                closed_loop_out,
                name="pluto_refine" if post_processing else "pluto",
            )
        )
        self.closed_loop_policy: LearnedPlannerPolicy | None = None

    @property
    def steps_per_second(self) -> int:
        """Future steps per second, ``round(1 / dt)``."""
        return max(round(1.0 / self.hparams.dt), 1)

    def setup(self, stage: str) -> None:
        """Refuse data whose sampling period differs from ``dt`` (the labels would pick the wrong second)."""
        data_dt = getattr(getattr(self.trainer, "datamodule", None), "dt", None) if self._trainer else None
        if data_dt is not None and abs(data_dt - self.hparams.dt) > 1e-6:
            raise ValueError(
                f"model.dt = {self.hparams.dt} s but the data are sampled every {data_dt} s; set model.dt to match"
            )

    def forward(self, batch: PlutoBatch) -> PlutoOutput:
        return self.net(batch)

    @torch.no_grad()
    def plan(self, batch: PlutoBatch) -> Plan:
        """The ego plan of each sample and the model's agent forecasts, ego frame (the caller sets eval mode).

        Returns a :class:`~planners.sim.learned.Plan`: ``trajectory (B, F, 3)`` [x, y, yaw] of the best-scored
        (line, mode) ("pure learning"); ``candidates (B, R, K, F, 3)``; ``scores (B, R, K)`` logits (padded lines
        -1e6); ``agent_poses (B, N, F + 1, 3)`` the encoded agents' current poses and the prediction head's
        forecast of them (absolute in the ego frame), ``agent_size (B, N, 2)`` (length, width) m and
        ``agent_valid (B, N)``.
        """
        out = self.net(batch)
        candidates = heading_from_trajectory(out.trajectory)
        b, r, k = out.score.shape
        best = out.score.reshape(b, -1).argmax(-1)
        trajectory = candidates.reshape(b, r * k, *candidates.shape[3:])[torch.arange(b, device=best.device), best]
        relative = heading_from_trajectory(out.prediction)  # (B, N, F, 3) relative to each agent's current pose
        current = torch.cat([batch.agent_position, batch.agent_heading.unsqueeze(-1)], -1)[:, :, None]
        future = torch.cat([relative[..., :2] + current[..., :2], relative[..., 2:] + current[..., 2:]], -1)
        agent_poses = torch.cat([current, future], 2)
        return Plan(
            trajectory,
            candidates,
            out.score,
            agent_poses,
            batch.agent_shape.flip(-1),
            batch.agent_mask & batch.agent_valid,
        )

    def labels(self, batch: PlutoBatch) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
        """The ground-truth (reference line, longitudinal mode) of each sample and its validity
        (:func:`~planners.pluto.losses.assign_labels` with this model's modes and step rate)."""
        config = self.net.config
        return assign_labels(
            batch.reference_future_projection,
            batch.reference_mask,
            batch.ego_target_valid,
            config.num_modes,
            config.mode_bin_width,
            self.steps_per_second,
        )

    def _supervised_losses(self, batch: PlutoBatch, out: PlutoOutput) -> dict[str, torch.Tensor]:
        line, mode, valid = self.labels(batch)
        reg, cls = planning_losses(
            out.trajectory, out.score, batch.ego_target, batch.ego_target_valid, line, mode, valid
        )
        pred = prediction_loss(out.prediction, batch.agent_target, batch.agent_target_valid, batch.agent_mask)
        losses = {"reg": reg, "cls": cls, "prediction": pred}
        if self.weights["collision"] != 0:
            if batch.cost_map is None:
                raise ValueError("model.collision_weight > 0 needs cost maps in the batch: set data.cost_map_size > 0")
            wta = out.trajectory[torch.arange(len(line), device=line.device), line, mode]  # (B, F, 6)
            losses["collision"] = collision_loss(wta, batch.cost_map, batch.cost_map_resolution, valid)
        return losses

    def _update_metrics(self, stage: str, batch: PlutoBatch, out: PlutoOutput) -> None:
        b = out.score.shape[0]
        candidates = out.trajectory[..., :2].reshape(b, -1, *out.trajectory.shape[3:4], 2).detach()
        scores = out.score.reshape(b, -1).detach()
        target = batch.ego_target[..., :2]
        for name in ("min_ade", "min_fde", "miss_rate", "top1_ade", "top1_fde"):
            metric = getattr(self, f"{stage}_{name}")
            metric.update(candidates, scores, target, batch.ego_target_valid)
            self.log(f"{stage}/{name}", metric, on_step=False, on_epoch=True, batch_size=b)

    def compute_losses(
        self, batch: PlutoBatch | ContrastiveBatch
    ) -> tuple[dict[str, torch.Tensor], torch.Tensor, PlutoBatch, PlutoOutput]:
        """Every loss term of one batch, their weighted ``total``, and the (anchor) batch and outputs the open-loop
        metrics read. A :class:`ContrastiveBatch` runs ``[anchors | positives | negatives]`` through the encoder,
        anchors and positives through the decoder and the supervised losses, and adds the contrastive term; the
        negatives reuse their anchor's map encoding (``PlutoNet.forward``'s ``map_rows``)."""
        if isinstance(batch, ContrastiveBatch):
            b = batch.batch_size
            joint = batch.concatenated()
            # negatives: encoder only, and the anchor's map PointNet (same map and frame; contrastive_features)
            map_rows = torch.cat([torch.arange(2 * b), torch.arange(b)]).to(joint.ego_state.device)
            out = self.net(joint, num_decoded=2 * b, map_rows=map_rows)
            losses = self._supervised_losses(joint.slice(0, 2 * b), _slice_output(out, 0, 2 * b))
            losses["contrastive"] = contrastive_loss(
                out.hidden[:b],
                out.hidden[b : 2 * b],
                out.hidden[2 * b :],
                batch.negative_valid,
                self.hparams.contrastive_temperature,
                self.hparams.contrastive_negatives,
            )
            metric_batch, metric_out = batch.anchor, _slice_output(out, 0, b)
        else:
            out = self.net(batch)
            losses = self._supervised_losses(batch, out)
            metric_batch, metric_out = batch, out
        total = sum(self.weights[name] * value for name, value in losses.items() if self.weights[name] != 0)
        return losses, total, metric_batch, metric_out

    def _step(self, batch: PlutoBatch | ContrastiveBatch, stage: str) -> torch.Tensor:
        b = batch.batch_size
        losses, total, metric_batch, metric_out = self.compute_losses(batch)
        if stage == "val":
            for name, value in (*losses.items(), ("total", total)):
                self.val_losses[name].update(value.detach(), weight=b)
                key = "val/loss" if name == "total" else f"val/{name}_loss"
                self.log(key, self.val_losses[name], on_step=False, on_epoch=True, prog_bar=name == "total")
            self.val_skipped.update(float(batch.num_skipped))
            self.log("val/skipped", self.val_skipped, on_step=False, on_epoch=True)
        else:
            for name, value in losses.items():
                self.log(f"{stage}/{name}_loss", value.detach(), on_step=True, on_epoch=True, batch_size=b)
            self.log(f"{stage}/loss", total.detach(), on_step=True, on_epoch=True, prog_bar=True, batch_size=b)
            skipped = float(batch.num_skipped)
            self.log(f"{stage}/skipped", skipped, on_step=False, on_epoch=True, reduce_fx="sum", batch_size=b)
        self._update_metrics(stage, metric_batch, metric_out)
        return total

    def on_train_epoch_start(self) -> None:
        """Re-draw the augmentation for this epoch (``DrivingDataModule.set_epoch``) before the loader iterates."""
        datamodule = getattr(self.trainer, "datamodule", None)
        if datamodule is not None and hasattr(datamodule, "set_epoch"):
            datamodule.set_epoch(self.current_epoch)

    def training_step(self, batch: PlutoBatch | ContrastiveBatch, batch_idx: int) -> torch.Tensor:
        return self._step(batch, "train")

    def validation_step(self, batch: PlutoBatch | ContrastiveBatch, batch_idx: int) -> torch.Tensor:
        if isinstance(batch, ContrastiveBatch):  # validation loss uses anchors only
            batch = batch.anchor
        return self._step(batch, "val")

    def configure_optimizers(self):
        hp = self.hparams
        # the plugin that refuses to clip a fused optimizer's gradients (16-mixed, bf16-mixed), not its name
        mixed = self._trainer is not None and isinstance(self._trainer.precision_plugin, MixedPrecision)
        optimizer = adamw(self.net, hp.lr, hp.weight_decay, fused=not mixed)
        scheduler = torch.optim.lr_scheduler.LambdaLR(
            optimizer,
            lambda epoch: warmup_cosine_factor(epoch, hp.lr, hp.min_lr, hp.warmup_epochs, hp.max_epochs),
        )
        return {"optimizer": optimizer, "lr_scheduler": {"scheduler": scheduler, "interval": "epoch"}}

    def on_test_epoch_start(self) -> None:
        """Closed-loop test: the learned policy with the datamodule's featurizer (``planners.closed_loop``)."""
        self.closed_loop.reset()
        self.closed_loop_policy = learned_policy(
            self, getattr(self.trainer, "datamodule", None), self.hparams.post_processing
        )

    def test_step(self, batch: list[ClosedLoopScenario], batch_idx: int) -> None:
        """One batched closed-loop rollout of the batch's scenarios with the argmax-scored plan."""
        rows = self.closed_loop.step(self.closed_loop_policy, batch)
        log_batch_score(self, rows)

    def on_test_epoch_end(self) -> None:
        policy = self.closed_loop_policy
        self.log("test/fallbacks", float(policy.num_fallbacks), sync_dist=False)
        self.closed_loop.finish(
            self,
            {
                "planner": "pluto_refine" if self.hparams.post_processing else "pluto",
                "inference": "post-processing" if self.hparams.post_processing else "pure learning",
                "constant_velocity_fallback_steps": policy.num_fallbacks,
                "emergency_brakes": policy.num_emergency_brakes,
            },
        )

    def transfer_batch_to_device(self, batch, device: torch.device, dataloader_idx: int):
        if isinstance(batch, list):  # closed-loop scenarios stay on the host
            return batch
        return batch.to(device)
