"""Oriented boxes: corners and overlap by the separating-axis theorem.

Numpy and torch versions share one formula. A box is its centre ``(..., 2)`` (m),
heading ``(...)`` (rad), length and width ``(...)`` (m). Corners come in nuPlan's
order: front-left, rear-left, rear-right, front-right (counter-clockwise).
Overlap is strict: boxes that only touch do not overlap.
"""

from __future__ import annotations

import numpy as np
import torch

_CORNER_SIGNS = ((1.0, 1.0), (-1.0, 1.0), (-1.0, -1.0), (1.0, -1.0))


def box_corners(center: np.ndarray, heading: np.ndarray, length: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Corners ``(..., 4, 2)`` of boxes; inputs broadcast."""
    center = np.asarray(center, float)
    c, s = np.cos(heading), np.sin(heading)
    half_l, half_w = np.asarray(length, float) / 2.0, np.asarray(width, float) / 2.0
    signs = np.asarray(_CORNER_SIGNS)
    lon = signs[:, 0] * np.expand_dims(half_l, -1)  # (..., 4)
    lat = signs[:, 1] * np.expand_dims(half_w, -1)
    c, s = np.expand_dims(c, -1), np.expand_dims(s, -1)
    x = center[..., 0:1] + c * lon - s * lat
    y = center[..., 1:2] + s * lon + c * lat
    return np.stack([x, y], axis=-1)


def _overlap(corners_a, corners_b, lib):
    # broadcast first: the axes are concatenated, which does not broadcast by itself
    if lib is np:
        corners_a, corners_b = np.broadcast_arrays(corners_a, corners_b)
    else:
        corners_a, corners_b = torch.broadcast_tensors(corners_a, corners_b)

    # Axes: the two edge normals of each box, (..., 4, 2).
    def normals(corners):
        e1 = corners[..., 1, :] - corners[..., 0, :]
        e2 = corners[..., 2, :] - corners[..., 1, :]
        return lib.stack([e1, e2], -2)

    axes = (
        lib.concatenate([normals(corners_a), normals(corners_b)], -2)
        if lib is np
        else torch.cat([normals(corners_a), normals(corners_b)], -2)
    )
    # Projections: (..., 4 axes, 4 corners)
    pa = (corners_a[..., None, :, :] * axes[..., :, None, :]).sum(-1)
    pb = (corners_b[..., None, :, :] * axes[..., :, None, :]).sum(-1)
    if lib is np:
        separated = (pa.max(-1) <= pb.min(-1)) | (pb.max(-1) <= pa.min(-1))
        return ~separated.any(-1)
    separated = (pa.amax(-1) <= pb.amin(-1)) | (pb.amax(-1) <= pa.amin(-1))
    return ~separated.any(-1)


def boxes_overlap(corners_a: np.ndarray, corners_b: np.ndarray) -> np.ndarray:
    """Whether boxes overlap: corners ``(..., 4, 2)`` each (broadcast) -> ``(...)`` bool."""
    return _overlap(np.asarray(corners_a, float), np.asarray(corners_b, float), np)


def box_corners_torch(
    center: torch.Tensor, heading: torch.Tensor, length: torch.Tensor, width: torch.Tensor
) -> torch.Tensor:
    """Torch twin of :func:`box_corners`: ``(..., 4, 2)``."""
    signs = torch.tensor(_CORNER_SIGNS, dtype=center.dtype, device=center.device)
    half_l = (torch.as_tensor(length, dtype=center.dtype) / 2.0).unsqueeze(-1)
    half_w = (torch.as_tensor(width, dtype=center.dtype) / 2.0).unsqueeze(-1)
    lon, lat = signs[:, 0] * half_l, signs[:, 1] * half_w
    c, s = torch.cos(heading).unsqueeze(-1), torch.sin(heading).unsqueeze(-1)
    x = center[..., 0:1] + c * lon - s * lat
    y = center[..., 1:2] + s * lon + c * lat
    return torch.stack([x, y], dim=-1)


def boxes_overlap_torch(corners_a: torch.Tensor, corners_b: torch.Tensor) -> torch.Tensor:
    """Torch twin of :func:`boxes_overlap`."""
    return _overlap(corners_a, corners_b, torch)
