"""Heading-deviation weights and their softmax selection probabilities (paper Eqs. 2-3)."""

from __future__ import annotations

import math

import numpy as np

from surround_aug.geometry.se2 import wrap_angle


def heading_deviation(heading: np.ndarray, valid: np.ndarray | None = None) -> np.ndarray:
    """Sum of absolute heading changes ``h_i = sum_t |wrap(theta_t - theta_{t-1})|``.

    Args:
        heading: ``(A, T)`` rad, any frame (``h`` is invariant to a global rotation).
        valid: ``(A, T)`` bool; only pairs of consecutive valid steps count. All valid if None.

    Returns:
        ``(A,)`` float64, rad. Each difference is wrapped to ``[-pi, pi)``, so a vehicle
        crossing ``±pi`` scores its real turn, not ``2 pi``.
    """
    heading = np.asarray(heading, float)
    if heading.ndim != 2:
        raise ValueError(f"heading must be (A, T), got shape {heading.shape}")
    step = np.abs(wrap_angle(np.diff(heading, axis=1)))
    if valid is not None:
        valid = np.asarray(valid, bool)
        if valid.shape != heading.shape:
            raise ValueError(f"valid shape {valid.shape} does not match heading shape {heading.shape}")
        step = np.where(valid[:, 1:] & valid[:, :-1], step, 0.0)
    return step.sum(axis=1)


def selection_probabilities(h: np.ndarray, tau: float) -> np.ndarray:
    """Softmax ``p_tau(i) = exp(h_i / tau) / sum_j exp(h_j / tau)`` over ``(K,)`` weights.

    Numerically stable (the maximum is subtracted first). ``tau = math.inf`` gives the
    uniform distribution; ``tau = 0`` gives the argmax, ties sharing equally (the limit
    ``tau -> 0``). Returns ``(K,)`` float64 summing to 1 (empty for ``K = 0``).
    """
    h = np.asarray(h, float)
    if h.ndim != 1:
        raise ValueError(f"h must be (K,), got shape {h.shape}")
    if not np.isfinite(h).all():
        raise ValueError("heading deviations must be finite")
    tau = float(tau)
    if math.isnan(tau) or tau < 0.0:
        raise ValueError(f"tau must be >= 0 or math.inf, got {tau}")
    k = len(h)
    if k == 0:
        return np.zeros(0)
    if math.isinf(tau):
        return np.full(k, 1.0 / k)
    if tau == 0.0:
        top = h == h.max()
        return top / top.sum()
    z = (h - h.max()) / tau
    e = np.exp(z)
    return e / e.sum()
