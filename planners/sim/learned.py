"""Adapter from a learned planner (``module.plan(batch)``) to the simulator's policy contract, with PLUTO's optional
rule-based post-processing of its candidates (spec §6)."""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import Any, Literal, NamedTuple

import torch

from planners.rule_based.constant_velocity import constant_velocity_plan
from planners.rule_based.paths import RoutePaths, build_route_paths, project_on_path
from planners.rule_based.scoring import (
    PLUTO_SCORING,
    Obstacles,
    ScoringConfig,
    forecast_agents,
    red_light_lanes,
    red_light_obstacles,
    score_rollouts,
    simulate_proposals,
    static_obstacles,
)
from planners.sim.rollout import PlannerInput, observation_samples
from planners.sim.scenarios import ScenarioBatch
from planners.sim.state import SimState
from planners.sim.tracker import DEFAULT_LQR, LQRConfig
from surround_aug.datatypes import Sample
from surround_aug.geometry.se2_torch import wrap_angle

#: Logits at or below this are padded reference lines (PlutoModule pads with -1e6).
PADDED_LOGIT = -1e5


class Plan(NamedTuple):
    """What a learned planner's ``plan(batch)`` returns, ego frame (origin = the ego's box centre now, x = its
    heading), m and rad.

    Attributes:
        trajectory: ``(B, F, 3)`` [x, y, yaw] of the argmax-scored candidate ("pure learning").
        candidates: ``(B, R, K, F, 3)`` every (reference line, mode) candidate.
        scores: ``(B, R, K)`` logits; padded lines at most :data:`PADDED_LOGIT`.
        agent_poses: ``(B, N, F + 1, 3)`` the encoded agents' poses now (step 0) and the model's forecast of them
            (box centres), or None.
        agent_size: ``(B, N, 2)`` (length, width) of those agents, or None.
        agent_valid: ``(B, N)`` bool, real agents present now, or None.
    """

    trajectory: torch.Tensor
    candidates: torch.Tensor
    scores: torch.Tensor
    agent_poses: torch.Tensor | None = None
    agent_size: torch.Tensor | None = None
    agent_valid: torch.Tensor | None = None


def predicted_obstacles(plan: Plan, state: SimState, rear_to_center: float, num_steps: int) -> Obstacles:
    """The model's agent forecasts as scene-frame obstacles over ``num_steps`` rollout steps (step 0 = now;
    step ``j`` = the prediction's step ``j``, held at its last step beyond the forecast)."""
    poses, size, valid = plan.agent_poses, plan.agent_size, plan.agent_valid
    if poses is None or size is None or valid is None:
        raise ValueError(
            "post-processing with agent_forecast='model' needs plan() to return agent_poses, agent_size and "
            "agent_valid (planners.sim.learned.Plan); use agent_forecast='constant_velocity' for a planner without "
            "agent predictions"
        )
    b = poses.shape[0]
    device = state.heading.device  # the simulator's (the model may run elsewhere)
    poses, size, valid = poses.to(device, torch.float64), size.to(device), valid.to(device)
    index = torch.arange(num_steps, device=poses.device).clamp(max=poses.shape[2] - 1)
    ego_frame = poses[:, :, index]  # (B, N, num_steps, 3)
    centre = state.center(rear_to_center).to(torch.float64).reshape(b, 1, 1, 2)
    heading = state.heading.to(torch.float64).reshape(b, 1, 1)
    c, s = torch.cos(heading), torch.sin(heading)
    x = centre[..., 0] + c * ego_frame[..., 0] - s * ego_frame[..., 1]
    y = centre[..., 1] + s * ego_frame[..., 0] + c * ego_frame[..., 1]
    return Obstacles(
        position=torch.stack([x, y], -1),
        heading=wrap_angle(heading + ego_frame[..., 2]),
        size=size.to(torch.float64),
        valid=valid[..., None].expand(-1, -1, num_steps),
        static=torch.zeros_like(valid),
    )


def ego_to_scene_rear_axle(trajectory: torch.Tensor, state: SimState, rear_to_center: float) -> torch.Tensor:
    """``(B, ..., F, 3)`` box-centre poses in each ego frame (origin = the ego's box centre now, x = its heading) to
    rear-axle poses in the scene frame, same shape (``state`` is ``(B,)``)."""
    traj = trajectory.to(torch.float64)
    extra = traj.ndim - 2
    centre = state.center(rear_to_center).reshape(-1, *([1] * extra), 2)
    heading = state.heading.reshape(-1, *([1] * extra))
    c, s = torch.cos(heading), torch.sin(heading)
    x = centre[..., 0] + c * traj[..., 0] - s * traj[..., 1]
    y = centre[..., 1] + s * traj[..., 0] + c * traj[..., 1]
    h = wrap_angle(heading + traj[..., 2])
    return torch.stack([x - rear_to_center * torch.cos(h), y - rear_to_center * torch.sin(h), h], -1)


def ego_frame_to_rear_axle(trajectory: torch.Tensor, observation: PlannerInput) -> torch.Tensor:
    """``(B, F, 3)`` box-centre poses in the ego frame (origin = the ego's box centre now, x = its heading) to
    ``(B, F + 1, 3)`` rear-axle poses in the scene frame, the current rear-axle pose prepended."""
    state = observation.state
    rear = ego_to_scene_rear_axle(trajectory, state, observation.vehicle.rear_to_center)
    return torch.cat([state.pose[:, None], rear], 1)


@dataclass(frozen=True)
class PostProcessConfig:
    """PLUTO's rule-based refinement (``pluto_planner.yaml``, TrajectoryEvaluator). s, m/s, m/s^2.

    Attributes:
        top_k: candidates kept by logit (learned score = softmax over them).
        learned_weight: total = rule score + ``learned_weight`` x learned score.
        rollout_steps: LQR + bicycle rollout of each candidate (40 x 0.1 s = 4 s).
        scoring: the PDM-style score's settings (PLUTO's weights 5/5/2/2 over 14).
        agent_forecast: the agents the candidates are scored against: ``model`` (PLUTO's: the planner's own
            agent predictions, :func:`predicted_obstacles`) or ``constant_velocity`` (the logged agents' current
            states extrapolated at constant speed and turn rate, for a planner that predicts no agents).
        brake_max_speed: emergency brake only at or below this speed.
        brake_decel / brake_hard_decel: the braking rollout's deceleration limit / constant deceleration when the
            collision is closer than ``v / 4.05 + 0.5`` s.
    """

    top_k: int = 20
    learned_weight: float = 0.3
    rollout_steps: int = 40
    scoring: ScoringConfig = PLUTO_SCORING
    agent_forecast: Literal["model", "constant_velocity"] = "model"
    brake_max_speed: float = 8.0
    brake_decel: float = 4.0
    brake_hard_decel: float = 4.5
    dt: float = 0.1

    def __post_init__(self) -> None:
        if self.top_k < 1 or self.rollout_steps < 1 or self.learned_weight < 0 or self.dt <= 0:
            raise ValueError(f"invalid post-processing config {self}")
        if self.agent_forecast not in ("model", "constant_velocity"):
            raise ValueError(f"agent_forecast must be 'model' or 'constant_velocity', got {self.agent_forecast!r}")


def retime_along(poses: torch.Tensor, arc: torch.Tensor) -> torch.Tensor:
    """Poses ``(B, M, 3)`` at arc lengths ``arc (B, M)`` (m, from pose 0) along the polylines ``poses (B, N, 3)``
    (held at the last pose past the end)."""
    xy = poses[..., :2]
    cum = torch.cat([torch.zeros_like(xy[:, :1, 0]), torch.cumsum(torch.linalg.norm(xy.diff(dim=1), dim=-1), 1)], 1)
    n = poses.shape[1]
    hi = torch.searchsorted(cum.contiguous(), arc.contiguous()).clamp(1, n - 1)
    lo = hi - 1
    c_lo, c_hi = torch.gather(cum, 1, lo), torch.gather(cum, 1, hi)
    frac = ((arc - c_lo) / (c_hi - c_lo).clamp(min=1e-9)).clamp(0.0, 1.0)
    p_lo = torch.gather(poses, 1, lo[..., None].expand(-1, -1, 3))
    p_hi = torch.gather(poses, 1, hi[..., None].expand(-1, -1, 3))
    out_xy = p_lo[..., :2] + frac[..., None] * (p_hi[..., :2] - p_lo[..., :2])
    h = wrap_angle(p_lo[..., 2] + frac * wrap_angle(p_hi[..., 2] - p_lo[..., 2]))
    return torch.cat([out_xy, h[..., None]], -1)


class LearnedPlannerPolicy:
    """Calls ``module.plan(collate([featurizer(sample) ...]))`` once per step for the whole batch.

    ``module.plan(batch) -> Plan`` (:class:`Plan`; PlutoModule's). A sample the featurizer rejects (returns None)
    gets a constant-velocity plan for that step, counted in :attr:`num_fallbacks` (never silently).

    ``post_process=None``: the module's argmax trajectory ("pure learning", "PLUTO w/o refine."). With a
    :class:`PostProcessConfig` (PLUTO's hybrid planner, spec §6, the experiments' default): the top-k candidates by
    logit are rolled out 4 s with the simulator's LQR + bicycle (``B x k`` at once), scored by
    :func:`planners.rule_based.scoring.score_rollouts` (PDM-Closed's scorer) against the model's own agent
    predictions (``agent_forecast="model"``; or the logged agents at constant speed and turn rate), the map's
    static objects and red-light lanes on the route, and ``rule score + learned_weight x softmax(logits)`` picks
    one; emergency brake as PLUTO's (counted in :attr:`num_emergency_brakes`). The reference-free trajectory is
    not among the candidates (the planner has no reference-free head).
    """

    def __init__(
        self,
        module: Any,
        featurizer: Callable[[Sample], Any],
        collate: Callable[[Sequence[Any]], Any],
        future_steps: int = 80,
        post_process: PostProcessConfig | None = None,
        tracker: LQRConfig = DEFAULT_LQR,
    ) -> None:
        self.module, self.featurizer, self.collate = module, featurizer, collate
        self.future_steps = future_steps
        self.post_process, self.tracker = post_process, tracker
        self.num_fallbacks = 0
        self.num_emergency_brakes = 0
        self._batch: ScenarioBatch | None = None
        self._paths: RoutePaths | None = None
        self._static: Obstacles | None = None

    @torch.no_grad()
    def __call__(self, observation: PlannerInput) -> torch.Tensor:
        samples = observation_samples(observation, self.future_steps)
        features = [self.featurizer(s) for s in samples]
        ok = [i for i, f in enumerate(features) if f is not None]
        state = observation.state
        plan = constant_velocity_plan(state.pose, state.velocity, self.future_steps, observation.batch.dt)
        self.num_fallbacks += len(features) - len(ok)
        if not ok:
            return plan
        batch = self.collate([features[i] for i in ok])
        params = list(self.module.parameters()) if hasattr(self.module, "parameters") else []
        device = params[0].device if params else None
        if device is not None and hasattr(batch, "to"):
            batch = batch.to(device)
        plan_out = Plan(*self.module.plan(batch))
        trajectory, candidates, scores = plan_out.trajectory, plan_out.candidates, plan_out.scores
        rows = torch.as_tensor(ok, device=plan.device)
        sub = PlannerInput(
            step=observation.step,
            state=state.index(rows),
            history=observation.history[rows],
            history_valid=observation.history_valid[rows],
            active=observation.active[rows],
            batch=observation.batch,
            vehicle=observation.vehicle,
        )
        if self.post_process is None:
            learned = ego_frame_to_rear_axle(trajectory.to(plan.device), sub)
        else:
            learned = self._refine(sub, rows, candidates.to(plan.device), scores.to(plan.device), plan_out)
        n = min(learned.shape[1], plan.shape[1])
        plan = plan[:, :n].clone()
        plan[rows] = learned[:, :n]
        return plan

    def _refine(
        self,
        observation: PlannerInput,
        rows: torch.Tensor,
        candidates: torch.Tensor,
        logits: torch.Tensor,
        plan: Plan,
    ) -> torch.Tensor:
        """PLUTO's post-processing (class docstring): ``(b, F + 1, 3)`` rear-axle scene-frame poses."""
        cfg, veh, batch = self.post_process, observation.vehicle, observation.batch
        if self._batch is not batch:
            self._batch, self._paths = batch, build_route_paths(batch)
            self._static = static_obstacles(batch, cfg.rollout_steps + 1)
        b, f = candidates.shape[0], candidates.shape[-2]
        flat = candidates.reshape(b, -1, f, 3)
        k = min(cfg.top_k, flat.shape[1])
        top, idx = logits.reshape(b, -1).to(torch.float64).topk(k, -1)
        valid = top > PADDED_LOGIT
        learned = torch.softmax(top.masked_fill(~valid, -math.inf), -1).nan_to_num(0.0)
        chosen_ego = torch.gather(flat, 1, idx[..., None, None].expand(-1, -1, f, 3))  # (b, k, F, 3)
        state = observation.state
        scene = ego_to_scene_rear_axle(chosen_ego, state, veh.rear_to_center)
        poses = torch.cat([state.pose[:, None, None].expand(-1, k, 1, 3), scene], 2)  # (b, k, F + 1, 3)
        n = min(cfg.rollout_steps, f)
        sim = simulate_proposals(state, poses[:, :, : n + 1], n, cfg.dt, self.tracker, veh)
        paths = self._paths.index(rows)
        red = red_light_lanes(batch, self._paths, observation.log_steps)[rows]
        if cfg.agent_forecast == "model":
            moving = predicted_obstacles(plan, state, veh.rear_to_center, n + 1)
        else:
            moving = forecast_agents(batch, observation.step, n + 1, cfg.dt).index(rows)
        obstacles = Obstacles.concatenate(
            [
                moving,
                self._static.index(rows) if n == cfg.rollout_steps else static_obstacles(batch, n + 1).index(rows),
                red_light_obstacles(paths, red, n + 1),
            ]
        )
        s_start, _ = project_on_path(state.center(veh.rear_to_center)[:, None], paths.points, paths.spacing)
        maps = [batch.scenarios[i].scene.map for i in rows.tolist()]
        rule, t_hit = score_rollouts(sim, obstacles, paths, s_start[:, 0], maps, cfg.scoring, veh, cfg.dt)
        total = (rule + cfg.learned_weight * learned).masked_fill(~valid, -math.inf)
        best = total.argmax(-1)
        ar = torch.arange(b, device=poses.device)
        chosen = poses[ar, best]
        # Emergency brake (PLUTO): time to at-fault collision <= max(v / 2.4 + 0.5, 3) s at <= brake_max_speed.
        v = state.velocity
        t_best = t_hit[ar, best]
        brake = (t_best <= torch.clamp(v / 2.4 + 0.5, min=3.0)) & (v <= cfg.brake_max_speed) & observation.active
        if brake.any():
            self.num_emergency_brakes += int(brake.sum())
            hard = t_best <= v / 4.05 + 0.5
            speed, speeds = v.clamp(min=0.0), []
            for _ in range(f):
                mild = speed.clamp(max=cfg.brake_decel)  # P-control to rest (gain 1 / s), limited
                decel = torch.where(hard, torch.full_like(speed, cfg.brake_hard_decel), mild)
                speed = (speed - decel * cfg.dt).clamp(min=0.0)
                speeds.append(speed)
            arc = torch.cumsum(torch.stack(speeds, -1) * cfg.dt, -1)
            stop = torch.cat([state.pose[:, None], retime_along(chosen, arc)], 1)
            chosen = torch.where(brake[:, None, None], stop, chosen)
        return chosen
