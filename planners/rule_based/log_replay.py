"""Log replay: the expert's logged future as the plan (nuPlan's ``LogFuturePlanner``), tracked by the LQR."""

from __future__ import annotations

import torch

from planners.sim.rollout import PlannerInput
from planners.sim.scenarios import EXPERT_FUTURE_STEPS


class LogReplayPolicy:
    """Plans ``future_steps + 1`` logged expert rear-axle poses from the current step (extrapolated past the log)."""

    def __init__(self, future_steps: int = EXPERT_FUTURE_STEPS) -> None:
        if not 1 <= future_steps <= EXPERT_FUTURE_STEPS:
            raise ValueError(f"future_steps must be in [1, {EXPERT_FUTURE_STEPS}], got {future_steps}")
        self.future_steps = future_steps

    def __call__(self, observation: PlannerInput) -> torch.Tensor:
        k = observation.agent_step
        return observation.batch.expert_plan[:, k : k + self.future_steps + 1]
