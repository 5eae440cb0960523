"""The masked PointNet against a one-polyline-at-a-time reference (float64, eval mode: BatchNorm uses its running
statistics, so each polyline's output depends on its own points only)."""

from __future__ import annotations

import torch

from planners.pluto.layers import PointsEncoder, init_weights


def _reference(encoder: PointsEncoder, points: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
    """The PointNet of each polyline on its valid points alone, written out layer by layer."""
    flat_points = points.reshape(-1, points.shape[-2], points.shape[-1])
    flat_mask = mask.reshape(-1, points.shape[-2])
    rows = []
    for line_points, line_mask in zip(flat_points, flat_mask, strict=True):
        if not line_mask.any():
            rows.append(points.new_zeros(encoder.dim))
            continue
        feat = encoder.first(line_points[line_mask])
        pooled = feat.max(dim=0).values
        joined = torch.cat([feat, pooled.expand_as(feat)], dim=-1)
        rows.append(encoder.second(joined).max(dim=0).values)
    return torch.stack(rows).reshape(*points.shape[:-2], encoder.dim)


def _encoder() -> PointsEncoder:
    torch.manual_seed(0)
    encoder = PointsEncoder(6, 16).double()
    encoder.apply(init_weights)
    for norm in (encoder.first[1], encoder.second[1]):  # running statistics away from (0, 1)
        norm.running_mean.uniform_(-0.5, 0.5)
        norm.running_var.uniform_(0.5, 2.0)
    return encoder.eval()


def test_points_encoder_equals_the_per_polyline_pointnet_and_its_gradients() -> None:
    encoder = _encoder()
    points = torch.randn(3, 5, 7, 6, dtype=torch.float64)
    mask = torch.rand(3, 5, 7) > 0.4
    mask[0, 0] = False  # a polyline with no valid point gives zeros
    mask[1, 2] = False
    mask[1, 2, 3] = True  # a polyline of one point
    fast_in = points.clone().requires_grad_()
    slow_in = points.clone().requires_grad_()
    fast, slow = encoder(fast_in, mask), _reference(encoder, slow_in, mask)
    assert fast.shape == (3, 5, 16)
    torch.testing.assert_close(fast, slow, rtol=1e-12, atol=1e-12)
    assert torch.equal(fast[0, 0], torch.zeros(16, dtype=torch.float64))
    weights = torch.randn_like(fast)
    (fast * weights).sum().backward()
    (slow * weights).sum().backward()
    torch.testing.assert_close(fast_in.grad, slow_in.grad, rtol=1e-10, atol=1e-12)
    assert torch.equal(fast_in.grad[~mask], torch.zeros_like(fast_in.grad[~mask]))  # padding gets no gradient


def test_points_encoder_ignores_the_values_at_masked_points() -> None:
    encoder = _encoder()
    points = torch.randn(4, 9, 6, dtype=torch.float64)
    mask = torch.rand(4, 9) > 0.5
    garbage = torch.where(mask[..., None], points, torch.full_like(points, 1e6))
    torch.testing.assert_close(encoder(points, mask), encoder(garbage, mask), rtol=0, atol=0)
    assert torch.equal(encoder(points, torch.zeros_like(mask)), torch.zeros(4, 16, dtype=torch.float64))
