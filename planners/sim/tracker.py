"""Batched LQR trajectory tracker (nuPlan's ``LQRTracker``), pure functions on torch tensors.

Two decoupled one-step LQR problems: longitudinal on the speed, lateral on ``[lateral error, heading error,
steering]``. The reference speed and curvature come from a regularised least-squares fit of the planned poses
(``tracker_utils.get_velocity_curvature_profiles_with_derivatives_from_poses``).

Input convention: a planned trajectory is ``(B, N, 3)`` float64 ``[x, y, heading]`` of the REAR AXLE in the scene
frame, pose ``i`` at ``t_now + i * dt`` (pose 0 is the reference at the current time; ``N >= 2``).
"""

from __future__ import annotations

from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import torch

from planners.sim.state import PACIFICA, SimState, VehicleParameters
from surround_aug.geometry.se2_torch import wrap_angle


@dataclass(frozen=True)
class LQRConfig:
    """nuPlan's ``lqr_tracker.yaml``. Weights are dimensionless; times in s; speeds in m/s."""

    q_longitudinal: float = 10.0
    r_longitudinal: float = 1.0
    q_lateral: tuple[float, float, float] = (1.0, 10.0, 0.0)
    r_lateral: float = 1.0
    discretization_time: float = 0.1
    tracking_horizon: int = 10
    jerk_penalty: float = 1e-4
    curvature_rate_penalty: float = 1e-2
    initial_curvature_penalty: float = 1e-10
    stopping_gain: float = 0.5
    stopping_velocity: float = 0.2

    def __post_init__(self) -> None:
        if self.discretization_time <= 0 or self.tracking_horizon < 1:
            raise ValueError(f"invalid LQR config {self}: discretization_time > 0 and tracking_horizon >= 1 needed")
        if self.jerk_penalty <= 0 or self.curvature_rate_penalty <= 0 or self.initial_curvature_penalty <= 0:
            raise ValueError(f"invalid LQR config {self}: the regularisation penalties must be > 0")


#: nuPlan's default tracker settings.
DEFAULT_LQR = LQRConfig()


@dataclass(frozen=True, eq=False)
class ReferenceProfiles:
    """Fitted profiles of a planned trajectory, one value per displacement (``M = N - 1``).

    Attributes:
        velocity: ``(B, M)`` float64, m/s, at ``t_now + i * dt``.
        curvature: ``(B, M)`` float64, 1/m.
    """

    velocity: torch.Tensor
    curvature: torch.Tensor


@lru_cache(maxsize=32)
def _integration_matrix(m: int, dt: float) -> np.ndarray:
    """``C (M, M)``: profile value ``k`` = ``(C @ [x0, d_0 .. d_{M-2}])_k / dt`` (initial value + integrated rates)."""
    c = np.tril(np.ones((m, m))) * dt * dt
    c[:, 0] = dt
    return c


@lru_cache(maxsize=32)
def _velocity_fit_operator(m: int, dt: float, jerk_penalty: float) -> np.ndarray:
    """``(M, M)`` linear map from the along-heading displacements to the fitted velocity profile.

    nuPlan's system ``A`` has rows ``cos(h_k) C_k`` and ``sin(h_k) C_k``, so ``A^T A = C^T C`` and
    ``A^T y = C^T p`` with ``p_k = cos(h_k) dx_k + sin(h_k) dy_k``: the fit is one fixed matrix for all batches.
    """
    c = _integration_matrix(m, dt)
    diff = np.zeros((max(m - 2, 0), m))
    idx = np.arange(max(m - 2, 0))
    diff[idx, idx + 1], diff[idx, idx + 2] = -1.0, 1.0
    solution = np.linalg.pinv(c.T @ c + jerk_penalty * diff.T @ diff) @ c.T
    return (c / dt) @ solution


def reference_profiles(poses: torch.Tensor, config: LQRConfig = DEFAULT_LQR) -> ReferenceProfiles:
    """Velocity and curvature profiles ``(B, N - 1)`` of planned poses ``(B, N, 3)`` (module docstring)."""
    if poses.ndim != 3 or poses.shape[-1] != 3 or poses.shape[1] < 2:
        raise ValueError(f"planned trajectory must be (B, N >= 2, 3), got {tuple(poses.shape)}")
    dt = config.discretization_time
    m = poses.shape[1] - 1
    diff = poses[:, 1:] - poses[:, :-1]
    heading = poses[:, :-1, 2]
    along = torch.cos(heading) * diff[..., 0] + torch.sin(heading) * diff[..., 1]  # (B, M)
    operator = torch.as_tensor(
        _velocity_fit_operator(m, dt, config.jerk_penalty), dtype=poses.dtype, device=poses.device
    )
    velocity = along @ operator.T
    # Curvature: A = diag(v) C, minimise ||A x - dpsi||^2 + x^T Q x.
    c = torch.as_tensor(_integration_matrix(m, dt), dtype=poses.dtype, device=poses.device)
    a = velocity.unsqueeze(-1) * c  # (B, M, M)
    q = torch.full((m,), config.curvature_rate_penalty, dtype=poses.dtype, device=poses.device)
    q[0] = config.initial_curvature_penalty
    lhs = a.transpose(1, 2) @ a + torch.diag(q)
    rhs = a.transpose(1, 2) @ wrap_angle(diff[..., 2]).unsqueeze(-1)
    solution = torch.linalg.solve(lhs, rhs).squeeze(-1)
    curvature = solution @ (c / dt).T
    return ReferenceProfiles(velocity=velocity, curvature=curvature)


def lqr_commands(
    state: SimState,
    poses: torch.Tensor,
    profiles: ReferenceProfiles,
    step: int = 0,
    config: LQRConfig = DEFAULT_LQR,
    vehicle: VehicleParameters = PACIFICA,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Commands ``(accel (B,) m/s^2, steering rate (B,) rad/s)`` to track ``poses`` ``(B, N, 3)``.

    ``step`` is the index of the current time in the trajectory (0 in closed loop; ``k`` when one plan is tracked
    for several steps, as in PDM's proposal rollouts). Profile look-ups past the end hold the last value (np.interp).
    """
    n, m, h, dt = poses.shape[1], profiles.velocity.shape[1], config.tracking_horizon, config.discretization_time
    ref = poses[:, min(step, n - 1)]
    dx, dy = state.x - ref[:, 0], state.y - ref[:, 1]
    lateral_error = -dx * torch.sin(ref[:, 2]) + dy * torch.cos(ref[:, 2])
    heading_error = wrap_angle(state.heading - ref[:, 2])
    v0 = state.velocity
    v_ref = profiles.velocity[:, min(step + h, m - 1)]
    idx = torch.clamp(torch.arange(step, step + h, device=poses.device), max=m - 1)
    curvature = profiles.curvature[:, idx]  # (B, H)

    # Longitudinal: v_N = v_0 + (H dt) a.
    b_lon = h * dt
    gain = b_lon * config.q_longitudinal / (b_lon * config.q_longitudinal * b_lon + config.r_longitudinal)
    accel = -gain * (v0 - v_ref)

    # Lateral: the H error-dynamics steps A_k = I + a_k e01 + b_k e12 (a_k = v_k dt, b_k = v_k dt / L) compose in
    # closed form (unipotent upper-triangular products), x_H = A x_0 + B u + g, with suffix sums over the steps.
    speeds = v0.unsqueeze(-1) + accel.unsqueeze(-1) * dt * torch.arange(h, dtype=poses.dtype, device=poses.device)
    a_k = speeds * dt
    b_k = speeds * dt / vehicle.wheel_base
    c_k = -speeds * curvature * dt  # affine heading-error term of each step
    after_a = _suffix_sum(a_k)  # sum_{i > k} a_i
    after_b = _suffix_sum(b_k)
    after_ab = _suffix_sum(b_k * after_a)  # sum_{i > j > k} a_i b_j
    a01, a12 = a_k.sum(-1), b_k.sum(-1)
    a02 = (b_k * after_a).sum(-1)
    b_vec = torch.stack([after_ab.sum(-1), after_b.sum(-1), torch.full_like(a01, float(h))], -1) * dt
    g0, g1 = (c_k * after_a).sum(-1), c_k.sum(-1)
    e0 = lateral_error + a01 * heading_error + a02 * state.steering + g0
    e1 = wrap_angle(heading_error + a12 * state.steering + g1)
    e2 = wrap_angle(state.steering)
    err = torch.stack([e0, e1, e2], -1)
    q = torch.tensor(config.q_lateral, dtype=poses.dtype, device=poses.device)
    steering_rate = -((b_vec * q * err).sum(-1)) / ((b_vec * q * b_vec).sum(-1) + config.r_lateral)

    stop = (v_ref <= config.stopping_velocity) & (v0 <= config.stopping_velocity)
    accel = torch.where(stop, -config.stopping_gain * (v0 - v_ref), accel)
    steering_rate = torch.where(stop, torch.zeros_like(steering_rate), steering_rate)
    return accel, steering_rate


def _suffix_sum(x: torch.Tensor) -> torch.Tensor:
    """``(B, H)``: entry ``k`` is ``sum_{i > k} x_i``."""
    return x.sum(-1, keepdim=True) - torch.cumsum(x, -1)


def track(
    state: SimState,
    poses: torch.Tensor,
    config: LQRConfig = DEFAULT_LQR,
    vehicle: VehicleParameters = PACIFICA,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Closed-loop use: fit the profiles of ``poses`` ``(B, N, 3)`` and return the commands at its pose 0."""
    return lqr_commands(state, poses, reference_profiles(poses, config), 0, config, vehicle)
