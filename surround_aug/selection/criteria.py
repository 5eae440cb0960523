"""Selection weights beyond the paper's heading deviation (its Sec. III.C names jerk and
interaction as candidates; we implement both so they can be compared side by side).

Every weight is a pure function of the history arrays ``t in 0..T_H-1``, vectorized
over agents and steps, and feeds the same softmax ``p = softmax(w / tau)``: ``tau`` is
in the weight's own units, given in each docstring.
"""

from __future__ import annotations

from typing import Literal

import numpy as np

from surround_aug.selection.filters import comfort_signals, in_lane_ttc
from surround_aug.selection.weights import heading_deviation

#: Names accepted by :func:`selection_weight`.
WEIGHTS = ("heading_deviation", "jerk", "interaction")
WeightName = Literal["heading_deviation", "jerk", "interaction"]

#: Interaction weight: distance scale of the proximity kernel (m) and the TTC exposure horizon (s).
PROXIMITY_SCALE = 10.0
TTC_EXPOSURE_HORIZON = 3.0


def jerk_weight(velocity: np.ndarray, heading: np.ndarray, dt: float, valid: np.ndarray) -> np.ndarray:
    """Total variation of the smoothed longitudinal acceleration, ``sum_t |j_lon(t)| dt``: ``(A,)`` m/s^2.

    ``velocity (A, T, 2)`` m/s and ``heading (A, T)`` rad in one frame, ``valid (A, T)``.
    Uses the same Savitzky-Golay signals as the comfort filter; invalid steps add nothing.
    A car that brakes and accelerates scores high, a cruising one near 0.
    """
    signals = comfort_signals(np.where(valid[..., None], velocity, 0.0), np.where(valid, heading, 0.0), dt)
    return (np.abs(signals["lon_jerk"]) * valid).sum(axis=1) * dt


def interaction_weight(
    position: np.ndarray,
    heading: np.ndarray,
    velocity: np.ndarray,
    size: np.ndarray,
    valid: np.ndarray,
    dt: float,
    *,
    rows: np.ndarray,
    proximity_scale: float = PROXIMITY_SCALE,
    ttc_horizon: float = TTC_EXPOSURE_HORIZON,
) -> np.ndarray:
    """Interaction exposure of agents ``rows``: ``(R,)`` s.

    ``sum_t dt * (sum_{j != i} exp(-d_ij(t) / proximity_scale) + 1{ttc_i(t) < ttc_horizon})``:
    time spent close to others (each neighbour at distance 0 counts 1, at 10 m 0.37) plus
    time with a closing in-lane leader under ``ttc_horizon`` (the paper's in-lane TTC).
    Arrays are ``(A, T, ...)`` in one frame; only pairs valid at a step count.
    """
    rows = np.asarray(rows, np.int64)
    d = np.linalg.norm(position[None] - position[rows][:, None], axis=-1)  # (R, A, T)
    pair = valid[rows][:, None] & valid[None]
    pair &= rows[:, None, None] != np.arange(len(valid))[None, :, None]
    proximity = np.where(pair, np.exp(-d / proximity_scale), 0.0).sum(axis=1)  # (R, T)
    ttc = in_lane_ttc(position, heading, velocity, size, valid, rows=rows)
    return (proximity + (ttc < ttc_horizon)).sum(axis=1) * dt


def selection_weight(
    name: WeightName,
    position: np.ndarray,
    heading: np.ndarray,
    velocity: np.ndarray,
    size: np.ndarray,
    valid: np.ndarray,
    dt: float,
    rows: np.ndarray,
) -> np.ndarray:
    """The weight ``name`` of agents ``rows`` over the given history arrays: ``(R,)``."""
    rows = np.asarray(rows, np.int64)
    if name == "heading_deviation":
        return heading_deviation(np.where(valid[rows], heading[rows], 0.0), valid[rows])
    if name == "jerk":
        return jerk_weight(velocity[rows], heading[rows], dt, valid[rows])
    if name == "interaction":
        return interaction_weight(position, heading, velocity, size, valid, dt, rows=rows)
    raise ValueError(f"unknown selection weight {name!r}; expected one of {WEIGHTS}")
