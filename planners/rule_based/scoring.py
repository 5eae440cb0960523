"""PDM-style scoring of ego rollouts, batched over scenarios x proposals: one implementation for PDM-Closed and for
PLUTO's rule-based post-processing (spec §6, §9).

A rollout is ``(B, Q, N, 7)`` rear-axle states (:data:`~planners.sim.state.STATE_COLUMNS`, step 0 = now, 0.1 s
apart, scene frame), obtained with the simulator's LQR + bicycle (:func:`simulate_proposals`). Obstacles are boxes
with futures over the same ``N`` steps (:class:`Obstacles`): logged agents forecast at constant speed and turn rate
(:func:`forecast_agents`), static objects, red-light lanes.

Score per proposal = multiplicative x weighted:

* multiplicative = at-fault collision (0 with an agent or a red-light lane, ``static_collision_score`` with a static
  object; at-fault = the ego moving, the obstacle not behind (<= 150 deg from the heading, seen from the rear axle),
  not already overlapping now) x drivable area (every ego corner on the map's drivable area at every checked step;
  ignored when no proposal of the scenario passes) x driving direction (the longest stretch driven with the centre
  outside the route lanes: < ``direction_thresholds[0]`` -> 1, < ``[1]`` -> 0.5, else 0) x PLUTO's extra
  multipliers (``uncomfortable_factor`` if the rollout is uncomfortable, ``low_speed_limit_factor`` if its
  speed-limit score is below 0.5; 1 = none, PDM-Closed's);
* weighted = (progress, TTC, speed limit, comfort) weights / their sum. Progress = gain of the final centre's
  projection on the route path x multiplicative / the best proposal's (1 for every proposal with a non-zero
  multiplicative when the best is below ``min_progress``); TTC = 0 if the ego box shifted ``v x shift`` ahead
  overlaps an obstacle ahead (< 30 deg) at a checked step; speed limit = ``max(0, 1 - sum(overspeed) / (2.23 N))``;
  comfort = nuPlan's bounds on the rollout's acceleration, jerk, yaw rate and yaw acceleration.

Speed: collisions are tested only for (scenario, obstacle) pairs whose circle comes near the circle enclosing all
of the scenario's proposals at some step (an exact pre-filter: boxes farther apart cannot overlap), then with the
closed-form separating-axis test; TTC and the map checks run on every ``ttc_every`` / ``area_every``-th step.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import shapely
import torch

from planners.rule_based.paths import RoutePaths, path_speed_limit, project_on_path
from planners.sim.dynamics import bicycle_step
from planners.sim.scenarios import ScenarioBatch
from planners.sim.state import PACIFICA, SimState, VehicleParameters
from planners.sim.tracker import DEFAULT_LQR, LQRConfig, curvature_moments, lqr_commands, reference_profiles
from surround_aug.datatypes import MapData, TrafficLight
from surround_aug.geometry.boxes import box_corners_torch
from surround_aug.geometry.se2_torch import wrap_angle

#: nuPlan comfort bounds (m/s^2, m/s^3, rad/s, rad/s^2).
LON_ACCEL_BOUNDS = (-4.05, 2.40)
MAX_LON_JERK = 4.13
MAX_YAW_RATE = 0.95
MAX_YAW_ACCEL = 1.93
#: Speed-limit score normaliser (nuPlan's max_overspeed_value_threshold), m/s.
MAX_OVERSPEED = 2.23
#: Below this speed (m/s) the ego is stopped: no at-fault collision, no TTC violation.
STOPPED_SPEED = 0.05


@dataclass(frozen=True)
class ScoringConfig:
    """Weights and thresholds of :func:`score_rollouts`. s, m.

    ``ttc_shifts``: the forward shifts (s) of the TTC check (nuPlan's PDM uses {0, 0.3, 0.6, 0.9}: the 0 s shift is
    the collision itself, which already zeroes the multiplicative term, so it is not re-checked here).
    ``uncomfortable_factor`` / ``low_speed_limit_factor``: extra multipliers of an uncomfortable rollout / one whose
    speed-limit score is below 0.5 (PLUTO's TrajectoryEvaluator: 0.5 each, also inside the progress
    normalisation; PDM-Closed: none, 1).
    """

    weights: tuple[float, float, float, float] = (5.0, 5.0, 0.0, 2.0)  # progress, TTC, speed limit, comfort
    ttc_shifts: tuple[float, ...] = (0.3, 0.6, 0.9)
    ttc_every: int = 2
    area_every: int = 2
    direction_thresholds: tuple[float, float] = (2.0, 6.0)
    static_collision_score: float = 0.5
    min_progress: float = 0.1
    fault_max_angle_deg: float = 150.0
    ttc_max_angle_deg: float = 30.0
    uncomfortable_factor: float = 1.0
    low_speed_limit_factor: float = 1.0

    def __post_init__(self) -> None:
        if min(self.weights) < 0 or sum(self.weights) <= 0:
            raise ValueError(f"invalid scoring weights {self.weights}: >= 0 with a positive sum")
        for name in ("uncomfortable_factor", "low_speed_limit_factor"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"ScoringConfig.{name} must be in [0, 1], got {getattr(self, name)}")
        if self.ttc_every < 1 or self.area_every < 1 or min(self.ttc_shifts, default=0.0) < 0:
            raise ValueError(f"invalid scoring config {self}: check intervals >= 1, shifts >= 0")


#: PDM-Closed's score (tuplan_garage): progress 5, TTC 5, comfort 2, / 12; direction 2 m / 6 m.
PDM_SCORING = ScoringConfig()
#: PLUTO's TrajectoryEvaluator: progress 5, TTC 5, speed limit 2, comfort 2, / 14; direction 4 m / 12 m; TTC shifts
#: 0.2 .. 0.8 s; x0.5 if uncomfortable, x0.5 if the speed-limit score is below 0.5.
PLUTO_SCORING = ScoringConfig(
    weights=(5.0, 5.0, 2.0, 2.0),
    ttc_shifts=(0.2, 0.4, 0.6, 0.8),
    direction_thresholds=(4.0, 12.0),
    uncomfortable_factor=0.5,
    low_speed_limit_factor=0.5,
)


@dataclass(frozen=True, eq=False)
class Obstacles:
    """``O`` obstacle boxes per scenario over the ``N`` rollout steps, scene frame.

    Attributes:
        position: ``(B, O, N, 2)`` float64, m, box centre.
        heading: ``(B, O, N)`` float64, rad.
        size: ``(B, O, 2)`` float64, m (length, width).
        valid: ``(B, O, N)`` bool.
        static: ``(B, O)`` bool, True for static objects (a collision scores ``static_collision_score``, not 0).
    """

    position: torch.Tensor
    heading: torch.Tensor
    size: torch.Tensor
    valid: torch.Tensor
    static: torch.Tensor

    @staticmethod
    def concatenate(parts: Sequence[Obstacles]) -> Obstacles:
        return Obstacles(*(torch.cat([getattr(p, f) for p in parts], 1) for f in Obstacles.__dataclass_fields__))

    def index(self, rows: torch.Tensor) -> Obstacles:
        return Obstacles(*(getattr(self, f)[rows] for f in Obstacles.__dataclass_fields__))


def forecast_agents(
    batch: ScenarioBatch, step: int, num_steps: int, dt: float = 0.1, lag: int = 5, max_yaw_rate: float = 0.5
) -> Obstacles:
    """Logged agents at sim step ``step`` forecast ``num_steps`` steps (incl. now) at constant speed and turn rate.

    The turn rate is the heading change over the last ``lag`` observed steps (0 at the first step or where the agent
    was not observed then; 0 below 1 m/s), clipped to ``max_yaw_rate`` rad/s: agents on curved lanes stay on them
    (a straight-line forecast crosses into the neighbouring lanes on a curve). Uses only observed log steps.
    """
    k = min(step, batch.max_steps)
    past = max(k - min(lag, k), 0)
    pos = batch.agent_position[:, :, k]
    head = batch.agent_heading[:, :, k]
    vel = batch.agent_velocity[:, :, k]
    valid = batch.agent_valid[:, :, k]
    speed = torch.linalg.norm(vel, dim=-1)
    if k > past:
        seen = batch.agent_valid[:, :, past] & valid
        rate = wrap_angle(head - batch.agent_heading[:, :, past]) / ((k - past) * dt)
        rate = torch.where(seen & (speed > 1.0), rate, torch.zeros_like(rate)).clamp(-max_yaw_rate, max_yaw_rate)
    else:
        rate = torch.zeros_like(speed)
    # Direction of travel: the velocity's (vehicles may slip); the box keeps its own heading offset.
    course = torch.atan2(vel[..., 1], vel[..., 0])
    t = torch.arange(num_steps, dtype=pos.dtype, device=pos.device) * dt
    dpsi = rate[..., None] * t  # (B, A, N)
    small = rate.abs()[..., None] < 1e-6
    safe = torch.where(small, torch.ones_like(rate[..., None]), rate[..., None])
    c0, v = course[..., None], speed[..., None]
    dx = torch.where(small, v * t * torch.cos(c0), v / safe * (torch.sin(c0 + dpsi) - torch.sin(c0)))
    dy = torch.where(small, v * t * torch.sin(c0), v / safe * (torch.cos(c0) - torch.cos(c0 + dpsi)))
    return Obstacles(
        position=pos[:, :, None] + torch.stack([dx, dy], -1),
        heading=head[..., None] + dpsi,
        size=batch.agent_size[:, :, k],
        valid=valid[..., None].expand(-1, -1, num_steps),
        static=torch.zeros_like(valid),
    )


def static_obstacles(batch: ScenarioBatch, num_steps: int) -> Obstacles:
    """Every scenario's map static objects as boxes held for ``num_steps`` steps (padded, invalid)."""
    objs = [s.scene.map.static_objects for s in batch.scenarios]
    b, o = len(objs), max(1, max(len(x) for x in objs))
    pos, head, size, valid = np.zeros((b, o, 2)), np.zeros((b, o)), np.ones((b, o, 2)), np.zeros((b, o), bool)
    for i, x in enumerate(objs):
        n = len(x)
        pos[i, :n], head[i, :n], size[i, :n], valid[i, :n] = x.position, x.heading, x.size, True
    dev = batch.device
    return Obstacles(
        position=torch.as_tensor(pos, device=dev)[:, :, None].expand(-1, -1, num_steps, -1),
        heading=torch.as_tensor(head, device=dev)[:, :, None].expand(-1, -1, num_steps),
        size=torch.as_tensor(size, device=dev),
        valid=torch.as_tensor(valid, device=dev)[:, :, None].expand(-1, -1, num_steps),
        static=torch.as_tensor(valid, device=dev),
    )


def red_light_lanes(batch: ScenarioBatch, paths: RoutePaths, log_steps: np.ndarray) -> torch.Tensor:
    """``(B, S)`` bool: path lane ``j >= 1`` (not the ego's own, first lane) shows RED at each scenario's log step."""
    red = np.zeros(tuple(paths.stop_lane.shape), bool)
    lanes = paths.stop_lane.cpu().numpy()
    for i, spec in enumerate(batch.scenarios):
        ok = np.flatnonzero(lanes[i, 1:] >= 0) + 1
        if len(ok):
            red[i, ok] = spec.scene.traffic_lights[lanes[i, ok], int(log_steps[i])] == TrafficLight.RED
    return torch.as_tensor(red, device=batch.device)


def red_light_obstacles(paths: RoutePaths, red: torch.Tensor, num_steps: int, depth: float = 1.0) -> Obstacles:
    """A ``depth`` m deep box across the start of each red path lane (``red (B, S)``), held ``num_steps`` steps."""
    pose = paths.stop_pose
    c, s = torch.cos(pose[..., 2]), torch.sin(pose[..., 2])
    centre = pose[..., :2] + 0.5 * depth * torch.stack([c, s], -1)
    size = torch.stack([torch.full_like(paths.stop_width, depth), paths.stop_width.clamp(min=1.0)], -1)
    return Obstacles(
        position=centre[:, :, None].expand(-1, -1, num_steps, -1),
        heading=pose[..., 2, None].expand(-1, -1, num_steps),
        size=size,
        valid=red[..., None].expand(-1, -1, num_steps),
        static=torch.zeros_like(red),
    )


def rect_overlap(offset, heading_a, heading_b, length_a, width_a, length_b, width_b) -> torch.Tensor:
    """Strict overlap of box pairs by the separating-axis theorem in closed form (the 4 box axes), broadcast.

    ``offset (..., 2)`` = centre of b - centre of a, m; headings rad; lengths / widths m.
    """
    ca, sa = torch.cos(heading_a), torch.sin(heading_a)
    dpsi = heading_b - heading_a
    c, s = torch.cos(dpsi).abs(), torch.sin(dpsi).abs()
    hl_a, hw_a, hl_b, hw_b = length_a / 2.0, width_a / 2.0, length_b / 2.0, width_b / 2.0
    dx = offset[..., 0] * ca + offset[..., 1] * sa  # in a's frame
    dy = -offset[..., 0] * sa + offset[..., 1] * ca
    sep = (dx.abs() >= hl_a + hl_b * c + hw_b * s) | (dy.abs() >= hw_a + hl_b * s + hw_b * c)
    cb, sb = torch.cos(heading_b), torch.sin(heading_b)
    ex = offset[..., 0] * cb + offset[..., 1] * sb  # in b's frame
    ey = -offset[..., 0] * sb + offset[..., 1] * cb
    sep |= (ex.abs() >= hl_b + hl_a * c + hw_a * s) | (ey.abs() >= hw_b + hl_a * s + hw_a * c)
    return ~sep


def simulate_proposals(
    state: SimState,
    poses: torch.Tensor,
    steps: int,
    dt: float = 0.1,
    tracker: LQRConfig = DEFAULT_LQR,
    vehicle: VehicleParameters = PACIFICA,
) -> torch.Tensor:
    """Track ``Q`` plans per scenario (``poses (B, Q, M, 3)`` rear axle, pose 0 = now) for ``steps`` steps with the
    LQR + bicycle, all ``B x Q`` at once: ``(B, Q, steps + 1, 7)`` states incl. the current one."""
    b, q, m = poses.shape[:3]
    flat = poses.reshape(b * q, m, 3)
    s = state.repeat_interleave(q)
    prof = reference_profiles(flat, tracker)
    moments = curvature_moments(prof, steps, tracker)
    out = [s.as_tensor()]
    for j in range(steps):
        a, r = lqr_commands(s, flat, prof, j, tracker, vehicle, moments[:, j])
        s = bicycle_step(s, a, r, dt, vehicle)
        out.append(s.as_tensor())
    return torch.stack(out, 1).reshape(b, q, steps + 1, 7)


def _scatter_any(values: torch.Tensor, rows: torch.Tensor, b: int) -> torch.Tensor:
    """``(B, Q)`` OR over pairs of ``values (P, Q)`` bool whose scenario is ``rows (P,)``."""
    out = torch.zeros(b, values.shape[1], dtype=torch.float64, device=values.device)
    return out.index_add_(0, rows, values.to(torch.float64)) > 0


def _collisions(
    centre: torch.Tensor,
    heading: torch.Tensor,
    speed: torch.Tensor,
    rear: torch.Tensor,
    obstacles: Obstacles,
    config: ScoringConfig,
    vehicle: VehicleParameters,
    dt: float,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """``(B, Q)`` first at-fault collision time with a non-static obstacle (s, inf if none), at-fault collision with a
    static object (bool), TTC violation (bool). Inputs ``(B, Q, N, ...)``."""
    b, q, n = heading.shape
    dev = centre.device
    ttc_steps = torch.arange(1, n, config.ttc_every, device=dev)
    max_shift = max(config.ttc_shifts, default=0.0)
    # Pre-filter on (scenario, obstacle) pairs: the circle enclosing all proposals (shifted up to max_shift) at a step.
    mid = centre.mean(1)  # (B, N, 2)
    spread = torch.linalg.norm(centre - mid[:, None], dim=-1).amax(1) + (speed.clamp(min=0) * max_shift).amax(1)
    ego_r = 0.5 * math.hypot(vehicle.length, vehicle.width)
    obs_r = 0.5 * torch.linalg.norm(obstacles.size, dim=-1)  # (B, O)
    rel = mid[:, None] - obstacles.position
    gap2 = rel[..., 0] * rel[..., 0] + rel[..., 1] * rel[..., 1]  # (B, O, N)
    reach = spread[:, None] + ego_r + obs_r[..., None]
    near = ((gap2 < reach**2) & obstacles.valid).any(-1)  # (B, O)
    first = torch.full((b, q), math.inf, dtype=torch.float64, device=dev)
    static_hit = torch.zeros(b, q, dtype=torch.bool, device=dev)
    ttc_bad = torch.zeros(b, q, dtype=torch.bool, device=dev)
    ib, io = torch.nonzero(near, as_tuple=True)
    if not len(ib):
        return first, static_hit, ttc_bad
    c, h, v, r = centre[ib], heading[ib], speed[ib], rear[ib]  # (P, Q, N, ...)
    op, oh, ov = obstacles.position[ib, io], obstacles.heading[ib, io], obstacles.valid[ib, io]  # (P, N, ...)
    ol, ow = obstacles.size[ib, io, 0, None, None], obstacles.size[ib, io, 1, None, None]
    length, width = vehicle.length, vehicle.width
    now = rect_overlap(op[:, None, 0] - c[:, :, 0], h[:, :, 0], oh[:, None, 0], length, width, ol[..., 0], ow[..., 0])
    now &= ov[:, None, 0]  # (P, Q)

    rad2 = (ego_r + obs_r[ib, io]) ** 2  # (P,): circle pre-filter of each pair's boxes

    def hits(shift: float, steps: torch.Tensor, max_angle: float) -> torch.Tensor:
        """``(P, Q, S)``: the ego box shifted ``shift`` s ahead overlaps the obstacle, seen within ``max_angle``
        from the rear axle; circles first, the separating-axis test and the angle only where they overlap."""
        hh, vv = h[:, :, steps], v[:, :, steps]
        cc = c[:, :, steps]
        if shift:
            cc = cc + (vv * shift)[..., None] * torch.stack([torch.cos(hh), torch.sin(hh)], -1)
        d = op[:, None, steps] - cc  # (P, Q, S, 2)
        cand = d[..., 0] * d[..., 0] + d[..., 1] * d[..., 1] < rad2[:, None, None]
        cand &= ov[:, None, steps] & (vv > STOPPED_SPEED) & ~now[..., None]
        out = torch.zeros_like(cand)
        ip, iq, it = torch.nonzero(cand, as_tuple=True)
        if len(ip):
            st = steps[it]
            ok = rect_overlap(d[ip, iq, it], hh[ip, iq, it], oh[ip, st], length, width, ol[ip, 0, 0], ow[ip, 0, 0])
            rel = op[ip, st] - r[ip, iq, st]
            ang = wrap_angle(torch.atan2(rel[:, 1], rel[:, 0]) - hh[ip, iq, it]).abs()
            ok &= ang <= max_angle
            out[ip[ok], iq[ok], it[ok]] = True
        return out

    all_steps = torch.arange(1, n, device=dev)
    fault = hits(0.0, all_steps, math.radians(config.fault_max_angle_deg))  # (P, Q, N - 1)
    t = all_steps.to(torch.float64) * dt
    t_hit = torch.where(fault, t, torch.full_like(t, math.inf)).amin(-1)  # (P, Q)
    is_static = obstacles.static[ib, io]
    moving = ~is_static
    if moving.any():
        rows = ib[moving][:, None].expand(-1, q)
        first.scatter_reduce_(0, rows, t_hit[moving], reduce="amin")
    if is_static.any():
        static_hit |= _scatter_any(torch.isfinite(t_hit[is_static]), ib[is_static], b)
    bad = torch.zeros_like(now)
    for shift in config.ttc_shifts:
        if shift > 0:
            bad |= hits(shift, ttc_steps, math.radians(config.ttc_max_angle_deg)).any(-1)
    ttc_bad |= _scatter_any(bad, ib, b)
    return first, static_hit, ttc_bad


def score_rollouts(
    rollout: torch.Tensor,
    obstacles: Obstacles,
    paths: RoutePaths,
    s_start: torch.Tensor,
    maps: Sequence[MapData],
    config: ScoringConfig = PDM_SCORING,
    vehicle: VehicleParameters = PACIFICA,
    dt: float = 0.1,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Scores ``(B, Q)`` in [0, 1] and the time (s) of the first at-fault collision with a non-static obstacle
    ``(B, Q)`` (inf if none) of rollouts ``(B, Q, N, 7)`` (module docstring). ``paths``, ``s_start (B,)`` (the ego's
    arc length now) and ``maps`` are per scenario."""
    b, q, n = rollout.shape[:3]
    dev = rollout.device
    x, y, h, v = rollout[..., 0], rollout[..., 1], rollout[..., 2], rollout[..., 3]
    d = vehicle.rear_to_center
    centre = torch.stack([x + d * torch.cos(h), y + d * torch.sin(h)], -1)
    first, static_hit, ttc_bad = _collisions(centre, h, v, rollout[..., :2], obstacles, config, vehicle, dt)
    collision = torch.where(
        torch.isfinite(first),
        torch.zeros_like(first),
        torch.where(static_hit, torch.full_like(first, config.static_collision_score), torch.ones_like(first)),
    )

    # Drivable area and driving direction every area_every steps (shapely, vectorized over the batch).
    steps = torch.arange(1, n, config.area_every, device=dev)
    cs, hs = centre[:, :, steps], h[:, :, steps]
    corners = box_corners_torch(cs, hs, torch.tensor(vehicle.length), torch.tensor(vehicle.width)).cpu().numpy()
    drivable = np.stack([m.drivable_mask(corners[i]).all(axis=(-1, -2)) for i, m in enumerate(maps)])  # (B, Q)
    drivable_t = torch.as_tensor(drivable, device=dev)
    drivable_t = drivable_t | ~drivable_t.any(-1, keepdim=True)  # no proposal on the road: ignore the term
    cnp = cs.cpu().numpy().reshape(b, -1, 2)
    areas = np.asarray(paths.route_areas, dtype=object)
    in_route = shapely.contains_xy(areas[:, None], cnp[..., 0], cnp[..., 1]).reshape(b, q, -1)
    in_route_t = torch.as_tensor(in_route, device=dev)
    travelled = torch.linalg.norm(torch.diff(cs, dim=2, prepend=centre[:, :, :1]), dim=-1)
    onc = torch.cumsum(travelled * ~in_route_t, -1)
    reset = torch.where(in_route_t, onc, torch.zeros_like(onc))
    oncoming = (onc - torch.cummax(reset, -1).values).amax(-1)
    lo, hi = config.direction_thresholds
    direction = torch.where(oncoming < lo, 1.0, torch.where(oncoming < hi, 0.5, 0.0)).to(torch.float64)

    multiplicative = collision * drivable_t.to(torch.float64) * direction
    w_p, w_t, w_s, w_c = config.weights

    acc, yaw = rollout[..., 4], rollout[..., 6]
    jerk = torch.diff(acc, dim=-1) / dt
    yaw_acc = torch.diff(yaw, dim=-1) / dt
    comfort = (
        (acc > LON_ACCEL_BOUNDS[0]).all(-1)
        & (acc < LON_ACCEL_BOUNDS[1]).all(-1)
        & (jerk.abs() < MAX_LON_JERK).all(-1)
        & (yaw.abs() < MAX_YAW_RATE).all(-1)
        & (yaw_acc.abs() < MAX_YAW_ACCEL).all(-1)
    ).to(torch.float64)
    speed_score = None
    if w_s > 0 or config.low_speed_limit_factor < 1.0:
        # Speed limit at the arc length reached along the path (the travelled distance added to the start).
        s_t = s_start[:, None, None] + torch.cumsum(v.clamp(min=0) * dt, -1)
        limit = path_speed_limit(paths, s_t.reshape(b, -1)).reshape(b, q, n)
        over = (v - limit).clamp(min=0.0).sum(-1)
        speed_score = (1.0 - over / (MAX_OVERSPEED * n)).clamp(min=0.0)
    if config.uncomfortable_factor < 1.0:
        multiplicative = multiplicative * torch.where(comfort > 0, 1.0, config.uncomfortable_factor)
    if speed_score is not None and config.low_speed_limit_factor < 1.0:
        multiplicative = multiplicative * torch.where(speed_score < 0.5, config.low_speed_limit_factor, 1.0)

    # Progress along the route path: projection of the final centre, searched ahead of the start.
    # The window is each scenario's own (a batch-wide one let a long window find a far part of a path that passes
    # near itself, so a scenario's progress changed with the batch it was scored in: benchmarks/pdm_batching.py).
    reach = (v.abs().sum(-1) * dt).amax(-1) + 10.0  # (B,) m
    window = torch.ceil(reach / paths.spacing).long() + 6
    s_end, _ = project_on_path(centre[:, :, -1], paths.points, paths.spacing, s_start - 5.0, window)
    progress = (s_end - s_start[:, None]).clamp(min=0.0) * multiplicative
    best = progress.amax(-1, keepdim=True)
    progress = torch.where(
        best > config.min_progress, progress / best.clamp(min=config.min_progress), (multiplicative > 0).double()
    )
    ttc = (~ttc_bad).to(torch.float64)
    weighted = w_p * progress + w_t * ttc + w_c * comfort
    if w_s > 0:
        weighted = weighted + w_s * speed_score
    return multiplicative * weighted / (w_p + w_t + w_s + w_c), first
