"""SimState: the batched ego state of the closed-loop simulator, as immutable torch tensors."""

from __future__ import annotations

from dataclasses import dataclass, replace

import torch

#: Order of the columns of :meth:`SimState.as_tensor`.
STATE_COLUMNS = ("x", "y", "heading", "velocity", "acceleration", "steering", "yaw_rate")


@dataclass(frozen=True)
class VehicleParameters:
    """Ego geometry and bicycle limits, nuPlan's Chrysler Pacifica (``get_pacifica_parameters``). m, rad, s."""

    length: float = 5.176
    width: float = 2.297
    rear_to_center: float = 1.461
    wheel_base: float = 3.089
    max_steering: float = torch.pi / 3.0
    accel_time_constant: float = 0.2
    steering_time_constant: float = 0.05

    def __post_init__(self) -> None:
        if min(self.length, self.width, self.wheel_base, self.max_steering) <= 0:
            raise ValueError(f"invalid vehicle parameters {self}: sizes, wheel base and max steering must be > 0")
        if self.accel_time_constant < 0 or self.steering_time_constant < 0:
            raise ValueError(f"invalid vehicle parameters {self}: time constants must be >= 0")


PACIFICA = VehicleParameters()


@dataclass(frozen=True, eq=False)
class SimState:
    """Rear-axle state of ``B`` egos, scene frame. Every field is ``(B,)`` float64.

    Attributes:
        x, y: m, rear-axle position.
        heading: rad.
        velocity: m/s, longitudinal rear-axle speed (the bicycle has no lateral rear-axle speed).
        acceleration: m/s^2, longitudinal, after the actuator lag.
        steering: rad, front-wheel (tire) steering angle.
        yaw_rate: rad/s.
        steering_rate: rad/s, the lagged steering rate applied in the last step.
    """

    x: torch.Tensor
    y: torch.Tensor
    heading: torch.Tensor
    velocity: torch.Tensor
    acceleration: torch.Tensor
    steering: torch.Tensor
    yaw_rate: torch.Tensor
    steering_rate: torch.Tensor

    @classmethod
    def from_tensor(cls, values: torch.Tensor) -> SimState:
        """From ``(B, 7)`` columns :data:`STATE_COLUMNS` (steering rate 0)."""
        cols = values.to(torch.float64).unbind(-1)
        return cls(*cols, steering_rate=torch.zeros_like(cols[0]))

    def as_tensor(self) -> torch.Tensor:
        """``(B, 7)`` columns :data:`STATE_COLUMNS`."""
        return torch.stack([getattr(self, c) for c in STATE_COLUMNS], dim=-1)

    @property
    def batch_size(self) -> int:
        return int(self.x.shape[0])

    @property
    def pose(self) -> torch.Tensor:
        """``(B, 3)`` rear-axle ``[x, y, heading]``, m / rad."""
        return torch.stack([self.x, self.y, self.heading], dim=-1)

    def center(self, rear_to_center: float = PACIFICA.rear_to_center) -> torch.Tensor:
        """``(B, 2)`` box centre, m: ``rear_to_center`` ahead of the rear axle."""
        return torch.stack(
            [self.x + rear_to_center * torch.cos(self.heading), self.y + rear_to_center * torch.sin(self.heading)], -1
        )

    def replace(self, **changes: torch.Tensor) -> SimState:
        return replace(self, **changes)

    def where(self, keep: torch.Tensor, other: SimState) -> SimState:
        """Rows of ``self`` where ``keep`` ``(B,)`` is True, else rows of ``other``."""
        return SimState(
            **{k: torch.where(keep, getattr(self, k), getattr(other, k)) for k in self.__dataclass_fields__}
        )

    def index(self, rows: torch.Tensor | slice) -> SimState:
        """The sub-batch ``rows``."""
        return SimState(**{k: getattr(self, k)[rows] for k in self.__dataclass_fields__})

    def repeat_interleave(self, repeats: int) -> SimState:
        """Each row repeated ``repeats`` times (``(B * repeats,)``), e.g. one copy per proposal."""
        return SimState(**{k: getattr(self, k).repeat_interleave(repeats) for k in self.__dataclass_fields__})
