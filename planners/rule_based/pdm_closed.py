"""PDM-Closed-style planner (tuplan_garage), batched over scenarios AND proposals.

Per step: 15 proposals = 3 lateral offsets (0, -1, +1 m) of the route centerline x 5 IDM target-speed fractions
(0.2 .. 1.0 of the lane speed limit, 15 m/s if unknown). Each proposal is an IDM speed profile along its offset
path (agents, static objects and red-light stop lines ahead in the ego's lateral band, at constant path speed),
rolled out 4 s with the same batched LQR tracker and bicycle as the simulator (all ``B x 15`` at once), scored
PDM-style by :func:`planners.rule_based.scoring.score_rollouts` (agents forecast at constant speed and turn rate,
static objects, red-light lanes), and the best one (its 8 s IDM trajectory) is returned. Emergency brake: if the
chosen proposal has an at-fault collision within 2 s and the ego is at most 5 m/s, a proportional stop along its
path.

Simplifications against tuplan_garage (documented in docs/closed_loop.md, "Closed-loop simulator"): the centerline
follows the route lanes from the ego's lane (first successor otherwise) instead of a Dijkstra search over
roadblocks; the IDM leader is the nearest obstacle ahead whose lateral offset from the path overlaps the ego's
width; red lights put a stopped obstacle at the start of the red lane; TTC only counts obstacles ahead (< 30 deg);
TTC, drivable area and driving direction are checked every ``check_every`` steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import torch

from planners.rule_based import paths as _paths
from planners.rule_based.idm import IDMConfig, idm_acceleration
from planners.rule_based.paths import RoutePaths, path_poses, project_on_path
from planners.rule_based.scoring import (
    LON_ACCEL_BOUNDS,
    MAX_LON_JERK,
    MAX_YAW_ACCEL,
    MAX_YAW_RATE,
    Obstacles,
    ScoringConfig,
    forecast_agents,
    rect_overlap,
    red_light_lanes,
    red_light_obstacles,
    score_rollouts,
    simulate_proposals,
    static_obstacles,
)
from planners.sim.rollout import PlannerInput
from planners.sim.scenarios import ScenarioBatch
from planners.sim.state import SimState
from planners.sim.tracker import DEFAULT_LQR, LQRConfig

__all__ = [
    "LON_ACCEL_BOUNDS",
    "MAX_LON_JERK",
    "MAX_YAW_ACCEL",
    "MAX_YAW_RATE",
    "IDMPolicy",
    "PDMClosedPolicy",
    "PDMConfig",
    "RoutePaths",
    "build_route_paths",
    "path_poses",
    "project_on_path",
    "rect_overlap",
]


@dataclass(frozen=True)
class PDMConfig:
    """PDM-Closed settings (``pdm_closed_planner.yaml``). m, s, m/s."""

    lateral_offsets: tuple[float, ...] = (0.0, -1.0, 1.0)
    speed_fractions: tuple[float, ...] = (0.2, 0.4, 0.6, 0.8, 1.0)
    fallback_speed_limit: float = 15.0
    proposal_steps: int = 40
    output_steps: int = 80
    dt: float = 0.1
    idm: IDMConfig = field(default_factory=IDMConfig)
    centerline_length: float = 300.0
    centerline_spacing: float = 1.0
    lateral_ramp: float = 15.0
    ttc_shifts: tuple[float, ...] = (0.3, 0.6, 0.9)
    brake_time: float = 2.0
    brake_max_speed: float = 5.0
    brake_gain: float = 1.0
    check_every: int = 2
    weights: tuple[float, float, float] = (5.0, 5.0, 2.0)  # progress, TTC, comfort

    def __post_init__(self) -> None:
        if not self.lateral_offsets or not self.speed_fractions:
            raise ValueError("PDM needs at least one lateral offset and one speed fraction")
        if not 1 <= self.proposal_steps <= self.output_steps or self.check_every < 1:
            raise ValueError(f"invalid PDM config {self}: 1 <= proposal_steps <= output_steps, check_every >= 1")

    @property
    def num_proposals(self) -> int:
        return len(self.lateral_offsets) * len(self.speed_fractions)

    @property
    def scoring(self) -> ScoringConfig:
        """The PDM score's settings (speed-limit weight 0)."""
        w_p, w_t, w_c = self.weights
        return ScoringConfig(
            weights=(w_p, w_t, 0.0, w_c),
            ttc_shifts=self.ttc_shifts,
            ttc_every=self.check_every,
            area_every=self.check_every,
        )


def build_route_paths(batch: ScenarioBatch, config: PDMConfig = PDMConfig()) -> RoutePaths:
    """Centerlines from each expert's initial pose along its route (see :class:`RoutePaths`)."""
    return _paths.build_route_paths(
        batch, config.centerline_length, config.centerline_spacing, config.fallback_speed_limit
    )


class PDMClosedPolicy:
    """PDM-Closed-style planner (module docstring). Returns ``(B, output_steps + 1, 3)`` rear-axle poses."""

    def __init__(self, config: PDMConfig = PDMConfig(), tracker: LQRConfig = DEFAULT_LQR, score: bool = True) -> None:
        self.config, self.tracker, self.score = config, tracker, score
        self._batch: ScenarioBatch | None = None
        self._paths: RoutePaths | None = None
        self._static: Obstacles | None = None
        self._static_path: dict[str, torch.Tensor] | None = None
        self.num_emergency_brakes = 0

    def paths(self, batch: ScenarioBatch) -> RoutePaths:
        """The batch's route paths and static obstacles, built at the first call on a batch."""
        if self._batch is not batch:
            paths = build_route_paths(batch, self.config)
            static = static_obstacles(batch, self.config.proposal_steps + 1)
            s, lat = project_on_path(static.position[:, :, 0], paths.points, paths.spacing)
            self._static_path = {"s": s, "lateral": lat, "size": static.size, "valid": static.valid[..., 0]}
            self._batch, self._paths, self._static = batch, paths, static
        return self._paths

    def __call__(self, observation: PlannerInput) -> torch.Tensor:
        cfg = self.config
        batch, state = observation.batch, observation.state
        paths = self.paths(batch)
        b, dev = batch.batch_size, batch.device
        offsets = torch.tensor(cfg.lateral_offsets, dtype=torch.float64, device=dev)
        fractions = torch.tensor(cfg.speed_fractions, dtype=torch.float64, device=dev)
        n_o, n_f = len(offsets), len(fractions)

        s_ego, l_ego = (x[:, 0] for x in project_on_path(state.pose[:, None, :2], paths.points, paths.spacing))
        red = red_light_lanes(batch, paths, observation.log_steps)
        obstacles = self._obstacles(observation, paths, red)
        # Proposals: rows (B, n_o * n_f), offset-major.
        target = (paths.speed_limit[:, None] * fractions[None]).repeat(1, n_o)  # (B, Q)
        off = offsets.repeat_interleave(n_f)[None].expand(b, -1)
        speeds = self._idm_profiles(state, s_ego, off, target, obstacles)
        return self._select(observation, paths, s_ego, l_ego, off, speeds, red)

    def _obstacles(self, observation: PlannerInput, paths: RoutePaths, red: torch.Tensor) -> dict[str, torch.Tensor]:
        """IDM obstacles in path coordinates: ``s, lateral, v_s`` (B, O), ``length, width``, ``valid``: the agents
        now, the static objects, and a stopped zero-length obstacle at the start of each red path lane."""
        batch, k = observation.batch, observation.agent_step
        pos = batch.agent_position[:, :, k]
        s, lat = project_on_path(pos, paths.points, paths.spacing)
        x = (s / paths.spacing).floor().clamp(0, paths.points.shape[1] - 1).long()
        h = torch.gather(paths.heading, 1, x)
        vel = batch.agent_velocity[:, :, k]
        v_s = vel[..., 0] * torch.cos(h) + vel[..., 1] * torch.sin(h)
        size = batch.agent_size[:, :, k]
        st = self._static_path
        zeros = torch.zeros_like(paths.stop_s)
        return {
            "s": torch.cat([s, st["s"], paths.stop_s], 1),
            "lateral": torch.cat([lat, st["lateral"], zeros], 1),
            "v_s": torch.cat([v_s, torch.zeros_like(st["s"]), zeros], 1),
            "length": torch.cat([size[..., 0], st["size"][..., 0], zeros], 1),
            "width": torch.cat([size[..., 1], st["size"][..., 1], zeros + 4.0], 1),
            "valid": torch.cat([batch.agent_valid[:, :, k], st["valid"], red], 1),
        }

    def _idm_profiles(self, state: SimState, s_ego, off, target, obs) -> torch.Tensor:
        """Speeds ``(B, Q, output_steps + 1)`` of IDM along each offset path, obstacles at constant path speed."""
        cfg, veh_half_w, front = self.config, 2.297 / 2.0, 5.176 / 2.0 + 1.461
        lateral_hit = (obs["lateral"][:, None] - off[..., None]).abs() < veh_half_w + obs["width"][:, None] / 2.0
        # Obstacles ahead of the ego now in its lateral band (one behind that is faster would drive through the ego:
        # non-reactive log replay, not a leader). Keep only those: (B, Q, K), K = the most blocking ones.
        blocking = lateral_hit & obs["valid"][:, None] & (obs["s"] > s_ego[:, None])[:, None]
        k = max(int(blocking.sum(-1).max()), 1)
        order = torch.argsort((~blocking).to(torch.int8), dim=-1, stable=True)[..., :k]
        sel = torch.gather(blocking, 2, order)

        def pick(name: str) -> torch.Tensor:
            return torch.gather(obs[name][:, None].expand(-1, order.shape[1], -1), 2, order)

        s_a0, v_a, half = pick("s"), pick("v_s"), pick("length") / 2.0
        s = s_ego[:, None].expand_as(target).clone()
        v = state.velocity[:, None].expand_as(target).clamp(min=0.0).clone()
        out = [v]
        inf = torch.full_like(s_a0, math.inf)
        for j in range(cfg.output_steps):
            s_a = s_a0 + v_a * (j * cfg.dt)  # (B, Q, K)
            ahead = sel & (s_a > s[..., None])
            gap = torch.where(ahead, s_a - half - (s[..., None] + front), inf)
            g, idx = gap.min(-1)
            v_lead = torch.gather(v_a, 2, idx[..., None]).squeeze(-1)
            a = idm_acceleration(v, target, g, v_lead.clamp(min=0.0), cfg.idm)
            v = (v + a * cfg.dt).clamp(min=0.0)
            s = s + v * cfg.dt
            out.append(v)
        return torch.stack(out, -1)

    def _poses(self, paths, rows, s_ego, l_ego, off, speeds) -> torch.Tensor:
        """``(R, Q, K, 3)`` rear-axle poses along the offset paths for speed profiles ``(R, Q, K)``."""
        cfg = self.config
        s = s_ego[:, None, None] + torch.cat(
            [torch.zeros_like(speeds[..., :1]), torch.cumsum(speeds[..., 1:] * cfg.dt, -1)], -1
        )
        ramp = cfg.lateral_ramp
        u = ((s - s_ego[:, None, None]) / ramp).clamp(0.0, 1.0)
        uu = u * u
        lat = l_ego[:, None, None] + (off[..., None] - l_ego[:, None, None]) * (3.0 * uu - 2.0 * uu * u)
        dlat = (off[..., None] - l_ego[:, None, None]) * (6.0 * u - 6.0 * uu) / ramp
        r, q, kk = s.shape
        poses = path_poses(paths, rows, s.reshape(r, q * kk), lat.reshape(r, q * kk), dlat.reshape(r, q * kk))
        return poses.reshape(r, q, kk, 3)

    def _select(self, observation, paths, s_ego, l_ego, off, speeds, red) -> torch.Tensor:
        cfg = self.config
        b, q = speeds.shape[:2]
        rows = torch.arange(b, device=speeds.device)
        if not self.score or q == 1:
            return self._poses(paths, rows, s_ego, l_ego, off[:, :1], speeds[:, :1])[:, 0]
        n = cfg.proposal_steps
        state, veh = observation.state, observation.vehicle
        # All proposals' poses over the 4 s rollout; the full 8 s only for the chosen one.
        poses = self._poses(paths, rows, s_ego, l_ego, off, speeds[..., : n + 1])  # (B, Q, N + 1, 3)
        sim = simulate_proposals(state, poses, n, cfg.dt, self.tracker, veh)  # (B, Q, N + 1, 7)
        obstacles = Obstacles.concatenate(
            [
                forecast_agents(observation.batch, observation.step, n + 1, cfg.dt),
                self._static,
                red_light_obstacles(paths, red, n + 1),
            ]
        )
        s_centre, _ = project_on_path(state.center(veh.rear_to_center)[:, None], paths.points, paths.spacing)
        maps = [spec.scene.map for spec in observation.batch.scenarios]
        scores, collision_time = score_rollouts(sim, obstacles, paths, s_centre[:, 0], maps, cfg.scoring, veh, cfg.dt)
        best = scores.argmax(-1)
        chosen = self._poses(paths, rows, s_ego, l_ego, off[rows, best][:, None], speeds[rows, best][:, None])[:, 0]
        # Emergency brake: at-fault collision of the chosen proposal within brake_time at low speed.
        t_hit = collision_time[rows, best]
        brake = (t_hit <= cfg.brake_time) & (state.velocity <= cfg.brake_max_speed) & observation.active
        if brake.any():
            self.num_emergency_brakes += int(brake.sum())
            v = state.velocity.clamp(min=0.0)
            vs = [v]
            for _ in range(cfg.output_steps):
                a = (-cfg.brake_gain * v).clamp(min=LON_ACCEL_BOUNDS[0])
                v = (v + a * cfg.dt).clamp(min=0.0)
                vs.append(v)
            stop = self._poses(paths, rows, s_ego, l_ego, off[rows, best][:, None], torch.stack(vs, -1)[:, None])[:, 0]
            chosen = torch.where(brake[:, None, None], stop, chosen)
        return chosen


class IDMPolicy(PDMClosedPolicy):
    """IDM lane following: PDM's generator with one proposal (centerline, full speed limit), no scoring."""

    def __init__(self, config: PDMConfig = PDMConfig(lateral_offsets=(0.0,), speed_fractions=(1.0,))) -> None:
        if config.num_proposals != 1:
            raise ValueError("IDMPolicy takes one proposal (one offset, one speed fraction)")
        super().__init__(config, score=False)
