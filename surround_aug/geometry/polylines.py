"""Polyline kernels: arc length, resampling, projection. Arrays in, arrays out."""

from __future__ import annotations

import numpy as np


def arc_length(points: np.ndarray) -> np.ndarray:
    """Cumulative arc length ``(N,)`` (m) of a polyline ``(N, 2)``, starting at 0."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=-1)
    return np.concatenate([[0.0], np.cumsum(seg)])


def ragged_arc_length(points: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """``(P,)`` arc length (m) of every point of a ragged set of polylines (``points (P, 2)``, ``offsets (N + 1,)``)
    from the start of its own polyline."""
    seg = np.linalg.norm(np.diff(points, axis=0), axis=-1)
    seg[offsets[1:-1] - 1] = 0.0  # no segment joins two polylines
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    return cum - np.repeat(cum[offsets[:-1]], np.diff(offsets))


def resample_by_count(points: np.ndarray, num_points: int) -> np.ndarray:
    """Resample a polyline ``(N, 2)`` to ``num_points`` evenly spaced points by arc length."""
    s = arc_length(points)
    if s[-1] <= 0.0:
        return np.repeat(points[:1], num_points, axis=0)
    target = np.linspace(0.0, s[-1], num_points)
    return np.stack([np.interp(target, s, points[:, 0]), np.interp(target, s, points[:, 1])], -1)


def resample_by_spacing(points: np.ndarray, spacing: float, max_points: int | None = None) -> np.ndarray:
    """Resample a polyline ``(N, 2)`` every ``spacing`` m (the last partial step is dropped)."""
    s = arc_length(points)
    n = int(np.floor(s[-1] / spacing)) + 1
    if max_points is not None:
        n = min(n, max_points)
    target = np.arange(n) * spacing
    return np.stack([np.interp(target, s, points[:, 0]), np.interp(target, s, points[:, 1])], -1)


def project_points(points: np.ndarray, polyline: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Project points ``(M, 2)`` onto a polyline ``(N, 2)``.

    Returns ``(arc, lateral)``, each ``(M,)`` in m: the arc length of the closest
    point on the polyline and the signed lateral offset (positive on the left).
    Vectorized over points and segments (M x (N-1) work).
    """
    a = polyline[:-1]
    ab = np.diff(polyline, axis=0)  # (S, 2)
    seg_len2 = np.maximum((ab**2).sum(-1), 1e-12)
    ap = points[:, None, :] - a[None]  # (M, S, 2)
    u = np.clip((ap * ab[None]).sum(-1) / seg_len2, 0.0, 1.0)
    closest = a[None] + u[..., None] * ab[None]
    d2 = ((points[:, None, :] - closest) ** 2).sum(-1)
    k = d2.argmin(-1)
    rows = np.arange(len(points))
    s0 = arc_length(polyline)[:-1]
    arc = s0[k] + u[rows, k] * np.sqrt(seg_len2[k])
    cross = ab[k, 0] * ap[rows, k, 1] - ab[k, 1] * ap[rows, k, 0]
    lateral = np.sign(cross) * np.sqrt(d2[rows, k])
    return arc, lateral


def polyline_headings(points: np.ndarray) -> np.ndarray:
    """Heading (rad) of each point of a polyline ``(N, 2)``: its outgoing segment (last repeats)."""
    d = np.diff(points, axis=0)
    h = np.arctan2(d[:, 1], d[:, 0])
    return np.concatenate([h, h[-1:]])
