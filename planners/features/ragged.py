"""Vectorized kernels on ragged polylines (one ``(P, 2)`` point array + ``(N + 1,)`` offsets)."""

from __future__ import annotations

import numpy as np

from surround_aug.geometry.polylines import ragged_arc_length as cumulative_arc  # (P,) arc of each point


def ragged_rows(offsets: np.ndarray, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Point indices ``(K,)`` and new offsets ``(len(rows) + 1,)`` of the polylines ``rows`` of a ragged set."""
    rows = np.asarray(rows, np.int64)
    starts, counts = offsets[rows], offsets[rows + 1] - offsets[rows]
    new_offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    index = np.arange(new_offsets[-1]) + np.repeat(starts - new_offsets[:-1], counts)
    return index, new_offsets


def polyline_lengths(points: np.ndarray, offsets: np.ndarray) -> np.ndarray:
    """``(N,)`` length (m) of every polyline."""
    return cumulative_arc(points, offsets)[offsets[1:] - 1]


def interpolate_at(points: np.ndarray, offsets: np.ndarray, arcs: np.ndarray) -> np.ndarray:
    """Points ``(N, K, 2)`` at arc lengths ``arcs`` ``(N, K)`` (m, from each polyline's start), clamped to its ends.

    One ``searchsorted`` over all polylines: arcs are offset by a per-polyline base so the key is monotone.
    """
    n = len(offsets) - 1
    local = cumulative_arc(points, offsets)
    lengths = local[offsets[1:] - 1]
    base = np.concatenate([[0.0], np.cumsum(lengths + 1.0)])[:-1]  # gap of 1 m keeps polylines apart
    key = local + np.repeat(base, np.diff(offsets))
    target = np.clip(arcs, 0.0, lengths[:, None]) + base[:, None]
    idx = np.searchsorted(key, target, side="right") - 1
    idx = np.clip(idx, offsets[:-1, None], offsets[1:, None] - 2)
    s0, s1 = key[idx], key[idx + 1]
    w = np.clip((target - s0) / np.maximum(s1 - s0, 1e-12), 0.0, 1.0)[..., None]
    out = points[idx] * (1.0 - w) + points[idx + 1] * w
    return out.reshape(n, arcs.shape[1], 2)


def resample_ragged(points: np.ndarray, offsets: np.ndarray, num_points: int) -> np.ndarray:
    """Resample every polyline to ``num_points`` evenly spaced points by arc length: ``(N, num_points, 2)``."""
    lengths = polyline_lengths(points, offsets)
    arcs = lengths[:, None] * np.linspace(0.0, 1.0, num_points)[None, :]
    return interpolate_at(points, offsets, arcs)


def ragged_bounds(points: np.ndarray, offsets: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Axis-aligned bounds ``(N, 2)`` min and ``(N, 2)`` max of every (non-empty) polyline."""
    starts = offsets[:-1]
    return np.minimum.reduceat(points, starts, axis=0), np.maximum.reduceat(points, starts, axis=0)


def project_on_lines(points: np.ndarray, lines: np.ndarray, valid: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Project points ``(K, 2)`` on each of ``R`` lines ``(R, Q, 2)`` (valid prefix ``(R, Q)``).

    Returns ``(arc, lateral)``, each ``(R, K)`` m: arc length of the closest point along the line and signed
    lateral offset (positive on the left). Lines with fewer than 2 valid points give NaN.
    """
    a, ab = lines[:, :-1], np.diff(lines, axis=1)  # (R, Q-1, 2)
    seg_ok = valid[:, :-1] & valid[:, 1:]
    abx, aby = ab[..., 0][:, None], ab[..., 1][:, None]  # (R, 1, Q-1); x and y apart: no reduction over an axis of 2
    seg_len2 = abx * abx + aby * aby
    seg_len = np.sqrt(seg_len2[:, 0])
    s0 = np.concatenate([np.zeros((len(lines), 1)), np.cumsum(np.where(seg_ok, seg_len, 0.0), axis=1)], 1)[:, :-1]
    apx = points[None, :, None, 0] - a[:, None, :, 0]  # (R, K, Q-1)
    apy = points[None, :, None, 1] - a[:, None, :, 1]
    u = np.clip((apx * abx + apy * aby) / np.maximum(seg_len2, 1e-12), 0.0, 1.0)
    dx, dy = apx - u * abx, apy - u * aby
    d2 = np.where(seg_ok[:, None], dx * dx + dy * dy, np.inf)
    k = d2.argmin(-1)  # (R, K)
    r_idx = np.arange(len(lines))[:, None]
    k_idx = np.arange(len(points))[None, :]
    arc = s0[r_idx, k] + u[r_idx, k_idx, k] * seg_len[r_idx, k]
    cross = ab[r_idx, k, 0] * apy[r_idx, k_idx, k] - ab[r_idx, k, 1] * apx[r_idx, k_idx, k]
    lateral = np.sign(cross) * np.sqrt(d2[r_idx, k_idx, k])
    none = ~seg_ok.any(-1)
    arc[none], lateral[none] = np.nan, np.nan
    return arc, lateral
