"""``PlutoNet``: the PLUTO-like planner as a plain ``nn.Module`` (tensors in, tensors out, knows no dataset)."""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Protocol

import torch
from torch import nn

from planners.pluto.decoder import AgentPredictionHead, PlanningDecoder
from planners.pluto.encoders import AgentHistoryEncoder, MapEncoder, StateAttentionEncoder, StaticObjectEncoder
from planners.pluto.layers import FourierEmbedding, TransformerEncoderLayer, init_weights, mlp


@dataclass(frozen=True)
class PlutoConfig:
    """Architecture hyper-parameters. ``mode_bin_width`` (m) = ``ref_length / num_modes`` (spec pitfall 8).

    ``cumulative_positions``: the trajectory heads give per-step displacements whose running sums are the
    positions (:class:`~planners.pluto.decoder.TrajectoryHead`). ``plan_along_reference``: the planning head's
    output is in the Frenet frame of its reference line (:func:`~planners.pluto.decoder.along_reference`).
    Both False = PLUTO's direct ego-frame regression. ``speed_prior`` (with ``cumulative_positions``): each
    planned step's longitudinal displacement is the ego's current speed x ``step_seconds`` plus the head's output, so
    a zero output drives on at the current speed and the head learns the change (the speed is read from the
    ``ego_state`` input itself, never dropped by the state dropout). ``trajectory_knots`` (0 = an output per step,
    PLUTO's): the trajectory heads give that many knots per channel and every step lies on their natural cubic
    spline (:class:`~planners.pluto.decoder.TrajectoryHead`). ``zero_init_heads``: the last layer of every trajectory
    head (planning and prediction; location, heading and velocity) starts at zero, so every planned step starts
    equal and learns from the same smooth targets instead of first undoing a random per-step output."""

    dim: int = 128
    num_heads: int = 4
    encoder_depth: int = 4
    decoder_depth: int = 4
    history_depth: int = 2
    num_modes: int = 12
    history_steps: int = 21
    future_steps: int = 80
    num_freq: int = 64
    drop_path: float = 0.2
    dropout: float = 0.1
    state_dropout: float = 0.75
    ref_length: float = 120.0
    cumulative_positions: bool = False
    plan_along_reference: bool = False
    speed_prior: bool = False
    step_seconds: float = 0.1
    trajectory_knots: int = 0
    zero_init_heads: bool = False

    def __post_init__(self) -> None:
        if self.dim % self.num_heads:
            raise ValueError(f"dim {self.dim} must be divisible by num_heads {self.num_heads}")
        if self.num_modes < 1 or self.future_steps < 1 or self.history_steps < 2 or self.ref_length <= 0:
            raise ValueError(f"invalid PlutoConfig {self}")
        if self.speed_prior and not self.cumulative_positions:
            raise ValueError("speed_prior needs cumulative_positions (the prior is a per-step displacement)")
        if self.trajectory_knots and not 2 <= self.trajectory_knots <= self.future_steps:
            raise ValueError(f"trajectory_knots must be 0 or in [2, future_steps], got {self.trajectory_knots}")
        if self.step_seconds <= 0:
            raise ValueError(f"step_seconds must be > 0, got {self.step_seconds}")
        for name in ("state_dropout", "dropout", "drop_path"):
            if not 0.0 <= getattr(self, name) < 1.0:
                raise ValueError(f"{name} must be in [0, 1), got {getattr(self, name)}")

    @property
    def mode_bin_width(self) -> float:
        """Arc length (m) covered by one longitudinal mode."""
        return self.ref_length / self.num_modes


#: Size presets. ``pluto``: the paper's planner (~4 M parameters). ``cpu``: small enough to train on 2 cores
#: (no dropout: on CPU the dropout masks cost ~10% of a step; no attention block in the agent-history encoder:
#: its 10-token attention over every agent was ~30% of a step, ``history_depth=0`` trains ~1.4x faster) and to
#: learn from ~1K samples in minutes: per-step displacements summed into positions in the Frenet frame of each
#: reference line (PLUTO's direct regression of 80 positions of up to ~100 m left val minADE at 23 m after 7 epochs,
#: worse than constant velocity's 8.1 m; this reaches ~2 m: docs/planner.md "Learning to drive on a CPU budget").
#: Both keep PLUTO's state dropout 0.75 on (v, a, steering): the paper's shortcut warning (Sec. I) is about exactly
#: these inputs, and a planner that reads its own acceleration extrapolates it in closed loop (docs/planner.md).
PRESETS: dict[str, PlutoConfig] = {
    "pluto": PlutoConfig(),
    "cpu": PlutoConfig(
        dim=64,
        encoder_depth=2,
        decoder_depth=2,
        history_depth=0,
        num_modes=6,
        num_freq=16,
        drop_path=0.0,
        dropout=0.0,
        cumulative_positions=True,
        plan_along_reference=True,
        zero_init_heads=True,
    ),
}


def preset_config(name: str, **overrides: Any) -> PlutoConfig:
    """The named preset with field overrides (e.g. ``future_steps``)."""
    if name not in PRESETS:
        raise ValueError(f"unknown preset '{name}'; choose one of {sorted(PRESETS)}")
    return replace(PRESETS[name], **overrides)


class PlutoInputs(Protocol):
    """The fields of ``planners.collate.PlutoBatch`` the network reads (B batch, N agents, M polygons, S static,
    R reference lines, Q points per line, P points per polyline, H history steps); ego frame, metres, radians."""

    ego_state: torch.Tensor  # (B, 7)
    agent_history: torch.Tensor  # (B, N, H-1, 9)
    agent_position: torch.Tensor  # (B, N, 2)
    agent_heading: torch.Tensor  # (B, N)
    agent_type: torch.Tensor  # (B, N) int64
    agent_valid: torch.Tensor  # (B, N) bool
    agent_mask: torch.Tensor  # (B, N) bool, True = real
    map_point_position: torch.Tensor  # (B, M, 3, P, 2)
    map_point_vector: torch.Tensor  # (B, M, 3, P, 2)
    map_point_orientation: torch.Tensor  # (B, M, 3, P)
    map_polygon_center: torch.Tensor  # (B, M, 3)
    map_polygon_type: torch.Tensor  # (B, M) int64
    map_polygon_on_route: torch.Tensor  # (B, M) bool
    map_polygon_tl_status: torch.Tensor  # (B, M) int64
    map_polygon_speed_limit: torch.Tensor  # (B, M)
    map_polygon_has_speed_limit: torch.Tensor  # (B, M) bool
    map_valid: torch.Tensor  # (B, M, P) bool
    map_mask: torch.Tensor  # (B, M) bool
    static_position: torch.Tensor  # (B, S, 2)
    static_heading: torch.Tensor  # (B, S)
    static_shape: torch.Tensor  # (B, S, 2)
    static_type: torch.Tensor  # (B, S) int64
    static_valid: torch.Tensor  # (B, S) bool
    static_mask: torch.Tensor  # (B, S) bool
    reference_position: torch.Tensor  # (B, R, Q, 2)
    reference_vector: torch.Tensor  # (B, R, Q, 2)
    reference_orientation: torch.Tensor  # (B, R, Q)
    reference_valid: torch.Tensor  # (B, R, Q) bool
    reference_mask: torch.Tensor  # (B, R) bool


@dataclass(frozen=True)
class PlutoOutput:
    """Network outputs, ego frame.

    Attributes:
        trajectory: ``(B, R, K, F, 6)`` [x, y, cos, sin, vx, vy] per reference line and mode; m, m/s (``B`` =
            the decoded samples, see :meth:`PlutoNet.forward`).
        score: ``(B, R, K)`` logits; padded lines are -1e6.
        prediction: ``(B, N, F, 6)`` agent futures relative to each agent's current position.
        hidden: ``(B, dim)`` projection of the ego token for the contrastive loss (not normalized).
        ego_token: ``(B, dim)`` the encoded ego token.
    """

    trajectory: torch.Tensor
    score: torch.Tensor
    prediction: torch.Tensor
    hidden: torch.Tensor
    ego_token: torch.Tensor


def _wrap(angle: torch.Tensor) -> torch.Tensor:
    return torch.remainder(angle + torch.pi, 2 * torch.pi) - torch.pi


class PlutoNet(nn.Module):
    """PLUTO-like planner: agent/ego/map/static encoders, a pre-norm scene encoder over
    ``[ego | agents | polygons | static]`` tokens with key-padding masks, a planning decoder and an
    agent-prediction head. Padded agents, polygons, static objects and reference lines do not change the output."""

    def __init__(self, config: PlutoConfig | None = None) -> None:
        super().__init__()
        self.config = config = config or PlutoConfig()
        d = config.dim
        self.history_encoder = AgentHistoryEncoder(
            d, config.num_heads, config.history_depth, config.history_steps, config.dropout
        )
        self.state_encoder = StateAttentionEncoder(d, config.num_heads, config.state_dropout)
        self.agent_type_embedding = nn.Embedding(4, d)
        self.map_encoder = MapEncoder(d, config.num_freq)
        self.static_encoder = StaticObjectEncoder(d, config.num_freq)
        self.pose_embedding = FourierEmbedding(3, d, config.num_freq)
        rates = torch.linspace(0, config.drop_path, config.encoder_depth).tolist()
        self.encoder = nn.ModuleList(
            [TransformerEncoderLayer(d, config.num_heads, rate, config.dropout) for rate in rates]
        )
        self.encoder_norm = nn.LayerNorm(d)
        self.prediction_head = AgentPredictionHead(
            d, config.future_steps, config.cumulative_positions, config.trajectory_knots
        )
        self.decoder = PlanningDecoder(
            d,
            config.num_heads,
            config.decoder_depth,
            config.num_modes,
            config.future_steps,
            config.num_freq,
            config.dropout,
            config.cumulative_positions,
            config.plan_along_reference,
            config.trajectory_knots,
        )
        self.hidden_proj = mlp([d, d, d], norm=False)
        self.apply(init_weights)
        if config.zero_init_heads:
            for head in (self.decoder.trajectory_head, self.prediction_head.head):
                for branch in (head.loc, head.yaw, head.vel):
                    nn.init.zeros_(branch[-1].weight)
                    nn.init.zeros_(branch[-1].bias)

    def forward(
        self, batch: PlutoInputs, num_decoded: int | None = None, map_rows: torch.Tensor | None = None
    ) -> PlutoOutput:
        """Encode every sample; run the prediction head and the planning decoder on the first ``num_decoded``
        (all when None). CIL passes ``2B`` for ``[anchors | positives | negatives]``: the negatives only enter the
        contrastive term, which reads the encoder's ego token, so their decoding would be wasted work. ``hidden`` and
        ``ego_token`` cover every sample; ``trajectory``, ``score`` and ``prediction`` the decoded ones.

        ``map_rows`` ``(B,)`` int64: sample ``i`` has sample ``map_rows[i]``'s map polygon geometry (points, vectors,
        orientations, centres, validity), so the map's PointNet runs once per distinct row; CIL passes
        ``[0 .. 2B-1, 0 .. B-1]`` (a negative changes agents or lights, never the map or the frame). In eval mode the
        output equals the unshared one exactly; in training mode BatchNorm's batch statistics count each distinct
        polygon once."""
        b = batch.ego_state.shape[0]
        n = batch.agent_position.shape[1]
        device = batch.ego_state.device
        ego = self.state_encoder(batch.ego_state)
        ego = ego + self.agent_type_embedding.weight[0]
        ego = ego + self.pose_embedding(torch.zeros(b, 3, device=device, dtype=ego.dtype))
        agent_keep = batch.agent_mask & batch.agent_valid
        agents = self.history_encoder(batch.agent_history)
        agents = agents + self.agent_type_embedding(batch.agent_type.clamp(0, 3))
        agent_pose = torch.cat([batch.agent_position, _wrap(batch.agent_heading).unsqueeze(-1)], dim=-1)
        agents = agents + self.pose_embedding(agent_pose)
        map_keep = batch.map_mask & batch.map_valid.any(-1)
        polygons = self.map_encoder(
            batch.map_point_position,
            batch.map_point_vector,
            batch.map_point_orientation,
            batch.map_polygon_center,
            batch.map_polygon_type,
            batch.map_polygon_on_route,
            batch.map_polygon_tl_status,
            batch.map_polygon_speed_limit,
            batch.map_polygon_has_speed_limit,
            batch.map_valid & batch.map_mask.unsqueeze(-1),
            map_rows,
        )
        center = batch.map_polygon_center
        polygons = polygons + self.pose_embedding(torch.cat([center[..., :2], _wrap(center[..., 2:])], dim=-1))
        static_keep = batch.static_mask & batch.static_valid
        static = self.static_encoder(batch.static_shape, batch.static_type)
        static_pose = torch.cat([batch.static_position, _wrap(batch.static_heading).unsqueeze(-1)], dim=-1)
        static = static + self.pose_embedding(static_pose)
        tokens = torch.cat([ego.unsqueeze(1), agents, polygons, static], dim=1)
        keep = torch.cat([torch.ones(b, 1, dtype=torch.bool, device=device), agent_keep, map_keep, static_keep], 1)
        tokens = tokens * keep.unsqueeze(-1)
        padding = ~keep
        for layer in self.encoder:
            tokens = layer(tokens, padding)
        tokens = self.encoder_norm(tokens)
        ego_token = tokens[:, 0]
        k = b if num_decoded is None else num_decoded
        prediction = self.prediction_head(tokens[:k, 1 : 1 + n])
        step_prior = None
        if self.config.speed_prior:
            step_prior = batch.ego_state[:k, 3].clamp(min=0.0) * self.config.step_seconds
        trajectory, score = self.decoder(
            batch.reference_position[:k],
            batch.reference_vector[:k],
            batch.reference_orientation[:k],
            batch.reference_valid[:k],
            batch.reference_mask[:k],
            tokens[:k],
            padding[:k],
            ego_token[:k],
            step_prior,
        )
        return PlutoOutput(trajectory, score, prediction, self.hidden_proj(ego_token), ego_token)

    def num_parameters(self) -> int:
        return sum(p.numel() for p in self.parameters())
