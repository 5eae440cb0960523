"""SE(2) kernels on numpy arrays.

A transform is a ``(..., 3)`` array ``(tx, ty, theta)`` (m, m, rad) that maps a
point ``p`` to ``R(theta) @ p + t``. The pose of a frame in the world is the
transform *from* that frame *to* the world, so ``invert(pose)`` maps world
coordinates into the frame. Points and directions are different kinds: points
are rotated and translated, directions (velocities, segment vectors) only
rotated, headings shifted by ``theta`` and wrapped.
"""

from __future__ import annotations

import numpy as np

TWO_PI = 2.0 * np.pi


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Wrap angles (rad) to ``[-pi, pi)``. Any shape."""
    return (np.asarray(angle) + np.pi) % TWO_PI - np.pi


def make_transform(x: np.ndarray | float, y: np.ndarray | float, theta: np.ndarray | float) -> np.ndarray:
    """Stack ``x, y, theta`` (broadcast) into a ``(..., 3)`` float64 transform."""
    x, y, theta = np.broadcast_arrays(np.asarray(x, float), np.asarray(y, float), np.asarray(theta, float))
    return np.stack([x, y, theta], axis=-1)


def compose(a_from_b: np.ndarray, b_from_c: np.ndarray) -> np.ndarray:
    """``a_from_c = a_from_b ∘ b_from_c``; both ``(..., 3)``, broadcast."""
    a_from_b = np.asarray(a_from_b, float)
    b_from_c = np.asarray(b_from_c, float)
    c, s = np.cos(a_from_b[..., 2]), np.sin(a_from_b[..., 2])
    x = c * b_from_c[..., 0] - s * b_from_c[..., 1] + a_from_b[..., 0]
    y = s * b_from_c[..., 0] + c * b_from_c[..., 1] + a_from_b[..., 1]
    return np.stack([x, y, wrap_angle(a_from_b[..., 2] + b_from_c[..., 2])], axis=-1)


def invert(a_from_b: np.ndarray) -> np.ndarray:
    """``b_from_a``, the inverse of a ``(..., 3)`` transform."""
    a_from_b = np.asarray(a_from_b, float)
    c, s = np.cos(a_from_b[..., 2]), np.sin(a_from_b[..., 2])
    tx, ty = a_from_b[..., 0], a_from_b[..., 1]
    return np.stack([-(c * tx + s * ty), s * tx - c * ty, wrap_angle(-a_from_b[..., 2])], axis=-1)


def rotation_matrix(theta: float | np.ndarray) -> np.ndarray:
    """``(..., 2, 2)`` rotation matrices for angles ``theta`` (rad)."""
    c, s = np.cos(theta), np.sin(theta)
    return np.stack([np.stack([c, -s], -1), np.stack([s, c], -1)], -2)


def transform_points(points: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """Apply one ``(3,)`` transform to points ``(..., 2)`` (m). Returns a new array."""
    points = np.asarray(points)
    tx, ty, theta = (float(v) for v in transform)
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty(points.shape, dtype=np.result_type(points.dtype, np.float32))
    px, py = points[..., 0], points[..., 1]
    out[..., 0] = c * px - s * py + tx
    out[..., 1] = s * px + c * py + ty
    return out


def rotate_vectors(vectors: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """Rotate directions ``(..., 2)`` (velocities, segment vectors) by ``transform``'s angle."""
    vectors = np.asarray(vectors)
    theta = float(transform[2])
    c, s = np.cos(theta), np.sin(theta)
    out = np.empty(vectors.shape, dtype=np.result_type(vectors.dtype, np.float32))
    vx, vy = vectors[..., 0], vectors[..., 1]
    out[..., 0] = c * vx - s * vy
    out[..., 1] = s * vx + c * vy
    return out


def transform_headings(headings: np.ndarray, transform: np.ndarray) -> np.ndarray:
    """Shift headings (rad) by ``transform``'s angle and wrap to ``[-pi, pi)``."""
    return wrap_angle(np.asarray(headings) + float(transform[2]))


def to_frame(points: np.ndarray, frame_pose: np.ndarray) -> np.ndarray:
    """Express world points ``(..., 2)`` in the frame whose world pose is ``frame_pose`` (3,)."""
    return transform_points(points, invert(frame_pose))
