"""Token encoders of the PLUTO-like planner: agent history, ego state, map polygons, static objects."""

from __future__ import annotations

import torch
from torch import nn

from planners.pluto.layers import FourierEmbedding, PointsEncoder, TransformerEncoderLayer

#: Number of ego-state scalars the model reads: [x, y, yaw, v, a, steering].
STATE_CHANNELS = 6
#: Agent-history step features: [dx, dy, dvx, dvy, cos dpsi, sin dpsi, width, length, pair_valid].
HISTORY_CHANNELS = 9
#: Map point features: [p - center (2), vector (2), cos/sin (2), left - center (2), right - center (2)].
MAP_POINT_CHANNELS = 10


class AgentHistoryEncoder(nn.Module):
    """1-D conv + attention encoder over the history differences: ``(..., H-1, 9) -> (..., dim)``.

    Replaces PLUTO's neighbourhood-attention pyramid with the same I/O: a Conv1d tokenizer (k=3), a stride-2
    Conv1d downsampling, ``depth`` pre-norm self-attention layers over time, and the feature at the last time
    index fused (FPN-like) with the last full-resolution token. Invalid steps are zero rows whose
    ``pair_valid`` flag is 0, so each agent is encoded independently of the others.
    """

    def __init__(self, dim: int, num_heads: int, depth: int, history_steps: int, dropout: float = 0.1) -> None:
        super().__init__()
        hidden = dim // 2
        self.tokenizer = nn.Sequential(nn.Conv1d(HISTORY_CHANNELS, hidden, 3, padding=1), nn.GELU())
        self.down = nn.Conv1d(hidden, dim, 3, stride=2, padding=1)
        steps = (history_steps - 1 + 1) // 2
        self.time_embedding = nn.Parameter(torch.zeros(1, steps, dim))
        self.blocks = nn.ModuleList([TransformerEncoderLayer(dim, num_heads, 0.0, dropout) for _ in range(depth)])
        self.lateral = nn.Linear(hidden, dim)
        self.norm = nn.LayerNorm(dim)
        nn.init.normal_(self.time_embedding, std=0.02)

    def forward(self, history: torch.Tensor) -> torch.Tensor:
        lead = history.shape[:-2]
        x = history.reshape(-1, *history.shape[-2:]).transpose(1, 2)  # (L, 9, H-1)
        fine = self.tokenizer(x)  # (L, hidden, H-1)
        coarse = self.down(fine).transpose(1, 2) + self.time_embedding  # (L, T', dim)
        for block in self.blocks:
            coarse = block(coarse)
        out = self.norm(coarse[:, -1] + self.lateral(fine[:, :, -1]))
        return out.reshape(*lead, -1)


class StateAttentionEncoder(nn.Module):
    """PLUTO's ego-state encoder: ``(B, 6) -> (B, dim)``.

    Each scalar becomes a token (per-slot Linear(1, dim) + learned slot embedding); a learned query attends
    over them. In training, each of the tokens 3..5 (v, a, steering) is masked with prob ``state_dropout``;
    tokens 0..2 (x, y, yaw) are always visible. The dropout draws from torch's generator (seeded by Lightning).
    """

    def __init__(self, dim: int, num_heads: int, state_dropout: float) -> None:
        super().__init__()
        self.weight = nn.Parameter(torch.empty(STATE_CHANNELS, dim))
        self.bias = nn.Parameter(torch.zeros(STATE_CHANNELS, dim))
        self.slot_embedding = nn.Parameter(torch.zeros(STATE_CHANNELS, dim))
        self.query = nn.Parameter(torch.zeros(1, 1, dim))
        self.attn = nn.MultiheadAttention(dim, num_heads, batch_first=True)
        self.norm = nn.LayerNorm(dim)
        self.state_dropout = state_dropout
        nn.init.xavier_uniform_(self.weight)
        nn.init.normal_(self.slot_embedding, std=0.02)
        nn.init.normal_(self.query, std=0.02)

    def forward(self, state: torch.Tensor) -> torch.Tensor:
        tokens = state[:, :STATE_CHANNELS, None] * self.weight + self.bias + self.slot_embedding  # (B, 6, dim)
        padding = torch.zeros(state.shape[0], STATE_CHANNELS, dtype=torch.bool, device=state.device)
        if self.training and self.state_dropout > 0:
            padding[:, 3:] = torch.rand(state.shape[0], STATE_CHANNELS - 3, device=state.device) < self.state_dropout
        query = self.query.expand(state.shape[0], -1, -1)
        out = self.attn(query, tokens, tokens, key_padding_mask=padding, need_weights=False)[0]
        return self.norm(out[:, 0])


def map_point_features(
    point_position: torch.Tensor, point_vector: torch.Tensor, point_orientation: torch.Tensor, center: torch.Tensor
) -> torch.Tensor:
    """The 10 PLUTO point features ``(B, M, P, 10)`` from ``(B, M, 3, P, 2)`` points, ``(B, M, 3)`` centers.

    [centerline point - polygon center, centerline segment vector, cos/sin of its orientation,
    left point - centerline point, right point - centerline point]; metres, ego frame.
    """
    centerline = point_position[:, :, 0]
    orientation = point_orientation[:, :, 0]
    return torch.cat(
        [
            centerline - center[:, :, None, :2],
            point_vector[:, :, 0],
            torch.stack([orientation.cos(), orientation.sin()], dim=-1),
            point_position[:, :, 1] - centerline,
            point_position[:, :, 2] - centerline,
        ],
        dim=-1,
    )


class MapEncoder(nn.Module):
    """Polygon tokens ``(B, M, dim)``: PointNet on the 10 point features + type, on-route, traffic-light and
    speed-limit embeddings (Fourier embedding of the limit in m/s, or a learned "unknown" vector)."""

    def __init__(self, dim: int, num_freq: int) -> None:
        super().__init__()
        self.points = PointsEncoder(MAP_POINT_CHANNELS, dim)
        self.type_embedding = nn.Embedding(3, dim)
        self.route_embedding = nn.Embedding(2, dim)
        self.light_embedding = nn.Embedding(4, dim)
        self.speed_embedding = FourierEmbedding(1, dim, num_freq)
        self.unknown_speed = nn.Parameter(torch.zeros(dim))

    def forward(
        self,
        point_position: torch.Tensor,
        point_vector: torch.Tensor,
        point_orientation: torch.Tensor,
        polygon_center: torch.Tensor,
        polygon_type: torch.Tensor,
        on_route: torch.Tensor,
        tl_status: torch.Tensor,
        speed_limit: torch.Tensor,
        has_speed_limit: torch.Tensor,
        valid: torch.Tensor,
        rows: torch.Tensor | None = None,
    ) -> torch.Tensor:
        """``rows`` ``(B,)`` int64 (None: every sample its own): sample ``i``'s polygon geometry is sample
        ``rows[i]``'s, so the PointNet runs once per distinct row (CIL negatives share their anchor's map); the
        type, route, light and speed-limit embeddings stay each sample's own."""
        if rows is None:
            x = self.points(map_point_features(point_position, point_vector, point_orientation, polygon_center), valid)
        else:
            source, inverse = torch.unique(rows, return_inverse=True)
            feats = map_point_features(
                point_position[source], point_vector[source], point_orientation[source], polygon_center[source]
            )
            x = self.points(feats, valid[source])[inverse]
        x = x + self.type_embedding(polygon_type) + self.route_embedding(on_route.long())
        x = x + self.light_embedding(tl_status)
        speed = self.speed_embedding(torch.nan_to_num(speed_limit).unsqueeze(-1))
        return x + torch.where(has_speed_limit.unsqueeze(-1), speed, self.unknown_speed.expand_as(speed))


class StaticObjectEncoder(nn.Module):
    """Static-object tokens ``(B, S, dim)``: Fourier embedding of (width, length) in m + type embedding (4)."""

    def __init__(self, dim: int, num_freq: int) -> None:
        super().__init__()
        self.shape_embedding = FourierEmbedding(2, dim, num_freq)
        self.type_embedding = nn.Embedding(4, dim)

    def forward(self, shape: torch.Tensor, static_type: torch.Tensor) -> torch.Tensor:
        return self.shape_embedding(shape) + self.type_embedding(static_type)
