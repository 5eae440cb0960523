"""Beyond-the-paper selection weights: hand-computed values and exact properties."""

import math

import numpy as np
import pytest

from surround_aug.selection.criteria import interaction_weight, jerk_weight, selection_weight

DT = 0.1
T = 21


def _straight(speed: np.ndarray, y: float = 0.0, x0: float = 0.0):
    x = x0 + np.concatenate([[0.0], np.cumsum(speed[:-1] * DT)])
    pos = np.stack([x, np.full_like(x, y)], -1)
    vel = np.stack([speed, np.zeros_like(speed)], -1)
    return pos, np.zeros(len(speed)), vel


def test_jerk_weight_is_zero_at_constant_acceleration_and_homogeneous():
    t = np.arange(T) * DT
    _, head, vel_const = _straight(10.0 + 2.0 * t)
    valid = np.ones((1, T), bool)
    assert jerk_weight(vel_const[None], head[None], DT, valid)[0] == pytest.approx(0.0, abs=1e-9)
    # A speed wave: the weight is linear in its amplitude (smoothing is linear, |.| homogeneous).
    w1 = jerk_weight(_straight(10.0 + 1.0 * np.sin(2 * np.pi * t / 4))[2][None], head[None], DT, valid)[0]
    w3 = jerk_weight(_straight(10.0 + 3.0 * np.sin(2 * np.pi * t / 4))[2][None], head[None], DT, valid)[0]
    assert w1 > 0.5 and w3 == pytest.approx(3 * w1, rel=1e-9)


def test_interaction_weight_hand_values():
    speed = np.full(T, 10.0)
    a = _straight(speed, y=0.0)
    b = _straight(speed, y=10.0)  # beside at 10 m, never ahead in-lane: proximity only
    pos = np.stack([a[0], b[0]])
    head = np.stack([a[1], b[1]])
    vel = np.stack([a[2], b[2]])
    size = np.broadcast_to([4.0, 2.0], (2, T, 2))
    valid = np.ones((2, T), bool)
    w = interaction_weight(pos, head, vel, size, valid, DT, rows=np.array([0, 1]))
    np.testing.assert_allclose(w, T * DT * math.exp(-1.0))
    # A closing in-lane leader: 9 m centre gap (5 m bumper gap), closing at 10 m/s -> TTC 0.5 s < 3 s.
    lead = _straight(np.zeros(T), x0=9.0)
    pos2 = np.stack([a[0], lead[0]])
    vel2 = np.stack([a[2], lead[2]])
    first = interaction_weight(pos2[:, :1], head[:, :1], vel2[:, :1], size[:, :1], valid[:, :1], DT, rows=np.array([0]))
    assert first[0] == pytest.approx(DT * (math.exp(-0.9) + 1.0))


def test_selection_weight_dispatch_and_errors():
    speed = np.full(T, 5.0)
    pos, head, vel = _straight(speed)
    head = head + np.linspace(0, 0.3, T)  # turning 0.3 rad in total
    args = (pos[None], head[None], vel[None], np.ones((1, T, 2)), np.ones((1, T), bool), DT, np.array([0]))
    assert selection_weight("heading_deviation", *args)[0] == pytest.approx(0.3)
    with pytest.raises(ValueError, match="unknown selection weight 'curvy'"):
        selection_weight("curvy", *args)
