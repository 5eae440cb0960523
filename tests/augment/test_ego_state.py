"""ego_current_state on hand-built tracks with known yaw rate, steering and acceleration."""

from __future__ import annotations

import numpy as np
import pytest

from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.ego_state import MAX_YAW_RATE, WHEEL_BASE, ego_current_state, ego_current_states

DT = 0.1


def circle_tracks(radius: float, speed: float, num_steps: int = 30, accel: float = 0.0) -> AgentTracks:
    """One vehicle driving counter-clockwise on a circle; speed ``speed + accel * t``."""
    t = np.arange(num_steps) * DT
    s = speed * t + 0.5 * accel * t**2  # arc length
    v = speed + accel * t
    phi = s / radius
    pos = np.stack([radius * np.sin(phi), radius * (1 - np.cos(phi))], -1)
    heading = phi
    vel = v[:, None] * np.stack([np.cos(heading), np.sin(heading)], -1)
    return AgentTracks(
        position=pos[None],
        heading=heading[None],
        velocity=vel[None],
        size=np.full((1, num_steps, 2), 2.0),
        valid=np.ones((1, num_steps), bool),
        agent_type=np.ones(1, np.int8),
        track_id=np.asarray(["a"]),
    )


def test_constant_turn_gives_known_yaw_rate_and_steering():
    radius, speed = 20.0, 8.0  # yaw rate v / R = 0.4 rad/s, steering atan(L / R)
    state = ego_current_state(circle_tracks(radius, speed), 0, 10, DT)
    phi = speed * 1.0 / radius
    np.testing.assert_allclose(state[:3], [radius * np.sin(phi), radius * (1 - np.cos(phi)), phi], atol=1e-12)
    np.testing.assert_allclose(state[3], speed, atol=1e-12)
    np.testing.assert_allclose(state[4], 0.0, atol=1e-12)
    np.testing.assert_allclose(state[6], 0.4, atol=1e-12)
    np.testing.assert_allclose(state[5], np.arctan(WHEEL_BASE / radius), atol=1e-12)


def test_acceleration_from_speed_differences():
    state = ego_current_state(circle_tracks(1e6, 5.0, accel=2.0), 0, 10, DT)
    np.testing.assert_allclose(state[3], 5.0 + 2.0 * 1.0, atol=1e-9)
    np.testing.assert_allclose(state[4], 2.0, atol=1e-9)


def test_yaw_rate_clipped_but_steering_uses_the_raw_rate():
    radius, speed = 5.0, 10.0  # raw yaw rate 2 rad/s
    state = ego_current_state(circle_tracks(radius, speed), 0, 5, DT)
    assert state[6] == pytest.approx(MAX_YAW_RATE)
    assert state[5] == pytest.approx(np.arctan(2.0 * WHEEL_BASE / speed))


def test_nearly_still_vehicle_has_zero_steering_and_yaw_rate():
    tr = circle_tracks(10.0, 0.1)
    state = ego_current_state(tr, 0, 5, DT)
    assert state[5] == 0.0 and state[6] == 0.0
    assert state[3] == pytest.approx(0.1)


def test_heading_wrap_and_first_step_and_invalid_previous():
    tr = circle_tracks(20.0, 8.0)
    heading = tr.heading.copy()
    heading[0, 9], heading[0, 10] = np.pi - 0.02, -np.pi + 0.02  # a +0.04 rad step across the wrap
    vel = 8.0 * np.stack([np.cos(heading), np.sin(heading)], -1)
    wrapped = tr.replace(heading=heading, velocity=vel)
    assert ego_current_state(wrapped, 0, 10, DT)[6] == pytest.approx(0.4)
    first = ego_current_state(tr, 0, 0, DT)
    assert first[4] == first[5] == first[6] == 0.0
    valid = tr.valid.copy()
    valid[0, 9] = False
    gap = ego_current_state(tr.replace(valid=valid), 0, 10, DT)
    assert gap[4] == gap[5] == gap[6] == 0.0


def test_vectorized_matches_single_rows():
    a, b = circle_tracks(20.0, 8.0), circle_tracks(-15.0, 12.0, accel=-1.0)
    both = AgentTracks(
        **{
            k: np.concatenate([getattr(a, k), getattr(b, k)])
            for k in ("position", "heading", "velocity", "size", "valid", "agent_type")
        },
        track_id=np.asarray(["a", "b"]),
    )
    states = ego_current_states(both, np.asarray([1, 0]), 12, DT)
    np.testing.assert_allclose(states[0], ego_current_state(b, 0, 12, DT))
    np.testing.assert_allclose(states[1], ego_current_state(a, 0, 12, DT))
    assert states[0, 6] < 0  # clockwise circle
