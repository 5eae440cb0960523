"""The ego's current state as PLUTO's feature builder derives it from a log (spec §1.2).

``[x, y, yaw, v, a, steering, yaw_rate]``: box-centre position (m) and heading
(rad) at the current step in the tracks' frame, speed along the heading (m/s),
acceleration from consecutive speeds (m/s²), and steering angle / yaw rate from
consecutive headings. Both are 0 when the vehicle is almost still.
"""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.geometry.se2 import wrap_angle

#: Wheel base used to turn a yaw rate into a steering angle (m), PLUTO's value.
WHEEL_BASE = 3.089
#: |yaw rate| clip (rad/s).
MAX_YAW_RATE = 0.95
#: |steering angle| clip (rad).
MAX_STEERING = 2.0 * np.pi / 3.0
#: Below this speed (m/s) steering and yaw rate are set to 0: headings are unreliable.
MIN_SPEED = 0.2


def ego_current_states(tracks: AgentTracks, rows: np.ndarray, current: int, dt: float) -> np.ndarray:
    """``(R, 7)`` float64 current states ``[x, y, yaw, v, a, steering, yaw_rate]`` of ``rows`` ``(R,)``.

    Differences use step ``current - 1``; where it does not exist or is not
    valid, acceleration, steering and yaw rate are 0. ``dt`` in s.
    """
    rows = np.asarray(rows, np.int64)
    if not 0 <= current < tracks.num_steps:
        raise ValueError(f"current step {current} is outside the tracks' {tracks.num_steps} steps")
    if dt <= 0:
        raise ValueError(f"dt must be positive, got {dt}")
    pos = tracks.position[rows, current]
    yaw = tracks.heading[rows, current]
    vel = tracks.velocity[rows, current]
    v = vel[:, 0] * np.cos(yaw) + vel[:, 1] * np.sin(yaw)
    out = np.zeros((len(rows), 7))
    out[:, 0:2] = pos
    out[:, 2] = yaw
    out[:, 3] = v
    if current == 0:
        return out
    prev_yaw = tracks.heading[rows, current - 1]
    prev_vel = tracks.velocity[rows, current - 1]
    v_prev = prev_vel[:, 0] * np.cos(prev_yaw) + prev_vel[:, 1] * np.sin(prev_yaw)
    has_prev = tracks.valid[rows, current - 1] & tracks.valid[rows, current]
    raw_yaw_rate = wrap_angle(yaw - prev_yaw) / dt
    moving = np.abs(v) >= MIN_SPEED
    speed = np.where(moving, np.abs(v), 1.0)
    steering = np.clip(np.arctan(raw_yaw_rate * WHEEL_BASE / speed), -MAX_STEERING, MAX_STEERING)
    use = has_prev & moving
    out[:, 4] = np.where(has_prev, (v - v_prev) / dt, 0.0)
    out[:, 5] = np.where(use, steering, 0.0)
    out[:, 6] = np.where(use, np.clip(raw_yaw_rate, -MAX_YAW_RATE, MAX_YAW_RATE), 0.0)
    return out


def ego_current_state(tracks: AgentTracks, row: int, current: int, dt: float) -> np.ndarray:
    """``(7,)`` float64 ``[x, y, yaw, v, a, steering, yaw_rate]`` of agent ``row`` at step ``current``.

    Units: m, m, rad, m/s, m/s², rad, rad/s; position and yaw in the tracks' frame.
    """
    return ego_current_states(tracks, np.asarray([row]), current, dt)[0]
