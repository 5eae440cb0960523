"""Driving-agent filters (paper Sec. III.C): displacement, comfort violations, in-lane TTC violations.

All kernels are pure and vectorized over agents and steps. They take the history
arrays ``t in 0..T_H-1`` of the agents they score, in one frame (any frame: every
statistic is invariant to a rigid motion of the whole scene).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import lru_cache
from typing import Literal

import numpy as np
from scipy.signal import savgol_filter

#: Filter names of the paper's set F.
FILTER_NAMES = frozenset({"disp", "comf", "ttc"})

#: nuPlan's ``ego_is_comfortable`` bounds (strict: a value on the bound violates it).
LON_ACCEL_BOUNDS = (-4.05, 2.40)  # m/s^2
MAX_ABS_LAT_ACCEL = 4.89  # m/s^2
MAX_ABS_JERK = 8.37  # m/s^3, derivative of the acceleration magnitude
MAX_ABS_LON_JERK = 4.13  # m/s^3
MAX_ABS_YAW_RATE = 0.95  # rad/s
MAX_ABS_YAW_ACCEL = 1.93  # rad/s^2

#: nuPlan's Savitzky-Golay windows (window, polyorder), shrunk to the series length.
ACCEL_SMOOTHING = (8, 2)
JERK_SMOOTHING = (15, 2)
YAW_RATE_SMOOTHING = (5, 2)
YAW_ACCEL_SMOOTHING = (5, 3)
#: The fewest steps the comfort signals are defined on (yaw accel fits a cubic).
MIN_COMFORT_STEPS = 4

#: Names of the six comfort signals, in the order of :func:`comfort_exceedances`' last axis.
COMFORT_SIGNALS = ("lon_accel", "lat_accel", "jerk", "lon_jerk", "yaw_rate", "yaw_accel")


@dataclass(frozen=True)
class FilterConfig:
    """Active filters ``F`` and their thresholds (paper Eq. 7; the ablation uses 3 m, 5, 0).

    Attributes:
        enabled: subset of ``{"disp", "comf", "ttc"}``.
        d_min: m, keep agents with displacement ``d_i >= d_min``.
        k_comf: keep agents with ``V_comf <= k_comf``.
        k_ttc: keep agents with ``V_ttc <= k_ttc``.
        comfort_mode: ``"any"`` (nuPlan's sense: a step violates if any bound is exceeded) or
            ``"all"`` (the paper's literal ∧: only if all six are exceeded at once).
        ttc_threshold: s, a step violates when the in-lane TTC is below it (nuPlan's 0.95 s).
    """

    enabled: frozenset[str] = field(default_factory=frozenset)
    d_min: float = 3.0
    k_comf: int = 5
    k_ttc: int = 0
    comfort_mode: Literal["any", "all"] = "any"
    ttc_threshold: float = 0.95

    def __post_init__(self) -> None:
        object.__setattr__(self, "enabled", frozenset(self.enabled))
        unknown = self.enabled - FILTER_NAMES
        if unknown:
            raise ValueError(f"unknown filter(s) {sorted(unknown)}; choose from {sorted(FILTER_NAMES)}")
        if self.comfort_mode not in ("any", "all"):
            raise ValueError(f"comfort_mode must be 'any' or 'all', got {self.comfort_mode!r}")
        if not (np.isfinite(self.d_min) and self.d_min >= 0):
            raise ValueError(f"d_min must be a non-negative number of metres, got {self.d_min}")
        if self.k_comf < 0 or self.k_ttc < 0:
            raise ValueError(f"k_comf and k_ttc must be >= 0, got {self.k_comf}, {self.k_ttc}")
        if not self.ttc_threshold > 0:
            raise ValueError(f"ttc_threshold must be > 0 s, got {self.ttc_threshold}")

    @classmethod
    def parse(cls, spec: str, **thresholds) -> FilterConfig:
        """``FilterConfig.parse("disp,ttc", d_min=3.0)`` (names case-insensitive); ``""`` or ``"none"`` enables none."""
        names = [s.strip().lower() for s in spec.split(",") if s.strip() and s.strip().lower() != "none"]
        return cls(enabled=frozenset(names), **thresholds)

    def failing(self, displacement: np.ndarray, comfort: np.ndarray, ttc: np.ndarray) -> dict[str, np.ndarray]:
        """``{filter name: (K,) bool}``: the agents each active filter removes (an agent may fail several)."""
        fails = {
            "disp": np.asarray(displacement) < self.d_min,
            "comf": np.asarray(comfort) > self.k_comf,
            "ttc": np.asarray(ttc) > self.k_ttc,
        }
        return {name: fails[name] for name in ("disp", "comf", "ttc") if name in self.enabled}

    def passes(self, displacement: np.ndarray, comfort: np.ndarray, ttc: np.ndarray) -> np.ndarray:
        """``(K,)`` bool: the agents kept by the active filters (all True when none is enabled)."""
        keep = np.ones(np.shape(displacement), bool)
        for fails in self.failing(displacement, comfort, ttc).values():
            keep &= ~fails
        return keep


def displacement(position: np.ndarray) -> np.ndarray:
    """``d_i = ||p_i(T_H - 1) - p_i(0)||``: ``(A, T, 2)`` m -> ``(A,)`` m."""
    position = np.asarray(position, float)
    return np.linalg.norm(position[:, -1] - position[:, 0], axis=-1)


@lru_cache(maxsize=256)
def _savgol_matrix(length: int, window: int, poly: int, deriv: int, delta: float) -> np.ndarray:
    """The Savitzky-Golay filter of a ``length``-step series as a ``(length, length)`` linear map.

    scipy's filter (mode ``interp``, nuPlan's default) is linear in its input, edges
    included, so filtering the identity gives its matrix once; applying it is then a
    single matmul over every agent instead of scipy's per-row edge polyfits.
    """
    w = min(window, length)
    eye = np.eye(length)
    return savgol_filter(eye, window_length=w, polyorder=min(poly, w - 1), deriv=deriv, delta=delta, axis=0)


def _savgol(x: np.ndarray, window: int, poly: int, deriv: int = 0, delta: float = 1.0) -> np.ndarray:
    """nuPlan's smoothing along the last axis, the window shrunk to the series length (exactly scipy's)."""
    return x @ _savgol_matrix(x.shape[-1], window, poly, deriv, float(delta)).T


def comfort_signals(velocity: np.ndarray, heading: np.ndarray, dt: float) -> dict[str, np.ndarray]:
    """nuPlan's six comfort signals, each ``(A, T)``, in the agent's heading frame.

    The acceleration is the time derivative of the velocity (second-order finite
    differences), rotated into the heading frame at each step, so that the lateral
    component is the centripetal ``v * yaw_rate``. Then, as nuPlan's
    ``state_extractors``: accelerations (x, y and magnitude) are Savitzky-Golay
    smoothed (window 8, order 2); jerks are SG derivatives (15, 2) of the smoothed
    accelerations; yaw rate and yaw acceleration are SG derivatives (5, 2) and (5, 3)
    of the unwrapped heading. Windows shrink to the series length.

    Args:
        velocity: ``(A, T, 2)`` m/s, same frame as ``heading``.
        heading: ``(A, T)`` rad.
        dt: s, step length.

    Returns:
        ``{"lon_accel", "lat_accel"}`` m/s^2, ``{"jerk", "lon_jerk"}`` m/s^3, ``"yaw_rate"`` rad/s,
        ``"yaw_accel"`` rad/s^2.
    """
    velocity = np.asarray(velocity, float)
    heading = np.asarray(heading, float)
    t = heading.shape[-1]
    if t < MIN_COMFORT_STEPS:
        raise ValueError(f"comfort signals need at least {MIN_COMFORT_STEPS} steps, got {t}")
    accel = np.gradient(velocity, dt, axis=1, edge_order=2)
    c, s = np.cos(heading), np.sin(heading)
    lon_raw = c * accel[..., 0] + s * accel[..., 1]
    lat_raw = -s * accel[..., 0] + c * accel[..., 1]
    mag_raw = np.linalg.norm(accel, axis=-1)
    lon, lat, mag = (_savgol(x, *ACCEL_SMOOTHING) for x in (lon_raw, lat_raw, mag_raw))
    yaw = np.unwrap(heading, axis=-1)
    return {
        "lon_accel": lon,
        "lat_accel": lat,
        "jerk": _savgol(mag, *JERK_SMOOTHING, deriv=1, delta=dt),
        "lon_jerk": _savgol(lon, *JERK_SMOOTHING, deriv=1, delta=dt),
        "yaw_rate": _savgol(yaw, *YAW_RATE_SMOOTHING, deriv=1, delta=dt),
        "yaw_accel": _savgol(yaw, *YAW_ACCEL_SMOOTHING, deriv=2, delta=dt),
    }


def comfort_exceedances(signals: dict[str, np.ndarray]) -> np.ndarray:
    """``(A, T, 6)`` bool: each signal of :data:`COMFORT_SIGNALS` outside nuPlan's strict bound."""
    r = lambda x: np.round(x, 8)  # noqa: E731 - nuPlan rounds every signal to 8 decimals
    lon = r(signals["lon_accel"])
    return np.stack(
        [
            (lon <= LON_ACCEL_BOUNDS[0]) | (lon >= LON_ACCEL_BOUNDS[1]),
            np.abs(r(signals["lat_accel"])) >= MAX_ABS_LAT_ACCEL,
            np.abs(r(signals["jerk"])) >= MAX_ABS_JERK,
            np.abs(r(signals["lon_jerk"])) >= MAX_ABS_LON_JERK,
            np.abs(r(signals["yaw_rate"])) >= MAX_ABS_YAW_RATE,
            np.abs(r(signals["yaw_accel"])) >= MAX_ABS_YAW_ACCEL,
        ],
        axis=-1,
    )


def comfort_step_violations(exceedances: np.ndarray, mode: Literal["any", "all"] = "any") -> np.ndarray:
    """``(A, T)`` bool ``v_comf(t)`` from ``(A, T, 6)`` exceedances: any bound (nuPlan) or all (paper's ∧)."""
    if mode == "any":
        return exceedances.any(axis=-1)
    if mode == "all":
        return exceedances.all(axis=-1)
    raise ValueError(f"comfort mode must be 'any' or 'all', got {mode!r}")


def comfort_violations(
    velocity: np.ndarray,
    heading: np.ndarray,
    dt: float,
    *,
    mode: Literal["any", "all"] = "any",
    valid: np.ndarray | None = None,
) -> np.ndarray:
    """``V_comf = sum_t v_comf(t)``: ``(A, T, 2)`` m/s and ``(A, T)`` rad -> ``(A,)`` int64.

    ``valid`` ``(A, T)`` bool masks the steps that count (the signals are computed on
    the whole series, invalid steps zero-filled; callers pass fully observed agents).
    """
    valid_ = np.ones(np.shape(heading), bool) if valid is None else np.asarray(valid, bool)
    velocity = np.where(valid_[..., None], velocity, 0.0)
    heading = np.where(valid_, heading, 0.0)
    steps = comfort_step_violations(comfort_exceedances(comfort_signals(velocity, heading, dt)), mode)
    return (steps & valid_).sum(axis=1).astype(np.int64)


def in_lane_ttc(
    position: np.ndarray,
    heading: np.ndarray,
    velocity: np.ndarray,
    size: np.ndarray,
    valid: np.ndarray,
    *,
    rows: np.ndarray | None = None,
    eps: float = 1e-6,
) -> np.ndarray:
    """In-lane longitudinal TTC ``min_j ttc_ij(t)`` of agents ``rows`` against every other agent.

    Each valid ``j`` is expressed in ``i``'s heading frame; it counts only when ahead
    (longitudinal offset > 0) and laterally overlapping (``|lateral| < (w_i + w_j) / 2``).
    ``g0 = longitudinal - (l_i + l_j) / 2`` (front bumper of i to rear bumper of j),
    ``Δu = u_i - u_j`` with both speeds projected on i's heading; ``ttc = g0 / max(eps, Δu)``
    if ``g0 > 0`` and ``Δu > 0``, else inf.

    Args:
        position: ``(A, T, 2)`` m; heading ``(A, T)`` rad; velocity ``(A, T, 2)`` m/s; size
            ``(A, T, 2)`` m (length, width); valid ``(A, T)`` bool. One frame.
        rows: ``(R,)`` int agents to score (default: all).

    Returns:
        ``(R, T)`` float64, s; inf where no agent is ahead and closing, or ``i`` is invalid.
    """
    valid = np.asarray(valid, bool)
    rows = np.arange(len(valid)) if rows is None else np.asarray(rows, np.int64)
    # Only agents valid at some step can be a j; scoring the rest is wasted work (exactly the same result).
    present = np.flatnonzero(valid.any(axis=1) | np.isin(np.arange(len(valid)), rows))
    valid = valid[present]
    rows = np.searchsorted(present, rows)
    pos = np.where(valid[..., None], position[present], 0.0)
    vel = np.where(valid[..., None], velocity[present], 0.0)
    yaw = np.where(valid, heading[present], 0.0)
    dims = np.where(valid[..., None], size[present], 0.0)
    e = np.stack([np.cos(yaw[rows]), np.sin(yaw[rows])], -1)  # (R, T, 2) heading of i
    n = np.stack([-e[..., 1], e[..., 0]], -1)  # (R, T, 2) left normal of i
    d = pos[None] - pos[rows][:, None]  # (R, A, T, 2) j relative to i
    lon = np.einsum("rajk,rjk->raj", d, e)
    lat = np.einsum("rajk,rjk->raj", d, n)
    u_i = np.einsum("rjk,rjk->rj", vel[rows], e)[:, None]  # (R, 1, T)
    u_j = np.einsum("ajk,rjk->raj", vel, e)  # (R, A, T)
    half_len = 0.5 * (dims[rows][:, None, :, 0] + dims[None, :, :, 0])
    half_wid = 0.5 * (dims[rows][:, None, :, 1] + dims[None, :, :, 1])
    g0 = lon - half_len
    du = u_i - u_j
    other = rows[:, None] != np.arange(len(valid))[None]  # (R, A)
    pair = valid[rows][:, None] & valid[None] & other[..., None]
    hit = pair & (lon > 0) & (np.abs(lat) < half_wid) & (g0 > 0) & (du > 0)
    ttc = np.where(hit, g0 / np.maximum(eps, du), np.inf)
    return ttc.min(axis=1, initial=np.inf)


def ttc_violations(
    position: np.ndarray,
    heading: np.ndarray,
    velocity: np.ndarray,
    size: np.ndarray,
    valid: np.ndarray,
    *,
    rows: np.ndarray | None = None,
    threshold: float = 0.95,
    eps: float = 1e-6,
) -> np.ndarray:
    """``V_ttc = sum_t 1{min_j ttc_ij(t) < threshold}`` for agents ``rows``: ``(R,)`` int64. See :func:`in_lane_ttc`."""
    ttc = in_lane_ttc(position, heading, velocity, size, valid, rows=rows, eps=eps)
    return (ttc < threshold).sum(axis=1).astype(np.int64)
