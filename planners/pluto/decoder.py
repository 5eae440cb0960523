"""Planning decoder (reference-line x longitudinal-mode queries) and the agent-prediction head."""

from __future__ import annotations

import numpy as np
import torch
from torch import nn

from planners.pluto.layers import FourierEmbedding, PointsEncoder, mlp, safe_key_padding

#: Reference-line point features: [p - first point (2), segment vector (2), cos/sin orientation (2)].
REFERENCE_POINT_CHANNELS = 6


def spline_basis(future_steps: int, knots: int) -> torch.Tensor:
    """``(future_steps, knots)`` float32: the natural cubic spline through ``knots`` values at evenly spaced steps
    ``1 .. future_steps`` (first and last step included), evaluated at every step; ``basis @ values`` interpolates.
    Built with scipy's ``CubicSpline`` (the spline of the identity's columns)."""
    from scipy.interpolate import CubicSpline

    if not 2 <= knots <= future_steps:
        raise ValueError(f"knots must be in [2, future_steps={future_steps}], got {knots}")
    times = knot_steps(future_steps, knots)
    basis = CubicSpline(times, np.eye(knots), bc_type="natural")(np.arange(1, future_steps + 1, dtype=np.float64))
    return torch.as_tensor(basis, dtype=torch.float32)


def knot_steps(future_steps: int, knots: int) -> np.ndarray:
    """``(knots,)`` float64: the step (1-based, fractional) of each knot, evenly from 1 to ``future_steps``."""
    return np.linspace(1.0, float(future_steps), knots)


class TrajectoryHead(nn.Module):
    """Three MLPs (dim -> 2dim -> 2F) giving ``(..., F, 6)`` = [x, y, cos, sin, vx, vy].

    ``cumulative``: the location MLP gives per-step displacements (m per step) and the positions are their
    cumulative sums, so a metre-scale future is a sum of O(1) outputs instead of outputs of tens of metres
    (PLUTO regresses the positions directly).

    ``knots`` (0 = one output per step, PLUTO's): each MLP gives ``knots`` values per channel at evenly spaced steps
    (:func:`knot_steps`) and every step is read off their natural cubic spline (:func:`spline_basis`), so a plan
    cannot zig-zag from one 0.1 s step to the next (the tracker turns such noise into jerk and steering). With
    ``cumulative`` the location outputs are the displacements between knots.
    """

    def __init__(self, dim: int, future_steps: int, cumulative: bool = False, knots: int = 0) -> None:
        super().__init__()
        self.future_steps = future_steps
        self.cumulative = cumulative
        self.knots = knots
        width = knots or future_steps
        self.loc = mlp([dim, 2 * dim, 2 * width])
        self.yaw = mlp([dim, 2 * dim, 2 * width])
        self.vel = mlp([dim, 2 * dim, 2 * width])
        if knots:
            self.register_buffer("basis", spline_basis(future_steps, knots), persistent=False)
            steps = torch.as_tensor(knot_steps(future_steps, knots), dtype=torch.float32)
            self.register_buffer("elapsed", torch.diff(steps, prepend=steps.new_zeros(1)), persistent=False)
        else:
            self.register_buffer("elapsed", torch.ones(future_steps), persistent=False)

    def forward(self, x: torch.Tensor, step_prior: torch.Tensor | None = None) -> torch.Tensor:
        """``step_prior`` (cumulative only): per-step longitudinal displacement (m) added to every step's output
        before the running sum, broadcast against ``x.shape[:-1]`` (the ego's speed x dt: the outputs are then the
        residuals to driving on at the current speed)."""
        width = self.knots or self.future_steps
        shape = (*x.shape[:-1], width, 2)
        loc = self.loc(x).view(shape)
        if step_prior is not None:
            if not self.cumulative:
                raise ValueError("a longitudinal step prior needs cumulative positions")
            prior = step_prior[..., None, None] * self.elapsed[:, None]  # (..., width, 1): m since the last output
            loc = torch.cat([loc[..., :1] + prior, loc[..., 1:]], -1)
        if self.cumulative:
            loc = loc.cumsum(dim=-2)
        out = torch.cat([loc, self.yaw(x).view(shape), self.vel(x).view(shape)], dim=-1)
        if self.knots:
            out = torch.einsum("fk,...kc->...fc", self.basis, out)
        return out


def along_reference(
    local: torch.Tensor, reference_position: torch.Tensor, reference_valid: torch.Tensor
) -> torch.Tensor:
    """Trajectories given in each reference line's Frenet frame -> the ego frame.

    Args:
        local: ``(B, R, K, F, 6)`` per (line, mode): [arc length s (m, from the line's first point), lateral offset
            d (m, left positive), cos/sin of the heading relative to the line's tangent at s, velocity (m/s) along /
            across the tangent].
        reference_position: ``(B, R, Q, 2)`` line points, ego frame, m; a valid prefix of at least 2 points for a
            usable line (a line with fewer points runs along +x from its first point).
        reference_valid: ``(B, R, Q)`` bool.

    Returns:
        ``(B, R, K, F, 6)`` [x, y, cos, sin, vx, vy] in the ego frame: the point at arc ``s`` on the polyline
        (linearly extrapolated along the first / last segment outside it) plus ``d`` along its left normal; the
        heading and velocity rotated by the tangent. Differentiable in ``local``.
    """
    b, r, k, f, _ = local.shape
    # one split, not four slices: the backward of a slice allocates a zero tensor of the whole input per slice
    along, lateral, heading, velocity = local.split([1, 1, 2, 2], dim=-1)
    pos = reference_position.to(local.dtype)
    seg = pos[:, :, 1:] - pos[:, :, :-1]  # (B, R, Q-1, 2)
    seg_valid = reference_valid[:, :, 1:] & reference_valid[:, :, :-1]
    length = seg.norm(dim=-1) * seg_valid
    start = torch.cat([torch.zeros_like(length[..., :1]), length.cumsum(-1)[..., :-1]], -1)  # (B, R, Q-1)
    num_seg = seg_valid.sum(-1)  # (B, R)
    # Invalid segments sort after every arc length, so the search only lands on valid ones.
    start = torch.where(seg_valid, start, torch.full_like(start, torch.finfo(start.dtype).max))
    arc = along.reshape(b, r, k * f)
    index = torch.searchsorted(start.contiguous(), arc.contiguous(), right=True) - 1
    index = torch.minimum(index.clamp(min=0), (num_seg - 1).clamp(min=0)[..., None])  # (B, R, K*F)
    fallback = torch.tensor([1.0, 0.0], dtype=local.dtype, device=local.device)
    direction = torch.where(length[..., None] > 1e-6, seg / length.clamp(min=1e-6)[..., None], fallback)
    gather = index[..., None].expand(-1, -1, -1, 2)
    tangent = torch.gather(direction, 2, gather)  # (B, R, K*F, 2)
    origin = torch.gather(pos[:, :, :-1], 2, gather)
    offset = arc - torch.gather(start, 2, index).masked_fill(num_seg[..., None] == 0, 0.0)
    normal = torch.stack([-tangent[..., 1], tangent[..., 0]], -1)
    tangent, normal, origin = (x.reshape(b, r, k, f, 2) for x in (tangent, normal, origin))
    offset = offset.reshape(b, r, k, f, 1)
    xy = origin + offset * tangent + lateral * normal

    def rotate(v: torch.Tensor) -> torch.Tensor:
        first, second = v.split(1, dim=-1)
        return first * tangent + second * normal

    return torch.cat([xy, rotate(heading), rotate(velocity)], -1)


class DecoderLayer(nn.Module):
    """One planning-decoder layer over queries ``(B, R, K, dim)``, all pre-norm with residuals:
    (a) self-attention across reference lines per mode, (b) self-attention across modes per line (learned
    mode position embedding on q and k), (c) cross-attention to the scene tokens, (d) ReLU FFN (ratio 4)."""

    def __init__(self, dim: int, num_heads: int, dropout: float) -> None:
        super().__init__()
        self.norm_r = nn.LayerNorm(dim)
        self.attn_r = nn.MultiheadAttention(dim, num_heads, dropout=dropout, batch_first=True)
        self.norm_m = nn.LayerNorm(dim)
        self.attn_m = nn.MultiheadAttention(dim, num_heads, dropout=dropout, batch_first=True)
        self.norm_c = nn.LayerNorm(dim)
        self.attn_c = nn.MultiheadAttention(dim, num_heads, dropout=dropout, batch_first=True)
        self.norm_f = nn.LayerNorm(dim)
        self.ffn = nn.Sequential(
            nn.Linear(dim, 4 * dim), nn.ReLU(inplace=True), nn.Dropout(dropout), nn.Linear(4 * dim, dim)
        )
        self.dropout = nn.Dropout(dropout)

    def forward(
        self,
        query: torch.Tensor,
        lines: PackedLines,
        mode_embedding: torch.Tensor,
        memory: torch.Tensor,
        memory_padding: torch.Tensor,
    ) -> torch.Tensor:
        """``query (P, K, dim)``: the queries of the ``P`` real reference lines (:class:`PackedLines`),
        ``mode_embedding (K, dim)``, ``memory (B, L, dim)``, ``memory_padding (B, L)`` (True = padded) ->
        ``(P, K, dim)``."""
        p, k, d = query.shape
        b, r = lines.padding.shape
        # (a) across lines, one sequence per (sample, mode): the padded lines are keys no query attends to
        x = lines.unpack(query).transpose(1, 2).reshape(b * k, r, d)
        h = self.norm_r(x)
        pad = safe_key_padding(lines.padding).repeat_interleave(k, dim=0)
        across = self.attn_r(h, h, h, key_padding_mask=pad, need_weights=False)[0]
        x = query + self.dropout(lines.pack(across.reshape(b, k, r, d).transpose(1, 2)))
        # (b) across modes, one sequence per line
        h = self.norm_m(x)
        qk = h + mode_embedding
        x = x + self.dropout(self.attn_m(qk, qk, h, need_weights=False)[0])
        # (c) cross-attention to the scene, the queries of each sample's lines together
        h = lines.unpack(self.norm_c(x)).reshape(b, r * k, d)
        mem_pad = safe_key_padding(memory_padding)
        cross = self.attn_c(h, memory, memory, key_padding_mask=mem_pad, need_weights=False)[0]
        x = x + self.dropout(lines.pack(cross.reshape(b, r, k, d)))
        # (d) FFN
        return x + self.dropout(self.ffn(self.norm_f(x)))


class PackedLines:
    """The real reference lines of a batch: ``padding (B, R)`` bool (True = a padded line) and the flat index
    ``(P,)`` of each of the ``P`` real ones in ``B * R``. The planning decoder runs its per-line work (the layers'
    mode attention and FFN, the heads) on the ``P`` lines only: a batch pads every sample to its most lines, and
    the padded lines' outputs are discarded (scored -1e6)."""

    def __init__(self, padding: torch.Tensor) -> None:
        self.padding = padding
        self.index = (~padding).flatten().nonzero().squeeze(1)
        self.sample = self.index // padding.shape[1]

    def pack(self, dense: torch.Tensor) -> torch.Tensor:
        """``(B, R, ...)`` -> ``(P, ...)``, the real lines'."""
        return dense.flatten(0, 1).index_select(0, self.index)

    def unpack(self, packed: torch.Tensor, fill: float = 0.0) -> torch.Tensor:
        """``(P, ...)`` -> ``(B, R, ...)``, ``fill`` on the padded lines."""
        b, r = self.padding.shape
        dense = packed.new_full((b * r, *packed.shape[1:]), fill)
        return dense.index_copy(0, self.index, packed).view(b, r, *packed.shape[1:])


class PlanningDecoder(nn.Module):
    """Lateral (reference line) x longitudinal (mode) queries -> trajectories ``(B, R, K, F, 6)``, scores ``(B, R, K)``.

    The lateral query of a line is a PointNet over its points plus the Fourier embedding of its first pose; the
    query of (line r, mode m) is ``Linear([lateral_r ; mode_m])``. After the decoder layers each query is
    concatenated with the ego encoder token (PLUTO's ``cat_x``) before the heads. Padded lines score -1e6.
    ``along_reference_lines``: the head's output is read in the Frenet frame of the query's line
    (:func:`along_reference`) instead of the ego frame (PLUTO), so a plan that follows its line is the zero-offset
    output and little data suffices to stay in the lane.
    """

    def __init__(
        self,
        dim: int,
        num_heads: int,
        depth: int,
        num_modes: int,
        future_steps: int,
        num_freq: int,
        dropout: float,
        cumulative: bool = False,
        along_reference_lines: bool = False,
        knots: int = 0,
    ) -> None:
        super().__init__()
        self.num_modes = num_modes
        self.along_reference_lines = along_reference_lines
        self.line_encoder = PointsEncoder(REFERENCE_POINT_CHANNELS, dim)
        self.line_pose = FourierEmbedding(3, dim, num_freq)
        self.mode_queries = nn.Embedding(num_modes, dim)
        self.mode_position = nn.Embedding(num_modes, dim)
        self.query_proj = nn.Linear(2 * dim, dim)
        self.layers = nn.ModuleList([DecoderLayer(dim, num_heads, dropout) for _ in range(depth)])
        self.norm = nn.LayerNorm(dim)
        self.cat_x = nn.Linear(2 * dim, dim)
        self.trajectory_head = TrajectoryHead(dim, future_steps, cumulative, knots)
        self.score_head = mlp([dim, dim, 1])

    def forward(
        self,
        reference_position: torch.Tensor,
        reference_vector: torch.Tensor,
        reference_orientation: torch.Tensor,
        reference_valid: torch.Tensor,
        reference_mask: torch.Tensor,
        memory: torch.Tensor,
        memory_padding: torch.Tensor,
        ego_token: torch.Tensor,
        step_prior: torch.Tensor | None = None,
    ) -> tuple[torch.Tensor, torch.Tensor]:
        """``step_prior`` ``(B,)``: see :meth:`TrajectoryHead.forward` (None: none)."""
        b, r = reference_mask.shape
        first = reference_position[:, :, :1]
        feats = torch.cat(
            [
                reference_position - first,
                reference_vector,
                torch.stack([reference_orientation.cos(), reference_orientation.sin()], dim=-1),
            ],
            dim=-1,
        )
        point_valid = reference_valid & reference_mask.unsqueeze(-1)
        lines = PackedLines(~reference_mask)
        first_pose = torch.cat([reference_position[:, :, 0], reference_orientation[:, :, :1]], dim=-1)
        lateral = self.line_encoder(lines.pack(feats), lines.pack(point_valid)) + self.line_pose(lines.pack(first_pose))
        p, k, d = lateral.shape[0], self.num_modes, lateral.shape[-1]
        query = torch.cat([lateral.unsqueeze(1).expand(p, k, d), self.mode_queries.weight.expand(p, k, d)], dim=-1)
        query = self.query_proj(query)  # (P, K, dim)
        for layer in self.layers:
            query = layer(query, lines, self.mode_position.weight, memory, memory_padding)
        query = self.norm(query)
        query = self.cat_x(torch.cat([query, ego_token[lines.sample, None].expand_as(query)], dim=-1))
        prior = None if step_prior is None else step_prior[lines.sample, None]
        trajectory = self.trajectory_head(query, prior)  # (P, K, F, 6)
        if self.along_reference_lines:
            line_points = lines.pack(reference_position).unsqueeze(1), lines.pack(point_valid).unsqueeze(1)
            trajectory = along_reference(trajectory.unsqueeze(1), *line_points).squeeze(1)
        score = self.score_head(query).squeeze(-1)  # (P, K)
        return lines.unpack(trajectory), lines.unpack(score, fill=-1e6)


class AgentPredictionHead(nn.Module):
    """Agent futures ``(B, N, F, 6)`` = [x, y, cos, sin, vx, vy] relative to each agent's current position,
    from the encoded agent tokens ``(B, N, dim)``."""

    def __init__(self, dim: int, future_steps: int, cumulative: bool = False, knots: int = 0) -> None:
        super().__init__()
        self.head = TrajectoryHead(dim, future_steps, cumulative, knots)

    def forward(self, agent_tokens: torch.Tensor) -> torch.Tensor:
        return self.head(agent_tokens)
