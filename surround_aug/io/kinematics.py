"""Kinematic consistency of a read scene: wrong units are caught before they are hidden.

A file's positions, velocities, headings and time step must agree: over the moving steps (both ends valid,
speed above :data:`MOVING_SPEED`), the speed implied by the position change, ``|Δposition| / dt``, must match the
recorded speed, and the heading must point along the motion. A wrong ``dt`` (0.04 s or 100 s on 10 Hz data), a
velocity in km/h, headings in degrees, or swapped axes break one of the two by far more than real recordings do:
on the 56 NGSIM scenes and the Argoverse 2 scenario of ``../shared/data`` the median relative speed mismatch is
at most 0.044 and the median heading mismatch at most 0.034 rad, against the bounds below.

Every reader calls :func:`check_kinematics` on the scene it built; the error names the file, the scene, the field
the reader reads it from and the agent that disagrees most.
"""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes import Scene
from surround_aug.errors import SceneValidationError
from surround_aug.geometry.se2 import wrap_angle

#: Steps count as moving above this speed (m/s) and this displacement per step (m).
MOVING_SPEED = 2.0
MOVING_DISPLACEMENT = 0.1
#: Bounds on the scene-wide medians over the moving steps: relative speed mismatch ``|fd - v| / max(v, 1)``, and
#: heading against the direction of motion (rad). 8x and 15x the worst real recording's.
MAX_SPEED_MISMATCH = 0.35
MAX_HEADING_MISMATCH = 0.5
#: Fewer moving steps than this are too little evidence; the check passes.
MIN_MOVING_STEPS = 20


def kinematic_mismatch(scene: Scene) -> dict[str, np.ndarray | float | int]:
    """Medians over the moving steps of the relative speed and the heading mismatches, scene-wide and per agent.

    Returns ``speed``, ``heading`` (scene medians; NaN without moving steps), ``speed_by_agent``,
    ``heading_by_agent`` ``(A,)`` (NaN where an agent has no moving step), ``implied_speed`` and ``recorded_speed``
    (m/s, medians) and ``moving_steps``."""
    tracks, dt = scene.tracks, float(scene.dt)
    step = np.diff(tracks.position, axis=1)  # (A, T - 1, 2), m
    displacement = np.linalg.norm(step, axis=-1)
    implied = displacement / dt
    speed = np.linalg.norm(tracks.velocity, axis=-1)
    recorded = 0.5 * (speed[:, 1:] + speed[:, :-1])
    moving = tracks.valid[:, 1:] & tracks.valid[:, :-1]
    moving &= (recorded > MOVING_SPEED) & (displacement > MOVING_DISPLACEMENT)
    speed_err = np.abs(implied - recorded) / np.maximum(recorded, 1.0)
    heading_err = np.abs(wrap_angle(tracks.heading[:, :-1] - np.arctan2(step[..., 1], step[..., 0])))

    def by_agent(values: np.ndarray) -> np.ndarray:
        masked = np.where(moving, values, np.nan)
        out = np.full(len(values), np.nan)
        rows = moving.any(1)
        out[rows] = np.nanmedian(masked[rows], axis=1)
        return out

    any_moving = bool(moving.any())
    return {
        "speed": float(np.median(speed_err[moving])) if any_moving else float("nan"),
        "heading": float(np.median(heading_err[moving])) if any_moving else float("nan"),
        "speed_by_agent": by_agent(speed_err),
        "heading_by_agent": by_agent(heading_err),
        "implied_speed": float(np.median(implied[moving])) if any_moving else float("nan"),
        "recorded_speed": float(np.median(recorded[moving])) if any_moving else float("nan"),
        "moving_steps": int(moving.sum()),
    }


def check_kinematics(
    scene: Scene, file: str | None = None, speed_field: str = "velocity", heading_field: str = "heading"
) -> None:
    """Raise :class:`SceneValidationError` (file, scene, ``speed_field`` / ``heading_field``, the worst agent) when
    the positions, speeds, headings and time step disagree (module docstring)."""
    m = kinematic_mismatch(scene)
    if m["moving_steps"] < MIN_MOVING_STEPS:
        return
    dt = float(scene.dt)
    checks = (
        ("speed", MAX_SPEED_MISMATCH, speed_field,
         f"positions change at a median {m['implied_speed']:.2f} m/s where the recorded speeds say "
         f"{m['recorded_speed']:.2f} m/s (median relative mismatch {m['speed']:.2f} > {MAX_SPEED_MISMATCH} over "
         f"{m['moving_steps']} moving steps; agent '{{worst}}' disagrees most): a wrong time step (dt = {dt:g} s) "
         "or speed unit?"),
        ("heading", MAX_HEADING_MISMATCH, heading_field,
         f"headings differ from the direction of motion by a median {m['heading']:.2f} rad > "
         f"{MAX_HEADING_MISMATCH} over {m['moving_steps']} moving steps (agent '{{worst}}' disagrees most): "
         "degrees instead of radians, or swapped axes?"),
    )  # fmt: skip
    for name, bound, field, message in checks:
        if m[name] > bound:
            worst = scene.tracks.track_id[int(np.nanargmax(m[f"{name}_by_agent"]))]
            raise SceneValidationError(scene.scene_id, field, message.format(worst=worst), file)
