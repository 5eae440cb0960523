"""SE(2) kernels on torch tensors, batched, for the simulator and the model.

Same conventions as :mod:`surround_aug.geometry.se2`: a transform is ``(..., 3)``
``(tx, ty, theta)`` and maps ``p`` to ``R(theta) p + t``; here every function
broadcasts over leading batch dimensions.
"""

from __future__ import annotations

import math

import torch


def wrap_angle(angle: torch.Tensor) -> torch.Tensor:
    """Wrap angles (rad) to ``[-pi, pi)``."""
    return torch.remainder(angle + math.pi, 2.0 * math.pi) - math.pi


def compose(a_from_b: torch.Tensor, b_from_c: torch.Tensor) -> torch.Tensor:
    """``a_from_c = a_from_b ∘ b_from_c``; ``(..., 3)`` each, broadcast."""
    c, s = torch.cos(a_from_b[..., 2]), torch.sin(a_from_b[..., 2])
    x = c * b_from_c[..., 0] - s * b_from_c[..., 1] + a_from_b[..., 0]
    y = s * b_from_c[..., 0] + c * b_from_c[..., 1] + a_from_b[..., 1]
    return torch.stack([x, y, wrap_angle(a_from_b[..., 2] + b_from_c[..., 2])], dim=-1)


def invert(a_from_b: torch.Tensor) -> torch.Tensor:
    """Inverse of a ``(..., 3)`` transform."""
    c, s = torch.cos(a_from_b[..., 2]), torch.sin(a_from_b[..., 2])
    tx, ty = a_from_b[..., 0], a_from_b[..., 1]
    return torch.stack([-(c * tx + s * ty), s * tx - c * ty, wrap_angle(-a_from_b[..., 2])], dim=-1)


def transform_points(points: torch.Tensor, transform: torch.Tensor) -> torch.Tensor:
    """Apply transforms ``(..., 3)`` to points ``(..., N, 2)``; the transform broadcasts over N."""
    c = torch.cos(transform[..., 2]).unsqueeze(-1)
    s = torch.sin(transform[..., 2]).unsqueeze(-1)
    px, py = points[..., 0], points[..., 1]
    x = c * px - s * py + transform[..., 0].unsqueeze(-1)
    y = s * px + c * py + transform[..., 1].unsqueeze(-1)
    return torch.stack([x, y], dim=-1)


def rotate_vectors(vectors: torch.Tensor, theta: torch.Tensor) -> torch.Tensor:
    """Rotate directions ``(..., N, 2)`` by angles ``(...)`` (rad)."""
    c, s = torch.cos(theta).unsqueeze(-1), torch.sin(theta).unsqueeze(-1)
    vx, vy = vectors[..., 0], vectors[..., 1]
    return torch.stack([c * vx - s * vy, s * vx + c * vy], dim=-1)
