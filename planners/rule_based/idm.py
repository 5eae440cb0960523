"""The Intelligent Driver Model (IDM) on torch tensors, and an IDM lane-following policy."""

from __future__ import annotations

from dataclasses import dataclass

import torch


@dataclass(frozen=True)
class IDMConfig:
    """IDM parameters (PDM-Closed's): m, s, m/s^2. ``delta`` is the free-road exponent."""

    min_gap: float = 1.0
    headway: float = 1.5
    accel_max: float = 1.5
    decel_max: float = 3.0
    delta: float = 4.0

    def __post_init__(self) -> None:
        if min(self.headway, self.accel_max, self.decel_max, self.delta) <= 0 or self.min_gap < 0:
            raise ValueError(f"invalid IDM config {self}")


def idm_acceleration(
    speed: torch.Tensor,
    target_speed: torch.Tensor,
    gap: torch.Tensor,
    leader_speed: torch.Tensor,
    config: IDMConfig = IDMConfig(),
) -> torch.Tensor:
    """IDM acceleration (m/s^2, any broadcast shape), clipped to ``[-decel_max, accel_max]``.

    ``gap`` is the bumper-to-bumper distance to the leader (m; ``inf`` for a free road). A gap at or below zero
    gives full braking.
    """
    free = (speed / torch.clamp(target_speed, min=1e-3)).clamp(min=0.0) ** config.delta
    desired = config.min_gap + torch.clamp(
        speed * config.headway + speed * (speed - leader_speed) / (2.0 * (config.accel_max * config.decel_max) ** 0.5),
        min=0.0,
    )
    interaction = (desired / torch.clamp(gap, min=1e-3)) ** 2
    accel = config.accel_max * (1.0 - free - interaction)
    accel = torch.where(gap <= 0, torch.full_like(accel, -config.decel_max), accel)
    return torch.clamp(accel, -config.decel_max, config.accel_max)
