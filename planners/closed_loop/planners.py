"""The reference planners (log replay, constant velocity, PDM-Closed) as thin LightningModules, so they run
through the same closed-loop test loop as the learned planner (``surround-aug test --config
examples/configs/closed_loop_pdm.yaml``, or ``--model PDMClosedPlanner`` / ``LogReplayPlanner`` /
``ConstantVelocityPlanner``; no checkpoint needed)."""

from __future__ import annotations

from typing import ClassVar, Literal

import torch

from planners.closed_loop.loop import ClosedLoopConfig, ClosedLoopTester, PlannerModule, log_batch_score
from planners.rule_based import ConstantVelocityPolicy, LogReplayPolicy, PDMClosedPolicy
from planners.sim.rollout import Policy
from planners.sim.scenarios import ClosedLoopScenario

ReferencePlanner = Literal["log_replay", "constant_velocity", "pdm_closed"]
#: name -> policy factory.
REFERENCE_PLANNERS = {
    "log_replay": LogReplayPolicy,
    "constant_velocity": ConstantVelocityPolicy,
    "pdm_closed": PDMClosedPolicy,
}


def make_reference_policy(planner: str) -> Policy:
    """A fresh policy of the named reference planner."""
    if planner not in REFERENCE_PLANNERS:
        raise ValueError(f"unknown reference planner {planner!r}; choose from {sorted(REFERENCE_PLANNERS)}")
    return REFERENCE_PLANNERS[planner]()


class ReferencePlannerModule(PlannerModule):
    """A rule-based planner under ``trainer.test``: each test batch (a list of scenarios) is one batched rollout.

    Args:
        planner: ``log_replay`` (the expert's logged future), ``constant_velocity`` or ``pdm_closed``.
        closed_loop_horizon_s, replan_interval_steps, render, render_format, closed_loop_out: the
            :class:`~planners.closed_loop.loop.ClosedLoopConfig` (``closed_loop_out`` None = the trainer's log dir).
    """

    def __init__(
        self,
        planner: ReferencePlanner = "pdm_closed",
        closed_loop_horizon_s: float = 15.0,
        replan_interval_steps: int = 1,
        render: int = 0,
        render_format: Literal["png", "gif"] = "png",
        closed_loop_out: str | None = None,
    ) -> None:
        super().__init__()
        self.save_hyperparameters()  # a subclass's own arguments (its class names the planner)
        self.planner = planner
        self.policy = make_reference_policy(planner)
        self.closed_loop = ClosedLoopTester(
            ClosedLoopConfig(
                closed_loop_horizon_s, replan_interval_steps, render, render_format, closed_loop_out, name=planner
            )
        )

    def on_test_epoch_start(self) -> None:
        self.closed_loop.reset()
        self.policy = make_reference_policy(self.planner)

    def test_step(self, batch: list[ClosedLoopScenario], batch_idx: int) -> None:
        rows = self.closed_loop.step(self.policy, batch)
        log_batch_score(self, rows)

    def on_test_epoch_end(self) -> None:
        extra = {"planner": self.planner}
        if isinstance(self.policy, PDMClosedPolicy):
            extra["emergency_brakes"] = int(self.policy.num_emergency_brakes)
        self.closed_loop.finish(self, extra)

    def transfer_batch_to_device(self, batch, device: torch.device, dataloader_idx: int):
        return batch  # scenarios stay on the host; the simulator builds its own tensors


class _NamedPlanner(ReferencePlannerModule):
    """A reference planner fixed by its class (``planner_name``), so that ``class_path`` alone chooses it."""

    planner_name: ClassVar[ReferencePlanner]

    def __init__(
        self,
        closed_loop_horizon_s: float = 15.0,
        replan_interval_steps: int = 1,
        render: int = 0,
        render_format: Literal["png", "gif"] = "png",
        closed_loop_out: str | None = None,
    ) -> None:
        super().__init__(
            self.planner_name, closed_loop_horizon_s, replan_interval_steps, render, render_format, closed_loop_out
        )


class PDMClosedPlanner(_NamedPlanner):
    """PDM-Closed (``--model PDMClosedPlanner``): ``ReferencePlannerModule(planner="pdm_closed")``."""

    planner_name = "pdm_closed"


class LogReplayPlanner(_NamedPlanner):
    """The expert's logged future (``--model LogReplayPlanner``): ``ReferencePlannerModule(planner="log_replay")``."""

    planner_name = "log_replay"


class ConstantVelocityPlanner(_NamedPlanner):
    """Constant velocity along the current heading (``--model ConstantVelocityPlanner``):
    ``ReferencePlannerModule(planner="constant_velocity")``."""

    planner_name = "constant_velocity"
