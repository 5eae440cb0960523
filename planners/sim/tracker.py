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
    # Curvature: A = diag(v) C, minimise ||A x - dpsi||^2 + x^T Q x. With kappa = C x / dt (the profile itself:
    # kappa_0 = x_0, kappa_k - kappa_{k-1} = dt x_k) the problem is ||dt v * kappa - dpsi||^2 + q0 kappa_0^2
    # + (q / dt^2) ||diff(kappa)||^2, whose normal equations are tridiagonal: solved in O(M) per row.
    q0, mu = config.initial_curvature_penalty, config.curvature_rate_penalty / dt**2
    vdt = velocity * dt
    neighbours = torch.full((m,), 2.0 * mu, dtype=poses.dtype, device=poses.device)
    neighbours[0] = neighbours[-1] = mu if m > 1 else 0.0
    neighbours[0] += q0
    diag = vdt * vdt + neighbours
    rhs = vdt * wrap_angle(diff[..., 2])
    curvature = _symmetric_tridiagonal_solve(diag, -mu, rhs)
    return ReferenceProfiles(velocity=velocity, curvature=curvature)


def _symmetric_tridiagonal_solve(diag: torch.Tensor, off: float, rhs: torch.Tensor) -> torch.Tensor:
    """Solve ``T x = rhs`` row-wise, ``T`` symmetric tridiagonal with diagonal ``diag (B, M)`` and constant
    off-diagonal ``off`` (Thomas algorithm; ``T`` is diagonally dominant here, so no pivoting is needed)."""
    m = diag.shape[1]
    c_prime, d_prime = [], []
    denom = diag[:, 0]
    c_prime.append(off / denom)
    d_prime.append(rhs[:, 0] / denom)
    for k in range(1, m):
        denom = diag[:, k] - off * c_prime[-1]
        c_prime.append(off / denom)
        d_prime.append((rhs[:, k] - off * d_prime[-1]) / denom)
    x = [d_prime[-1]]
    for k in range(m - 2, -1, -1):
        x.append(d_prime[k] - c_prime[k] * x[-1])
    return torch.stack(x[::-1], -1)


@lru_cache(maxsize=32)
def _lateral_constants(h: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Constants of the closed-form lateral LQR over ``h`` steps with speeds ``v_k = v0 + alpha k``.

    Returns ``quad (2, 3)``: rows = the quadratic forms ``speeds^T G speeds`` of ``G = U`` and ``G = diag(k) U``
    (``U`` strictly upper-triangular ones) as coefficients of ``[v0^2, v0 alpha, alpha^2]``; ``lin (2,)`` =
    ``[sum k, sum k^2]``; ``weights (h, 5)`` = the curvature moments' weights ``[1, k, u0, u1 + k u0, k u1]`` with
    ``u0_k = h - 1 - k`` and ``u1_k = sum_{i > k} i`` (see :func:`lqr_commands`).
    """
    k = np.arange(h, dtype=np.float64)
    one = np.ones(h)
    upper = np.triu(np.ones((h, h)), 1)
    quad = np.asarray([[one @ g @ one, one @ g @ k + k @ g @ one, k @ g @ k] for g in (upper, np.diag(k) @ upper)])
    u0 = h - 1 - k
    u1 = upper @ k
    weights = np.stack([one, k, u0, u1 + k * u0, k * u1], -1)
    return quad, np.asarray([k.sum(), (k * k).sum()]), weights


def curvature_moments(profiles: ReferenceProfiles, steps: int = 1, config: LQRConfig = DEFAULT_LQR) -> torch.Tensor:
    """``(B, steps, 5)`` moments of the curvature look-ahead window of each trajectory step ``0 .. steps - 1``.

    Window ``j`` = curvatures at ``j .. j + H - 1`` (held at the last value past the end); precomputing them once per
    tracked plan makes each :func:`lqr_commands` call O(B).
    """
    m, h = profiles.curvature.shape[1], config.tracking_horizon
    idx = torch.clamp(
        torch.arange(steps, device=profiles.curvature.device)[:, None]
        + torch.arange(h, device=profiles.curvature.device),
        max=m - 1,
    )
    weights = torch.as_tensor(_lateral_constants(h)[2], dtype=profiles.curvature.dtype, device=idx.device)
    return profiles.curvature[:, idx] @ weights


def lqr_commands(
    state: SimState,
    poses: torch.Tensor,
    profiles: ReferenceProfiles,
    step: int = 0,
    config: LQRConfig = DEFAULT_LQR,
    vehicle: VehicleParameters = PACIFICA,
    moments: torch.Tensor | None = None,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Commands ``(accel (B,) m/s^2, steering rate (B,) rad/s)`` to track ``poses`` ``(B, N, 3)``.

    ``step`` is the index of the current time in the trajectory (0 in closed loop; ``k`` when one plan is tracked
    for several steps, as in PDM's proposal rollouts). Profile look-ups past the end hold the last value (np.interp).
    ``moments`` ``(B, 5)``: this step's row of :func:`curvature_moments` (computed here when None).
    """
    n, m, h, dt = poses.shape[1], profiles.velocity.shape[1], config.tracking_horizon, config.discretization_time
    ref = poses[:, min(step, n - 1)]
    dx, dy = state.x - ref[:, 0], state.y - ref[:, 1]
    sin_r, cos_r = torch.sin(ref[:, 2]), torch.cos(ref[:, 2])
    lateral_error = -dx * sin_r + dy * cos_r
    heading_error = wrap_angle(state.heading - ref[:, 2])
    v0 = state.velocity
    v_ref = profiles.velocity[:, min(step + h, m - 1)]
    if moments is None:
        moments = curvature_moments(
            ReferenceProfiles(profiles.velocity, profiles.curvature[:, min(step, m - 1) :]), 1, config
        )[:, 0]

    # Longitudinal: v_N = v_0 + (H dt) a.
    b_lon = h * dt
    gain = b_lon * config.q_longitudinal / (b_lon * config.q_longitudinal * b_lon + config.r_longitudinal)
    accel = -gain * (v0 - v_ref)

    # Lateral: the H error-dynamics steps A_k = I + a_k e01 + b_k e12 (a_k = v_k dt, b_k = v_k dt / L, speeds
    # v_k = v0 + alpha k with alpha = accel dt) compose in closed form (unipotent upper-triangular products):
    # x_H = A x_0 + B u + g. Every sum over the steps is a polynomial in (v0, alpha) (constants in
    # _lateral_constants) or a moment of the curvature window (curvature_moments).
    quad, lin, _ = _lateral_constants(h)
    alpha = accel * dt
    mono = torch.stack([v0 * v0, v0 * alpha, alpha * alpha], -1)  # (B, 3)
    quad_t = torch.as_tensor(quad, dtype=poses.dtype, device=poses.device)
    upper_form, weighted_form = (mono @ quad_t.T).unbind(-1)
    wb = vehicle.wheel_base
    a01 = dt * (h * v0 + lin[0] * alpha)
    a12 = a01 / wb
    a02 = dt * dt / wb * upper_form
    b_vec = (
        torch.stack(
            [dt * dt / wb * weighted_form, dt / wb * (lin[0] * v0 + lin[1] * alpha), torch.full_like(v0, float(h))], -1
        )
        * dt
    )
    mo = moments.unbind(-1)
    g1 = -dt * (v0 * mo[0] + alpha * mo[1])
    g0 = -dt * dt * (v0 * v0 * mo[2] + v0 * alpha * mo[3] + alpha * alpha * mo[4])
    e0 = lateral_error + a01 * heading_error + a02 * state.steering + g0
    e1 = wrap_angle(heading_error + a12 * state.steering + g1)
    e2 = wrap_angle(state.steering)
    q0, q1, q2 = config.q_lateral
    bq0, bq1, bq2 = b_vec[:, 0] * q0, b_vec[:, 1] * q1, b_vec[:, 2] * q2
    steering_rate = -(bq0 * e0 + bq1 * e1 + bq2 * e2) / (
        bq0 * b_vec[:, 0] + bq1 * b_vec[:, 1] + bq2 * b_vec[:, 2] + config.r_lateral
    )

    stop = (v_ref <= config.stopping_velocity) & (v0 <= config.stopping_velocity)
    accel = torch.where(stop, -config.stopping_gain * (v0 - v_ref), accel)
    steering_rate = torch.where(stop, torch.zeros_like(steering_rate), steering_rate)
    return accel, steering_rate


def track(
    state: SimState,
    poses: torch.Tensor,
    config: LQRConfig = DEFAULT_LQR,
    vehicle: VehicleParameters = PACIFICA,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Closed-loop use: fit the profiles of ``poses`` ``(B, N, 3)`` and return the commands at its pose 0."""
    return lqr_commands(state, poses, reference_profiles(poses, config), 0, config, vehicle)
