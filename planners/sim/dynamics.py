"""Batched kinematic bicycle (nuPlan's ``KinematicBicycleModel``), a pure function of the state and command."""

from __future__ import annotations

import torch

from planners.sim.state import PACIFICA, SimState, VehicleParameters
from surround_aug.geometry.se2_torch import wrap_angle


def bicycle_step(
    state: SimState,
    accel_cmd: torch.Tensor,
    steering_rate_cmd: torch.Tensor,
    dt: float,
    vehicle: VehicleParameters = PACIFICA,
) -> SimState:
    """One step of the rear-axle kinematic bicycle with first-order actuator lags.

    Args:
        state: ``(B,)`` current state.
        accel_cmd: ``(B,)`` commanded longitudinal acceleration, m/s^2.
        steering_rate_cmd: ``(B,)`` commanded steering rate, rad/s.
        dt: step, s.

    Returns the next state. As nuPlan: lagged accel ``a' = a + dt/(dt + tau_a) (a_cmd - a)``, lagged steering
    ``delta' = delta + dt/(dt + tau_d) dt rate_cmd``; explicit Euler with the OLD ``v, psi, delta``; the steering is
    clipped to ``+-max_steering``; the yaw rate is recomputed from the new speed and steering. Reverse speeds are not
    clipped.
    """
    accel = state.acceleration + dt / (dt + vehicle.accel_time_constant) * (accel_cmd - state.acceleration)
    lagged_steering = state.steering + dt / (dt + vehicle.steering_time_constant) * (dt * steering_rate_cmd)
    steering_rate = (lagged_steering - state.steering) / dt
    v, psi, delta = state.velocity, state.heading, state.steering
    x = state.x + v * torch.cos(psi) * dt
    y = state.y + v * torch.sin(psi) * dt
    heading = wrap_angle(psi + v * torch.tan(delta) / vehicle.wheel_base * dt)
    velocity = v + accel * dt
    steering = torch.clamp(delta + steering_rate * dt, -vehicle.max_steering, vehicle.max_steering)
    yaw_rate = velocity * torch.tan(steering) / vehicle.wheel_base
    return SimState(
        x=x,
        y=y,
        heading=heading,
        velocity=velocity,
        acceleration=accel,
        steering=steering,
        yaw_rate=yaw_rate,
        steering_rate=steering_rate,
    )
