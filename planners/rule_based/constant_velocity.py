"""Constant velocity: keep the current speed and heading (a straight line)."""

from __future__ import annotations

import torch

from planners.sim.rollout import PlannerInput


class ConstantVelocityPolicy:
    """Plans ``future_steps + 1`` rear-axle poses at the current speed along the current heading."""

    def __init__(self, future_steps: int = 80, dt: float = 0.1) -> None:
        if future_steps < 1 or dt <= 0:
            raise ValueError(f"future_steps >= 1 and dt > 0 needed, got {future_steps}, {dt}")
        self.future_steps, self.dt = future_steps, dt

    def __call__(self, observation: PlannerInput) -> torch.Tensor:
        return constant_velocity_plan(observation.state.pose, observation.state.velocity, self.future_steps, self.dt)


def constant_velocity_plan(pose: torch.Tensor, speed: torch.Tensor, future_steps: int, dt: float) -> torch.Tensor:
    """``(B, future_steps + 1, 3)`` poses from ``pose (B, 3)`` at ``speed (B,)`` m/s, heading held."""
    d = speed[:, None] * dt * torch.arange(future_steps + 1, dtype=pose.dtype, device=pose.device)
    h = pose[:, 2:3].expand_as(d)
    return torch.stack([pose[:, 0:1] + d * torch.cos(h), pose[:, 1:2] + d * torch.sin(h), h], -1)
