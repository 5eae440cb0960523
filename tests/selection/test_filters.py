"""Displacement, comfort and in-lane TTC filters on hand-built tracks with known answers."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from surround_aug.selection import (
    COMFORT_SIGNALS,
    FilterConfig,
    comfort_exceedances,
    comfort_signals,
    comfort_step_violations,
    comfort_violations,
    displacement,
    in_lane_ttc,
    ttc_violations,
)

DT = 0.1
T_H = 21
T = np.arange(T_H) * DT


def _straight(speed: np.ndarray, heading: float = 0.0) -> tuple[np.ndarray, np.ndarray]:
    """Velocity (1, T, 2) along a fixed heading and the heading (1, T)."""
    e = np.array([math.cos(heading), math.sin(heading)])
    return (speed[:, None] * e)[None], np.full((1, len(speed)), heading)


def test_displacement_of_a_car_that_stops():
    # 10 m/s, brakes at 5 m/s^2 from t=0: stops at t=2 s after 10 m; then parked.
    t = np.arange(31) * DT
    x = np.where(t < 2.0, 10 * t - 2.5 * t**2, 10.0)
    pos = np.stack([x, np.zeros_like(x)], -1)[None]
    np.testing.assert_allclose(displacement(pos[:, :T_H]), [10 * 2.0 - 2.5 * 4.0])
    np.testing.assert_allclose(displacement(pos[:, 20:]), [0.0])  # parked: fails d_min = 3
    cfg = FilterConfig.parse("disp", d_min=3.0)
    np.testing.assert_array_equal(cfg.passes(np.array([10.0, 0.0]), np.zeros(2), np.zeros(2)), [True, False])


def test_filter_config_parse_and_validation():
    assert FilterConfig.parse("disp, ttc").enabled == frozenset({"disp", "ttc"})
    assert FilterConfig.parse("").enabled == frozenset() and FilterConfig.parse("none").enabled == frozenset()
    with pytest.raises(ValueError, match="unknown filter"):
        FilterConfig.parse("disp,jerk")
    with pytest.raises(ValueError, match="comfort_mode"):
        FilterConfig(comfort_mode="some")
    # no filter enabled -> everything passes, whatever the numbers
    assert FilterConfig().passes(np.zeros(3), np.full(3, 99), np.full(3, 99)).all()
    cfg = FilterConfig.parse("comf,ttc", k_comf=5, k_ttc=0)
    np.testing.assert_array_equal(
        cfg.passes(np.zeros(4), np.array([5, 6, 0, 0]), np.array([0, 0, 1, 0])), [True, False, False, True]
    )
    # each active filter's failures on its own; the displacement filter is off, so it names nothing
    failing = cfg.failing(np.zeros(4), np.array([5, 6, 9, 0]), np.array([0, 0, 1, 0]))
    assert list(failing) == ["comf", "ttc"]
    np.testing.assert_array_equal(failing["comf"], [False, True, True, False])
    np.testing.assert_array_equal(failing["ttc"], [False, False, True, False])


def test_constant_speed_has_no_comfort_violation():
    vel, yaw = _straight(np.full(T_H, 15.0))
    assert comfort_violations(vel, yaw, DT)[0] == 0


def test_linearly_rising_acceleration_exceeds_the_lon_bound_on_a_known_number_of_steps():
    # a(t) = 0.05 + 2 t (jerk 2 < 4.13). Speed is quadratic, so the second-order finite difference
    # gives a(t) exactly. nuPlan's even SG window (8, order 2) fits the line exactly but evaluates
    # it at the window centre, half a step late, at the interior steps 4..16 (scipy's even-window
    # convention); the 'interp' edges (first and last 8 // 2 = 4 steps) are evaluated in place.
    # a >= 2.40: interior 0.15 + 0.2 k >= 2.4 -> k >= 12; edges 17..20 are all above: 9 steps.
    speed = 5.0 + 0.05 * T + T**2
    vel, yaw = _straight(speed, heading=0.7)
    sig = comfort_signals(vel, yaw, DT)
    shift = np.where((np.arange(T_H) >= 4) & (np.arange(T_H) < T_H - 4), DT / 2, 0.0)
    expected_accel = 0.05 + 2 * (T + shift)
    np.testing.assert_allclose(sig["lon_accel"][0], expected_accel, atol=1e-9)
    assert (np.abs(sig["lon_jerk"][0] - 2.0) < 0.3).all()  # the half-step kinks barely move the jerk
    np.testing.assert_allclose(sig["lat_accel"][0], 0.0, atol=1e-9)
    expected = int(np.count_nonzero(expected_accel >= 2.40))
    assert expected == 9
    assert comfort_violations(vel, yaw, DT, mode="any")[0] == 9
    assert comfort_violations(vel, yaw, DT, mode="all")[0] == 0  # the paper's literal ∧ never fires here


def test_jerky_track_violates_lon_jerk_at_every_step():
    # a(t) = -1.5 + 4.5 t over 0.7 s: accel within (-4.05, 2.40) but lon jerk 4.5 >= 4.13 at all 8 steps.
    t = np.arange(8) * DT
    vel, yaw = _straight(3.0 - 1.5 * t + 2.25 * t**2)
    sig = comfort_signals(vel, yaw, DT)
    np.testing.assert_allclose(sig["lon_jerk"][0], 4.5, atol=1e-9)
    flags = comfort_exceedances(sig)[0]
    assert flags[:, COMFORT_SIGNALS.index("lon_jerk")].all()
    assert not flags[:, COMFORT_SIGNALS.index("lon_accel")].any()
    assert comfort_violations(vel, yaw, DT)[0] == 8


def test_fast_turn_violates_yaw_rate_across_pi():
    # constant yaw rate 1.2 rad/s (> 0.95) at 2 m/s (lat accel 2.4 < 4.89), heading crossing +-pi.
    yaw = (3.0 + 1.2 * T + math.pi) % (2 * math.pi) - math.pi
    vel = (2.0 * np.stack([np.cos(yaw), np.sin(yaw)], -1))[None]
    sig = comfort_signals(vel, yaw[None], DT)
    np.testing.assert_allclose(sig["yaw_rate"][0], 1.2, atol=1e-9)
    np.testing.assert_allclose(sig["yaw_accel"][0], 0.0, atol=1e-8)
    np.testing.assert_allclose(sig["lat_accel"][0, 2:-2], 2.4, rtol=1e-2)
    assert comfort_violations(vel, yaw[None], DT)[0] == T_H


def test_any_versus_all_modes():
    flags = np.zeros((2, 4, 6), bool)
    flags[0, 0, 2] = True  # one bound exceeded at step 0
    flags[0, 1] = True  # all bounds at step 1
    flags[1, 2, :5] = True  # five of six at step 2
    np.testing.assert_array_equal(comfort_step_violations(flags, "any").sum(1), [2, 1])
    np.testing.assert_array_equal(comfort_step_violations(flags, "all").sum(1), [1, 0])


def test_comfort_is_vectorized_over_agents():
    speeds = [np.full(T_H, 10.0), 5.0 + 0.05 * T + T**2, 3.0 + 0.2 * T]
    vel = np.concatenate([_straight(s)[0] for s in speeds])
    yaw = np.zeros((3, T_H))
    batched = comfort_violations(vel, yaw, DT)
    single = [comfort_violations(vel[i : i + 1], yaw[i : i + 1], DT)[0] for i in range(3)]
    np.testing.assert_array_equal(batched, single)
    np.testing.assert_array_equal(batched, [0, 9, 0])


def _two_cars(gap: float, u_i: float, u_j: float, lateral: float = 0.0, heading: float = 0.0, steps: int = T_H):
    """Car 0 (4.8 x 2.0) and car 1 (4.0 x 1.8) ahead of it by ``gap`` bumper to bumper, rotated by ``heading``."""
    c, s = math.cos(heading), math.sin(heading)
    rot = np.array([[c, -s], [s, c]])
    ahead = 0.5 * (4.8 + 4.0) + gap
    local = np.array([[0.0, 0.0], [ahead, lateral]])
    pos = np.repeat((local @ rot.T)[:, None], steps, axis=1) + 7.0
    vel = np.repeat((np.array([[u_i, 0.0], [u_j, 0.0]]) @ rot.T)[:, None], steps, axis=1)
    yaw = np.full((2, steps), heading)
    size = np.repeat(np.array([[4.8, 2.0], [4.0, 1.8]])[:, None], steps, axis=1)
    return pos, yaw, vel, size, np.ones((2, steps), bool)


def test_tailgating_known_ttc_every_step():
    # gap 5 m, closing 20 - 10 = 10 m/s -> ttc 0.5 s < 0.95 at every step -> V_ttc = T_H
    pos, yaw, vel, size, valid = _two_cars(5.0, 20.0, 10.0, heading=2.5)
    ttc = in_lane_ttc(pos, yaw, vel, size, valid)
    np.testing.assert_allclose(ttc[0], 0.5)
    assert np.isinf(ttc[1]).all()  # the leader has nobody ahead
    np.testing.assert_array_equal(ttc_violations(pos, yaw, vel, size, valid), [T_H, 0])
    np.testing.assert_array_equal(ttc_violations(pos, yaw, vel, size, valid, rows=np.array([0])), [T_H])


def test_ttc_above_threshold_opening_gap_side_by_side_and_invalid_steps():
    pos, yaw, vel, size, valid = _two_cars(10.0, 20.0, 10.0)  # ttc 1.0 s >= 0.95
    assert ttc_violations(pos, yaw, vel, size, valid)[0] == 0
    pos, yaw, vel, size, valid = _two_cars(5.0, 10.0, 20.0)  # opening gap
    assert np.isinf(in_lane_ttc(pos, yaw, vel, size, valid)[0]).all()
    pos, yaw, vel, size, valid = _two_cars(5.0, 20.0, 10.0, lateral=1.95)  # |lat| >= (2.0 + 1.8) / 2 = 1.9
    assert ttc_violations(pos, yaw, vel, size, valid)[0] == 0
    pos, yaw, vel, size, valid = _two_cars(5.0, 20.0, 10.0, lateral=1.85)  # still overlapping
    assert ttc_violations(pos, yaw, vel, size, valid)[0] == T_H
    pos, yaw, vel, size, valid = _two_cars(5.0, 20.0, 10.0)
    valid[1, [3, 4, 10]] = False  # the leader is not observed at three steps
    pos[1, [3, 4, 10]] = np.nan
    assert ttc_violations(pos, yaw, vel, size, valid)[0] == T_H - 3


def test_ttc_min_over_several_leaders():
    pos, yaw, vel, size, valid = _two_cars(5.0, 20.0, 10.0, steps=3)
    far = _two_cars(30.0, 20.0, 0.0, steps=3)  # 30 m / 20 m/s = 1.5 s
    pos = np.concatenate([pos, far[0][1:]])
    vel = np.concatenate([vel, far[2][1:]])
    yaw, size, valid = (np.concatenate([a, b[1:]]) for a, b in ((yaw, far[1]), (size, far[3]), (valid, far[4])))
    valid[1, 1] = False  # only the far leader at step 1
    np.testing.assert_allclose(in_lane_ttc(pos, yaw, vel, size, valid)[0], [0.5, 1.5, 0.5])


@settings(max_examples=25, deadline=None)
@given(st.floats(-math.pi, math.pi), st.floats(-100, 100), st.floats(-100, 100), st.integers(0, 2**31 - 1))
def test_filters_invariant_to_a_rigid_motion_of_the_scene(theta, tx, ty, seed):
    rng = np.random.default_rng(seed)
    a, steps = 4, 12
    yaw = np.cumsum(rng.normal(0, 0.05, (a, steps)), axis=1) + rng.uniform(-3, 3, (a, 1))
    speed = 8 + np.cumsum(rng.normal(0, 0.3, (a, steps)), axis=1)
    vel = speed[..., None] * np.stack([np.cos(yaw), np.sin(yaw)], -1)
    pos = np.cumsum(vel * DT, axis=1) + rng.uniform(-15, 15, (a, 1, 2))
    size = np.broadcast_to([4.5, 1.9], (a, steps, 2))
    valid = rng.random((a, steps)) > 0.1
    c, s = math.cos(theta), math.sin(theta)
    rot = np.array([[c, -s], [s, c]])
    pos2, vel2, yaw2 = pos @ rot.T + [tx, ty], vel @ rot.T, yaw + theta
    np.testing.assert_allclose(displacement(pos2), displacement(pos), atol=1e-9)
    np.testing.assert_array_equal(comfort_violations(vel2, yaw2, DT), comfort_violations(vel, yaw, DT))
    ttc, ttc2 = in_lane_ttc(pos, yaw, vel, size, valid), in_lane_ttc(pos2, yaw2, vel2, size, valid)
    np.testing.assert_allclose(ttc2, ttc, rtol=1e-9)
