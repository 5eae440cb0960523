"""The shared closed-loop test-step logic of every planner module (learned or rule-based).

``test_step``: one batched rollout of the batch's scenarios (one policy call per sim step for all of them), each
episode scored, ``ClosedLoopMetrics`` updated, the K worst episodes kept for rendering. ``on_test_epoch_end``:
``test/cls_nr`` and every metric mean logged; rank 0 writes ``scenarios.csv``, ``summary.json`` and
``summary.md`` (Table I columns) to the output folder; the K lowest-CLS-NR scenarios are rendered (Fig. 5 style)
to ``render/`` by the rank that simulated them.
"""

from __future__ import annotations

import json
import re
import warnings
from collections.abc import Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any, Literal

import lightning as L
import torch.distributed as dist
from torch import nn

from planners.metrics.closed_loop import ClosedLoopMetrics, dedupe_rows
from planners.metrics.episode import ClosedLoopEpisode
from planners.metrics.functional import score_episode
from planners.metrics.report import summary, summary_markdown, write_per_scenario_csv
from planners.sim.learned import LearnedPlannerPolicy, PostProcessConfig
from planners.sim.rollout import Policy, rollout
from planners.sim.scenarios import HISTORY_STEPS, ClosedLoopScenario

#: Files written to the output folder.
CSV_NAME, JSON_NAME, MARKDOWN_NAME, RENDER_DIR = "scenarios.csv", "summary.json", "summary.md", "render"
#: A GIF shows every 5th step (0.5 s apart).
GIF_EVERY_STEPS = 5


@dataclass(frozen=True)
class ClosedLoopConfig:
    """Closed-loop test settings.

    Attributes:
        horizon_s: simulated length, s (nuPlan: 15), clipped per scenario to its log.
        replan_interval_steps: the planner is called every this many 0.1 s steps (1 = every step).
        render: render the K scenarios with the lowest CLS-NR (0 = none).
        render_format: ``png`` (t = 0, 4, 8, 12 s panels) or ``gif`` (every 0.5 s).
        out: folder for the tables and renders; None = the trainer's log dir.
        name: the row name in ``summary.md``.
    """

    horizon_s: float = 15.0
    replan_interval_steps: int = 1
    render: int = 0
    render_format: Literal["png", "gif"] = "png"
    out: str | None = None
    name: str = "closed_loop"

    def __post_init__(self) -> None:
        if self.horizon_s <= 0 or self.replan_interval_steps < 1 or self.render < 0:
            raise ValueError(
                f"invalid closed-loop config {self}: need horizon_s > 0, replan_interval_steps >= 1, render >= 0"
            )
        if self.render_format not in ("png", "gif"):
            raise ValueError(f"render_format must be 'png' or 'gif', got {self.render_format!r}")


def log_batch_score(module: L.LightningModule, rows: Sequence[dict]) -> None:
    """Log a test batch's mean CLS-NR (``test/batch_cls_nr``) to the progress bar, per step."""
    module.log(
        "test/batch_cls_nr",
        float(sum(r["score"] for r in rows) / len(rows)),
        batch_size=len(rows),
        on_step=True,
        on_epoch=False,
        prog_bar=True,
    )


def safe_name(scenario_id: str) -> str:
    """A file-name-safe form of a scenario id (``@``, ``/`` and the like become ``_``)."""
    return re.sub(r"[^A-Za-z0-9._-]+", "_", scenario_id)


def _world() -> tuple[int, int]:
    if dist.is_available() and dist.is_initialized():
        return dist.get_world_size(), dist.get_rank()
    return 1, 0


def _gather(obj: Any) -> list[Any]:
    """``obj`` of every rank (a one-element list without a process group)."""
    world, _ = _world()
    if world == 1:
        return [obj]
    out: list[Any] = [None] * world
    dist.all_gather_object(out, obj)
    return out


def worst_ids(rows: Sequence[dict], k: int) -> list[str]:
    """The ``k`` scenario ids with the lowest score (ties by id)."""
    return [r["scenario_id"] for r in sorted(rows, key=lambda r: (r["score"], r["scenario_id"]))[:k]]


class PlannerModule(L.LightningModule):
    """A planner the closed-loop test drives: ``surround-aug``'s model is one of its subclasses, chosen by
    ``class_path`` (``model: {class_path: ...}`` in a config, ``--model NAME`` on the command line): the learned
    :class:`~planners.pluto.module.PlutoModule` (the default) or a rule-based planner of
    :mod:`planners.closed_loop.planners` (``PDMClosedPlanner``, ``LogReplayPlanner``,
    ``ConstantVelocityPlanner``)."""


class ClosedLoopTester(nn.Module):
    """Holds the metric (a child module, so it follows the LightningModule's device and syncs under DDP), this
    rank's per-scenario rows and its K worst episodes between ``step`` calls."""

    def __init__(self, config: ClosedLoopConfig) -> None:
        super().__init__()
        self.config = config
        self.metrics = ClosedLoopMetrics()
        self.rows: list[dict] = []
        self._worst: list[tuple[float, str, ClosedLoopEpisode]] = []

    def reset(self) -> None:
        self.metrics.reset()
        self.rows, self._worst = [], []

    def step(self, policy: Policy, scenarios: Sequence[ClosedLoopScenario]) -> list[dict]:
        """Simulate ``scenarios`` as one batch with ``policy``, score and record them; returns their rows
        (``scenario_id``, ``scenario_type``, every sub-score and ``score``)."""
        cfg = self.config
        episodes = rollout(
            policy,
            scenarios,
            horizon_s=cfg.horizon_s,
            replan_interval_steps=cfg.replan_interval_steps,
            keep_plans=cfg.render > 0,
        )
        rows = [{"scenario_id": e.scenario_id, "scenario_type": e.scenario_type, **score_episode(e)} for e in episodes]
        self.metrics.update_scores([r["scenario_id"] for r in rows], rows)
        self.rows.extend(rows)
        if cfg.render > 0:
            self._worst.extend((r["score"], r["scenario_id"], e) for r, e in zip(rows, episodes, strict=True))
            self._worst = sorted(self._worst, key=lambda x: (x[0], x[1]))[: cfg.render]
        return rows

    def output_dir(self, module: L.LightningModule) -> Path:
        """``config.out`` or the trainer's log dir, the same on every rank (rank 0's)."""
        out = self.config.out
        trainer = getattr(module, "_trainer", None)
        if out is None:
            out = (trainer.log_dir if trainer is not None else None) or "."
        if trainer is not None:
            out = trainer.strategy.broadcast(out)
        return Path(out)

    def finish(self, module: L.LightningModule, extra: dict[str, Any] | None = None) -> dict[str, float]:
        """End of the test epoch: log the means, write the tables (rank 0) and the renders; returns the means."""
        with warnings.catch_warnings():  # update_scores() does not bump torchmetrics' update counter
            warnings.filterwarnings("ignore", message=".*was called before the ``update`` method.*")
            means = {k: float(v) for k, v in self.metrics.compute().items()}
        for key, value in means.items():
            module.log(f"test/{key}", value, sync_dist=False)
        rows = dedupe_rows(sorted((r for part in _gather(self.rows) for r in part), key=lambda r: r["scenario_id"]))
        out = self.output_dir(module)
        _, rank = _world()
        if rank == 0:
            out.mkdir(parents=True, exist_ok=True)
            write_per_scenario_csv(rows, out / CSV_NAME)
            report = summary(rows)
            report["config"] = asdict(self.config)
            report.update(extra or {})
            (out / JSON_NAME).write_text(json.dumps(report, indent=2, allow_nan=True, default=str))
            (out / MARKDOWN_NAME).write_text(summary_markdown({self.config.name: report}))
            print(f"closed loop: wrote {CSV_NAME}, {JSON_NAME} and {MARKDOWN_NAME} ({len(rows)} scenarios) to {out}")
        if self.config.render > 0:
            from planners.render import render_episode  # lazy: matplotlib

            order = worst_ids(rows, self.config.render)
            for score, sid, episode in self._worst:
                if sid in order:
                    name = f"{order.index(sid):02d}_{safe_name(sid)}_score{score:.2f}.{self.config.render_format}"
                    gif = self.config.render_format == "gif"
                    frames = list(range(0, episode.num_steps, GIF_EVERY_STEPS)) if gif else None
                    render_episode(episode, out / RENDER_DIR / name, frames=frames, score=score)
            if rank == 0 and order:
                print(f"closed loop: rendered the {len(order)} lowest-scoring scenarios to {out / RENDER_DIR}")
        self.reset()
        return means


def inference_featurizer(featurizer: Any) -> Any:
    """The featurizer a planner drives with: ``featurizer`` without the cost map (the drivable-area SDF only feeds
    the training's collision loss; the network never reads it, and rasterising it was two fifths of a
    closed-loop step, ``benchmarks/closed_loop.py``). Any other featurizer is returned as it is."""
    import dataclasses

    from planners.features.pluto import PlutoFeaturizer

    if isinstance(featurizer, PlutoFeaturizer) and featurizer.config.cost_map_size:
        return PlutoFeaturizer(dataclasses.replace(featurizer.config, cost_map_size=0))
    return featurizer


def learned_policy(module: L.LightningModule, datamodule: Any, post_processing: bool = False) -> LearnedPlannerPolicy:
    """The learned planner's closed-loop policy: ``module.plan`` on features of the datamodule's featurizer
    (:func:`inference_featurizer`: without the training-only cost map; samples without a reference line fall back
    to constant velocity, counted); the argmax-scored trajectory, or with ``post_processing`` PLUTO's rule-based
    refinement of the top candidates (``PostProcessConfig()``)."""
    featurizer = getattr(datamodule, "featurizer", None)
    if featurizer is None:
        raise ValueError(
            "the closed-loop test of a learned planner needs a datamodule with a `featurizer` (DrivingDataModule): "
            "run it as trainer.test(model, datamodule=...) or `surround-aug test --config ...`"
        )
    hp = module.hparams
    if hp.history_steps != HISTORY_STEPS:
        raise ValueError(
            f"the simulator gives {HISTORY_STEPS} history steps; the model was built for {hp.history_steps}"
        )
    from planners.collate import collate
    from planners.features.pluto import SkipInvalid

    return LearnedPlannerPolicy(
        module,
        SkipInvalid(inference_featurizer(featurizer)),
        collate,
        future_steps=hp.future_steps,
        post_process=PostProcessConfig() if post_processing else None,
    )
