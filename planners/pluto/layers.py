"""Building blocks of the PLUTO-like planner: Fourier embedding, MLPs, masked PointNet, pre-norm attention blocks.

All blocks are padding-aware: a padded token never changes the output of a real one, and a fully padded
row never produces NaN (see :func:`safe_key_padding`).
"""

from __future__ import annotations

import math

import torch
from torch import nn


def init_weights(module: nn.Module) -> None:
    """PLUTO's init: xavier-uniform Linear/Conv weights with zero bias, LayerNorm (1, 0), Embedding N(0, 0.02)."""
    if isinstance(module, (nn.Linear, nn.Conv1d)):
        nn.init.xavier_uniform_(module.weight)
        if module.bias is not None:
            nn.init.zeros_(module.bias)
    elif isinstance(module, (nn.LayerNorm, nn.BatchNorm1d)):
        nn.init.ones_(module.weight)
        nn.init.zeros_(module.bias)
    elif isinstance(module, nn.Embedding):
        nn.init.normal_(module.weight, std=0.02)
    elif isinstance(module, nn.MultiheadAttention):
        if module.in_proj_weight is not None:
            nn.init.xavier_uniform_(module.in_proj_weight)
        if module.in_proj_bias is not None:
            nn.init.zeros_(module.in_proj_bias)


def safe_key_padding(padding: torch.Tensor) -> torch.Tensor:
    """Key-padding mask ``(..., K)`` bool (True = ignore) with fully padded rows un-padded.

    A row with every key padded would give NaN attention weights; such rows belong to padded queries whose
    output is discarded, so attending to the (zero) padding there is harmless.
    """
    return padding & ~padding.all(dim=-1, keepdim=True)


def mlp(dims: list[int], norm: bool = True, final_activation: bool = False) -> nn.Sequential:
    """Linear layers ``dims[0] -> ... -> dims[-1]`` with LayerNorm + ReLU between them."""
    layers: list[nn.Module] = []
    for i in range(len(dims) - 1):
        layers.append(nn.Linear(dims[i], dims[i + 1]))
        if i < len(dims) - 2 or final_activation:
            if norm:
                layers.append(nn.LayerNorm(dims[i + 1]))
            layers.append(nn.ReLU(inplace=True))
    return nn.Sequential(*layers)


class FourierEmbedding(nn.Module):
    """QCNet Fourier embedding of ``D`` scalars: ``(..., D) -> (..., dim)``.

    Per scalar x: learned frequencies f (``num_freq``), features ``[cos 2 pi f x, sin 2 pi f x, x]`` ->
    Linear-LN-ReLU-Linear, summed over the D scalars, then LN-ReLU-Linear.
    """

    def __init__(self, input_dim: int, dim: int, num_freq: int) -> None:
        super().__init__()
        self.freqs = nn.Embedding(input_dim, num_freq)
        self.per_dim = nn.ModuleList(
            [
                nn.Sequential(
                    nn.Linear(2 * num_freq + 1, dim), nn.LayerNorm(dim), nn.ReLU(inplace=True), nn.Linear(dim, dim)
                )
                for _ in range(input_dim)
            ]
        )
        self.out = nn.Sequential(nn.LayerNorm(dim), nn.ReLU(inplace=True), nn.Linear(dim, dim))

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        phase = x.unsqueeze(-1) * self.freqs.weight * (2 * math.pi)  # (..., D, num_freq)
        feats = torch.cat([phase.cos(), phase.sin(), x.unsqueeze(-1)], dim=-1)  # (..., D, 2F+1)
        total = sum(layer(feats[..., i, :]) for i, layer in enumerate(self.per_dim))
        return self.out(total)


class PointsEncoder(nn.Module):
    """PointNet over the valid points of each polyline: ``(..., P, C), mask (..., P) -> (..., dim)``.

    MLP C->dim->2dim (BatchNorm), concat with the max-pooled feature, MLP 4dim->2dim->dim, max-pool over points.
    Only valid points enter the layers (BatchNorm statistics included); polylines with no valid point give zeros.
    The valid points are gathered once into a line-major ``(V, C)`` table and max-pooled per polyline with
    ``torch.segment_reduce`` (its backward routes each gradient to the arg-max row, where ``scatter_reduce(...,
    "amax")``'s builds equality masks over the whole table), and the first Linear of the second MLP is split: its half
    on the pooled feature runs once per polyline instead of once per point (the same function, ~1.6x faster
    forward + backward on the map polygons than dense masking).
    """

    def __init__(self, in_dim: int, dim: int) -> None:
        super().__init__()
        self.first = nn.Sequential(
            nn.Linear(in_dim, dim), nn.BatchNorm1d(dim), nn.ReLU(inplace=True), nn.Linear(dim, 2 * dim)
        )
        self.second = nn.Sequential(
            nn.Linear(4 * dim, 2 * dim), nn.BatchNorm1d(2 * dim), nn.ReLU(inplace=True), nn.Linear(2 * dim, dim)
        )
        self.dim = dim

    def forward(self, points: torch.Tensor, mask: torch.Tensor) -> torch.Tensor:
        lead = points.shape[:-2]
        num_points = points.shape[-2]
        flat_mask = mask.reshape(-1, num_points)
        num_lines = flat_mask.shape[0]
        line, point = flat_mask.nonzero(as_tuple=True)  # the valid points, line-major (V,)
        if line.numel() == 0:
            return points.new_zeros(*lead, self.dim)
        valid_points = points.reshape(num_lines, num_points, points.shape[-1])[line, point]  # (V, C)
        lengths = flat_mask.sum(-1)  # (L,) valid points per line; the table is line-major
        feat = self.first(valid_points)  # (V, 2dim)
        pooled = _max_per_line(feat, lengths)  # (L, 2dim)
        # Linear([feat ; pooled]) = W_feat feat + W_pool pooled: the pooled half once per line, not once per point.
        project = self.second[0]
        weight_feat, weight_pool = project.weight.split(2 * self.dim, dim=1)
        hidden = nn.functional.linear(feat, weight_feat, project.bias)
        hidden = hidden + nn.functional.linear(pooled, weight_pool)[line]
        for layer in self.second[1:]:
            hidden = layer(hidden)
        return _max_per_line(hidden, lengths).reshape(*lead, self.dim)


def _max_per_line(feat: torch.Tensor, lengths: torch.Tensor) -> torch.Tensor:
    """``(L, C)``: the max over each line's consecutive rows of ``feat (V, C)`` (line-major; ``lengths (L,)``
    int64 rows per line, summing to V); lines with no row give 0."""
    pooled = torch.segment_reduce(feat, "max", lengths=lengths, unsafe=True)
    return torch.where((lengths > 0).unsqueeze(-1), pooled, pooled.new_zeros(()))


class DropPath(nn.Module):
    """Stochastic depth per sample (identity in eval mode or with ``p = 0``)."""

    def __init__(self, p: float) -> None:
        super().__init__()
        self.p = p

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        if not self.training or self.p == 0.0:
            return x
        keep = 1.0 - self.p
        shape = (x.shape[0],) + (1,) * (x.ndim - 1)
        return x * torch.empty(shape, dtype=x.dtype, device=x.device).bernoulli_(keep) / keep


class TransformerEncoderLayer(nn.Module):
    """Pre-norm self-attention block: ``x + DropPath(MHA(LN x))``, ``x + DropPath(MLP(LN x))`` (GELU, ratio 4)."""

    def __init__(self, dim: int, num_heads: int, drop_path: float = 0.0, dropout: float = 0.1) -> None:
        super().__init__()
        self.norm1 = nn.LayerNorm(dim)
        self.attn = nn.MultiheadAttention(dim, num_heads, dropout=dropout, batch_first=True)
        self.norm2 = nn.LayerNorm(dim)
        self.mlp = nn.Sequential(
            nn.Linear(dim, 4 * dim), nn.GELU(), nn.Dropout(dropout), nn.Linear(4 * dim, dim), nn.Dropout(dropout)
        )
        self.drop_path = DropPath(drop_path)

    def forward(self, x: torch.Tensor, padding: torch.Tensor | None = None) -> torch.Tensor:
        """``x (B, L, dim)``, ``padding (B, L)`` bool True = padded -> ``(B, L, dim)``."""
        h = self.norm1(x)
        mask = None if padding is None else safe_key_padding(padding)
        h = self.attn(h, h, h, key_padding_mask=mask, need_weights=False)[0]
        x = x + self.drop_path(h)
        return x + self.drop_path(self.mlp(self.norm2(x)))
