"""Adapter from a learned planner (``module.plan(batch)``) to the simulator's policy contract."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch

from planners.rule_based.constant_velocity import constant_velocity_plan
from planners.sim.rollout import PlannerInput, observation_samples
from surround_aug.datatypes import Sample
from surround_aug.geometry.se2_torch import wrap_angle


def ego_frame_to_rear_axle(trajectory: torch.Tensor, observation: PlannerInput) -> torch.Tensor:
    """``(B, F, 3)`` box-centre poses in the ego frame (origin = the ego's box centre now, x = its heading) to
    ``(B, F + 1, 3)`` rear-axle poses in the scene frame, the current rear-axle pose prepended."""
    state, d = observation.state, observation.vehicle.rear_to_center
    traj = trajectory.to(torch.float64)
    centre = state.center(d)  # (B, 2)
    c, s = torch.cos(state.heading)[:, None], torch.sin(state.heading)[:, None]
    x = centre[:, None, 0] + c * traj[..., 0] - s * traj[..., 1]
    y = centre[:, None, 1] + s * traj[..., 0] + c * traj[..., 1]
    h = wrap_angle(state.heading[:, None] + traj[..., 2])
    rear = torch.stack([x - d * torch.cos(h), y - d * torch.sin(h), h], -1)
    return torch.cat([state.pose[:, None], rear], 1)


class LearnedPlannerPolicy:
    """Calls ``module.plan(collate([featurizer(sample) ...]))`` once per step for the whole batch.

    ``module.plan(batch) -> (trajectory (B, F, 3) ego frame [x, y, yaw] of the box centre, candidates, scores)``
    (PlutoModule's). A sample the featurizer rejects (returns None) gets a constant-velocity plan for that step,
    counted in :attr:`num_fallbacks` (never silently). PLUTO's rule-based post-processing of the candidates (spec §6)
    is not implemented: this is "PLUTO w/o refine.".
    """

    def __init__(
        self,
        module: Any,
        featurizer: Callable[[Sample], Any],
        collate: Callable[[Sequence[Any]], Any],
        future_steps: int = 80,
    ) -> None:
        self.module, self.featurizer, self.collate = module, featurizer, collate
        self.future_steps = future_steps
        self.num_fallbacks = 0

    @torch.no_grad()
    def __call__(self, observation: PlannerInput) -> torch.Tensor:
        samples = observation_samples(observation, self.future_steps)
        features = [self.featurizer(s) for s in samples]
        ok = [i for i, f in enumerate(features) if f is not None]
        state = observation.state
        plan = constant_velocity_plan(state.pose, state.velocity, self.future_steps, observation.batch.dt)
        self.num_fallbacks += len(features) - len(ok)
        if not ok:
            return plan
        batch = self.collate([features[i] for i in ok])
        params = list(self.module.parameters()) if hasattr(self.module, "parameters") else []
        device = params[0].device if params else None
        if device is not None and hasattr(batch, "to"):
            batch = batch.to(device)
        trajectory = self.module.plan(batch)[0]
        rows = torch.as_tensor(ok, device=plan.device)
        sub = PlannerInput(
            step=observation.step,
            state=state.index(rows),
            history=observation.history[rows],
            history_valid=observation.history_valid[rows],
            active=observation.active[rows],
            batch=observation.batch,
            vehicle=observation.vehicle,
        )
        learned = ego_frame_to_rear_axle(trajectory.to(plan.device), sub)
        n = min(learned.shape[1], plan.shape[1])
        plan = plan[:, :n].clone()
        plan[rows] = learned[:, :n]
        return plan
