"""SE(2) kernels: group laws (hypothesis), wrap range, and numpy == torch twins."""

from __future__ import annotations

import numpy as np
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from surround_aug.geometry import se2, se2_torch

coord = st.floats(-1e3, 1e3, allow_nan=False)
angle = st.floats(-20.0, 20.0, allow_nan=False)
transforms = st.tuples(coord, coord, angle).map(lambda t: np.array(t))
points = arrays(np.float64, st.tuples(st.integers(1, 6), st.just(2)), elements=coord)


def _close_pose(a, b, atol=1e-6):
    np.testing.assert_allclose(a[..., :2], b[..., :2], atol=atol)
    np.testing.assert_allclose(np.cos(a[..., 2]), np.cos(b[..., 2]), atol=atol)
    np.testing.assert_allclose(np.sin(a[..., 2]), np.sin(b[..., 2]), atol=atol)


@settings(deadline=None)  # timing varies on shared cores
@given(transforms)
def test_compose_with_inverse_is_identity(t):
    _close_pose(se2.compose(t, se2.invert(t)), np.zeros(3))
    _close_pose(se2.compose(se2.invert(t), t), np.zeros(3))


@settings(deadline=None)  # timing varies on shared cores
@given(transforms, transforms, transforms)
def test_compose_is_associative(a, b, c):
    _close_pose(se2.compose(se2.compose(a, b), c), se2.compose(a, se2.compose(b, c)), atol=1e-5)


@settings(deadline=None)  # timing varies on shared cores
@given(transforms, points)
def test_points_round_trip(t, p):
    back = se2.transform_points(se2.transform_points(p, t), se2.invert(t))
    np.testing.assert_allclose(back, p, atol=1e-6)
    np.testing.assert_allclose(se2.to_frame(se2.transform_points(p, t), t), p, atol=1e-6)


@settings(deadline=None)  # timing varies on shared cores
@given(transforms, points, points)
def test_distances_preserved(t, p, q):
    n = min(len(p), len(q))
    p, q = p[:n], q[:n]
    d0 = np.linalg.norm(p - q, axis=-1)
    d1 = np.linalg.norm(se2.transform_points(p, t) - se2.transform_points(q, t), axis=-1)
    np.testing.assert_allclose(d1, d0, atol=1e-6)


@settings(deadline=None)  # timing varies on shared cores
@given(transforms, points)
def test_compose_matches_sequential_application(t, p):
    u = np.array([3.0, -1.0, 0.7])
    np.testing.assert_allclose(
        se2.transform_points(p, se2.compose(t, u)), se2.transform_points(se2.transform_points(p, u), t), atol=1e-6
    )


@settings(deadline=None)  # timing varies on shared cores
@given(st.floats(-1e4, 1e4, allow_nan=False))
def test_wrap_angle_range(a):
    w = float(se2.wrap_angle(a))
    assert -np.pi <= w < np.pi
    assert abs(np.sin(w) - np.sin(a)) < 1e-6 and abs(np.cos(w) - np.cos(a)) < 1e-6
    wt = float(se2_torch.wrap_angle(torch.tensor(a, dtype=torch.float64)))
    assert -np.pi <= wt < np.pi


def test_wrap_angle_hand_cases():
    np.testing.assert_allclose(
        se2.wrap_angle(np.array([np.pi, -np.pi, 3 * np.pi / 2, 0.5])), [-np.pi, -np.pi, -np.pi / 2, 0.5]
    )


def test_transform_hand_case():
    # rotate +90 deg then shift by (1, 2): (1, 0) -> (0, 1) -> (1, 3)
    np.testing.assert_allclose(
        se2.transform_points(np.array([[1.0, 0.0]]), np.array([1.0, 2.0, np.pi / 2])), [[1.0, 3.0]], atol=1e-12
    )
    np.testing.assert_allclose(
        se2.rotate_vectors(np.array([1.0, 0.0]), np.array([5.0, 5.0, np.pi / 2])), [0.0, 1.0], atol=1e-12
    )
    np.testing.assert_allclose(se2.transform_headings(np.array([3.0]), np.array([0, 0, 1.0])), [4.0 - 2 * np.pi])


@settings(max_examples=30, deadline=None)
@given(transforms, transforms, points)
def test_torch_twins_match_numpy(a, b, p):
    ta, tb, tp = (torch.tensor(x, dtype=torch.float64) for x in (a, b, p))
    _close_pose(se2_torch.compose(ta, tb).numpy(), se2.compose(a, b))
    _close_pose(se2_torch.invert(ta).numpy(), se2.invert(a))
    np.testing.assert_allclose(se2_torch.transform_points(tp, ta).numpy(), se2.transform_points(p, a), atol=1e-9)
    np.testing.assert_allclose(se2_torch.rotate_vectors(tp, ta[2]).numpy(), se2.rotate_vectors(p, a), atol=1e-9)


def test_torch_batched_matches_per_item():
    rng = np.random.default_rng(0)
    poses = rng.normal(size=(4, 3))
    pts = rng.normal(size=(4, 5, 2))
    batched = se2_torch.transform_points(torch.tensor(pts), torch.tensor(poses)).numpy()
    for i in range(4):
        np.testing.assert_allclose(batched[i], se2.transform_points(pts[i], poses[i]), atol=1e-12)
