"""PDM-Closed-style planner (tuplan_garage), batched over scenarios AND proposals.

Per step: 15 proposals = 3 lateral offsets (0, -1, +1 m) of the route centerline x 5 IDM target-speed fractions
(0.2 .. 1.0 of the lane speed limit, 15 m/s if unknown). Each proposal is an IDM speed profile along its offset
path (agents forecast at constant velocity along the path), rolled out 4 s with the same batched LQR tracker and
bicycle as the simulator, scored PDM-style, and the best one (its 8 s IDM trajectory) is returned. All ``B x 15``
rollouts run as one tensor batch.

Scoring (per proposal, over its 4 s rollout): multiplicative = no at-fault collision (0 with an agent, 0.5 with a
static object) x drivable area (every corner on the drivable area at every checked step; ignored when no proposal
passes) x driving direction (oncoming distance < 2 m -> 1, < 6 m -> 0.5, else 0; "oncoming" = box centre outside the
route lanes); weighted = (5 progress + 5 TTC + 2 comfort) / 12. Emergency brake: if the chosen proposal has an
at-fault collision within 2 s and the ego is at most 5 m/s, a proportional stop along its path.

Simplifications against tuplan_garage (documented in docs/sections/simulator.md): the centerline follows the route
lanes from the ego's lane (first successor otherwise) instead of a Dijkstra search over roadblocks; the IDM leader is
the nearest forecast agent whose lateral offset from the path overlaps the ego's width; red lights put a stopped
obstacle at the start of the red lane; TTC only counts agents ahead (< 30 deg); drivable area and driving direction
are checked every ``check_every`` steps.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
import shapely
import torch

from planners.rule_based.idm import IDMConfig, idm_acceleration
from planners.sim.dynamics import bicycle_step
from planners.sim.rollout import PlannerInput
from planners.sim.scenarios import ScenarioBatch
from planners.sim.state import SimState
from planners.sim.tracker import DEFAULT_LQR, LQRConfig, lqr_commands, reference_profiles
from surround_aug.datatypes import MapData, TrafficLight
from surround_aug.geometry.boxes import box_corners_torch
from surround_aug.geometry.polylines import resample_by_spacing
from surround_aug.geometry.se2_torch import wrap_angle
from surround_aug.route import nearest_lanes

#: nuPlan comfort bounds (m/s^2, m/s^3, rad/s, rad/s^2).
LON_ACCEL_BOUNDS = (-4.05, 2.40)
MAX_LON_JERK = 4.13
MAX_YAW_RATE = 0.95
MAX_YAW_ACCEL = 1.93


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


@dataclass(frozen=True, eq=False)
class RoutePaths:
    """Per-batch geometry PDM needs, built once (re-planned only at the first call, as PDM-Closed).

    Attributes:
        points: ``(B, P, 2)`` float64 centerline every ``spacing`` m, extended straight past the route's end.
        heading: ``(B, P)`` float64 unwrapped heading at each point, rad.
        speed_limit: ``(B,)`` float64, m/s, of the ego's starting lane.
        stop_s: ``(B, S)`` float64 arc length of the start of each path lane (for red lights), inf padding.
        stop_lane: ``(B, S)`` int64 lane index of those lanes (-1 padding).
        route_areas: per scenario, the prepared union of the path lanes' polygons (driving direction).
    """

    points: torch.Tensor
    heading: torch.Tensor
    speed_limit: torch.Tensor
    stop_s: torch.Tensor
    stop_lane: torch.Tensor
    route_areas: tuple
    spacing: float


def _path_lanes(map_data: MapData, route: np.ndarray, pose: np.ndarray, length: float) -> list[int]:
    """Lanes from the ego's lane along the route (else the first successor) until ``length`` m are covered."""
    lane, _ = nearest_lanes(map_data, pose[None, :2], pose[None, 2])
    if lane[0] < 0:
        lane, _ = nearest_lanes(map_data, pose[None, :2])
    lanes = [int(lane[0])]
    route_list = [int(r) for r in route]
    total = float(np.linalg.norm(np.diff(map_data.centerlines[lanes[0]], axis=0), axis=-1).sum())
    while total < length and len(lanes) < 64:
        succ = [int(s) for s in map_data.successors_of(lanes[-1]) if int(s) not in lanes]
        if not succ:
            break
        on_route = [s for s in succ if s in route_list]
        lanes.append(on_route[0] if on_route else succ[0])
        total += float(np.linalg.norm(np.diff(map_data.centerlines[lanes[-1]], axis=0), axis=-1).sum())
    return lanes


def build_route_paths(batch: ScenarioBatch, config: PDMConfig) -> RoutePaths:
    """Centerlines from each expert's initial pose along its route (see :class:`RoutePaths`)."""
    n = int(round(config.centerline_length / config.centerline_spacing)) + 1
    pts, limits, stops, stop_lanes, areas = [], [], [], [], []
    init = batch.initial_state.pose.cpu().numpy()
    for i, spec in enumerate(batch.scenarios):
        m = spec.scene.map
        lanes = _path_lanes(m, batch.route_lanes[i], init[i], config.centerline_length)
        parts = [m.centerlines[lanes[0]]] + [m.centerlines[k][1:] for k in lanes[1:]]
        lengths = [float(np.linalg.norm(np.diff(m.centerlines[k], axis=0), axis=-1).sum()) for k in lanes]
        line = np.concatenate(parts)
        line = line[np.r_[True, np.linalg.norm(np.diff(line, axis=0), axis=-1) > 1e-6]]
        res = resample_by_spacing(line, config.centerline_spacing, max_points=n)
        if len(res) < n:  # extend straight along the last direction
            d = res[-1] - res[-2]
            d = d / max(np.linalg.norm(d), 1e-9)
            extra = res[-1] + np.outer(np.arange(1, n - len(res) + 1) * config.centerline_spacing, d)
            res = np.concatenate([res, extra])
        pts.append(res)
        lim = m.speed_limit[lanes[0]]
        limits.append(float(lim) if np.isfinite(lim) else config.fallback_speed_limit)
        stops.append(np.cumsum([0.0] + lengths[:-1]))
        stop_lanes.append(np.asarray(lanes))
        area = shapely.union_all([shapely.Polygon(m.lane_polygon(k)) for k in lanes])
        shapely.prepare(area)
        areas.append(area)
    s_max = max(len(s) for s in stops)
    stop_s = np.full((len(stops), s_max), np.inf)
    stop_lane = np.full((len(stops), s_max), -1, np.int64)
    for i, (s, lane) in enumerate(zip(stops, stop_lanes, strict=True)):
        stop_s[i, : len(s)], stop_lane[i, : len(lane)] = s, lane
    points = np.stack(pts)
    seg = np.diff(points, axis=1)
    seg_h = np.arctan2(seg[..., 1], seg[..., 0])
    heading = np.unwrap(np.concatenate([seg_h[:, :1], seg_h], 1), axis=1)
    heading[:, 1:-1] = 0.5 * (heading[:, 1:-1] + heading[:, 2:])
    dev = batch.device
    return RoutePaths(
        points=torch.as_tensor(points, device=dev),
        heading=torch.as_tensor(heading, device=dev),
        speed_limit=torch.as_tensor(limits, dtype=torch.float64, device=dev),
        stop_s=torch.as_tensor(stop_s, device=dev),
        stop_lane=torch.as_tensor(stop_lane, device=dev),
        route_areas=tuple(areas),
        spacing=config.centerline_spacing,
    )


def project_on_path(points: torch.Tensor, path: torch.Tensor, spacing: float) -> tuple[torch.Tensor, torch.Tensor]:
    """Arc length and signed lateral offset (m, left positive) of points ``(B, N, 2)`` on paths ``(B, P, 2)``."""
    a = path[:, :-1]
    ab = path[:, 1:] - a
    len2 = (ab**2).sum(-1).clamp(min=1e-12)
    ap = points[:, :, None] - a[:, None]
    u = ((ap * ab[:, None]).sum(-1) / len2[:, None]).clamp(0.0, 1.0)
    d2 = ((ap - u[..., None] * ab[:, None]) ** 2).sum(-1)
    k = d2.argmin(-1)  # (B, N)
    uk = torch.gather(u, 2, k[..., None]).squeeze(-1)
    abk = torch.gather(ab, 1, k[..., None].expand(*k.shape, 2))
    apk = torch.gather(ap, 2, k[..., None, None].expand(*k.shape, 1, 2)).squeeze(2)
    s = (k.to(points.dtype) + uk) * spacing
    cross = abk[..., 0] * apk[..., 1] - abk[..., 1] * apk[..., 0]
    lateral = torch.sign(cross) * torch.gather(d2, 2, k[..., None]).squeeze(-1).sqrt()
    return s, lateral


def path_poses(paths: RoutePaths, rows: torch.Tensor, s: torch.Tensor, lateral: torch.Tensor, dlat_ds: torch.Tensor):
    """Poses ``(..., 3)`` at arc length ``s`` and offset ``lateral`` on the paths of batch ``rows`` (leading dim).

    ``s, lateral, dlat_ds`` are ``(R, K)``; past the path's ends the last segment is extended linearly.
    """
    p = paths.points.shape[1]
    x = s / paths.spacing
    idx = x.floor().clamp(0, p - 2).long()
    frac = x - idx
    pts = paths.points[rows]  # (R, P, 2)
    hs = paths.heading[rows]
    p0 = torch.gather(pts, 1, idx[..., None].expand(*idx.shape, 2))
    p1 = torch.gather(pts, 1, (idx + 1)[..., None].expand(*idx.shape, 2))
    h = torch.gather(hs, 1, idx) + frac.clamp(0, 1) * (torch.gather(hs, 1, idx + 1) - torch.gather(hs, 1, idx))
    base = p0 + frac[..., None] * (p1 - p0)
    normal = torch.stack([-torch.sin(h), torch.cos(h)], -1)
    xy = base + lateral[..., None] * normal
    return torch.stack([xy[..., 0], xy[..., 1], wrap_angle(h + torch.atan(dlat_ds))], -1)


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


class PDMClosedPolicy:
    """PDM-Closed-style planner (module docstring). Returns ``(B, output_steps + 1, 3)`` rear-axle poses."""

    def __init__(self, config: PDMConfig = PDMConfig(), tracker: LQRConfig = DEFAULT_LQR, score: bool = True) -> None:
        self.config, self.tracker, self.score = config, tracker, score
        self._batch: ScenarioBatch | None = None
        self._paths: RoutePaths | None = None
        self.num_emergency_brakes = 0

    def paths(self, batch: ScenarioBatch) -> RoutePaths:
        if self._batch is not batch:
            self._batch, self._paths = batch, build_route_paths(batch, self.config)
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
        obstacles = self._obstacles(observation, paths)
        # Proposals: rows (B, n_o * n_f), offset-major.
        target = (paths.speed_limit[:, None] * fractions[None]).repeat(1, n_o)  # (B, Q)
        off = offsets.repeat_interleave(n_f)[None].expand(b, -1)
        speeds = self._idm_profiles(state, s_ego, off, target, obstacles)
        return self._select(observation, paths, s_ego, l_ego, off, speeds, obstacles)

    def _obstacles(self, observation: PlannerInput, paths: RoutePaths) -> dict[str, torch.Tensor]:
        """Agents now in path coordinates: ``s, lateral, v_s`` (B, A), their ``length, width``, ``valid``."""
        batch, k = observation.batch, observation.agent_step
        pos = batch.agent_position[:, :, k]
        s, lat = project_on_path(pos, paths.points, paths.spacing)
        x = (s / paths.spacing).floor().clamp(0, paths.points.shape[1] - 1).long()
        h = torch.gather(paths.heading, 1, x)
        vel = batch.agent_velocity[:, :, k]
        v_s = vel[..., 0] * torch.cos(h) + vel[..., 1] * torch.sin(h)
        size = batch.agent_size[:, :, k]
        valid = batch.agent_valid[:, :, k]
        # Red lights: a stopped zero-length obstacle at the start of each red path lane (not the ego's own lane).
        steps = torch.as_tensor(observation.log_steps, device=batch.device)
        red = torch.zeros_like(paths.stop_s, dtype=torch.bool)
        for i, spec in enumerate(batch.scenarios):
            lanes = paths.stop_lane[i]
            ok = lanes[1:] >= 0
            if ok.any():
                lights = torch.as_tensor(
                    spec.scene.traffic_lights[lanes[1:][ok].cpu().numpy(), int(steps[i])], device=batch.device
                )
                red[i, 1:][ok] = lights == TrafficLight.RED
        zeros = torch.zeros_like(paths.stop_s)
        return {
            "s": torch.cat([s, paths.stop_s], 1),
            "lateral": torch.cat([lat, zeros], 1),
            "v_s": torch.cat([v_s, zeros], 1),
            "length": torch.cat([size[..., 0], zeros], 1),
            "width": torch.cat([size[..., 1], zeros + 4.0], 1),
            "valid": torch.cat([valid, red], 1),
        }

    def _idm_profiles(self, state: SimState, s_ego, off, target, obs) -> torch.Tensor:
        """Speeds ``(B, Q, output_steps + 1)`` of IDM along each offset path, agents at constant path speed."""
        cfg, veh_half_w, front = self.config, 2.297 / 2.0, 5.176 / 2.0 + 1.461
        lateral_hit = (obs["lateral"][:, None] - off[..., None]).abs() < veh_half_w + obs["width"][:, None] / 2.0
        blocking = lateral_hit & obs["valid"][:, None]  # (B, Q, A)
        s = s_ego[:, None].expand_as(target).clone()
        v = state.velocity[:, None].expand_as(target).clamp(min=0.0).clone()
        out = [v]
        for j in range(cfg.output_steps):
            t = j * cfg.dt
            s_a = obs["s"][:, None] + obs["v_s"][:, None] * t  # (B, 1, A)
            gap = s_a - obs["length"][:, None] / 2.0 - (s[..., None] + front)
            ahead = blocking & (s_a > s[..., None])
            gap = torch.where(ahead, gap, torch.full_like(gap, math.inf))
            g, idx = gap.min(-1)
            v_lead = torch.gather(obs["v_s"][:, None].expand_as(gap), 2, idx[..., None]).squeeze(-1)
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
        lat = l_ego[:, None, None] + (off[..., None] - l_ego[:, None, None]) * (3 * u**2 - 2 * u**3)
        dlat = (off[..., None] - l_ego[:, None, None]) * (6 * u - 6 * u**2) / ramp
        r, q, kk = s.shape
        poses = path_poses(paths, rows, s.reshape(r, q * kk), lat.reshape(r, q * kk), dlat.reshape(r, q * kk))
        return poses.reshape(r, q, kk, 3)

    def _select(self, observation, paths, s_ego, l_ego, off, speeds, obs) -> torch.Tensor:
        cfg = self.config
        b, q = speeds.shape[:2]
        rows = torch.arange(b, device=speeds.device)
        poses = self._poses(paths, rows, s_ego, l_ego, off, speeds)  # (B, Q, K, 3)
        if not self.score or q == 1:
            return poses[:, 0]
        sim = self._simulate(observation.state, poses[:, :, : cfg.proposal_steps + 1])  # (B, Q, N, 7)
        scores, collision_time = self._score(observation, paths, s_ego, sim)
        best = scores.argmax(-1)
        chosen = poses[rows, best]
        # Emergency brake: at-fault collision of the chosen proposal within brake_time at low speed.
        t_hit = collision_time[rows, best]
        brake = (t_hit <= cfg.brake_time) & (observation.state.velocity <= cfg.brake_max_speed) & observation.active
        if brake.any():
            self.num_emergency_brakes += int(brake.sum())
            v = observation.state.velocity.clamp(min=0.0)
            vs = [v]
            for _ in range(cfg.output_steps):
                a = (-cfg.brake_gain * v).clamp(min=LON_ACCEL_BOUNDS[0])
                v = (v + a * cfg.dt).clamp(min=0.0)
                vs.append(v)
            stop = self._poses(paths, rows, s_ego, l_ego, off[rows, best][:, None], torch.stack(vs, -1)[:, None])[:, 0]
            chosen = torch.where(brake[:, None, None], stop, chosen)
        return chosen

    def _simulate(self, state: SimState, poses: torch.Tensor) -> torch.Tensor:
        """Roll every proposal out with the LQR + bicycle: ``(B, Q, N, 7)`` states incl. the current one."""
        b, q, n = poses.shape[:3]
        flat = poses.reshape(b * q, n, 3)
        s = state.repeat_interleave(q)
        prof = reference_profiles(flat, self.tracker)
        out = [s.as_tensor()]
        for j in range(n - 1):
            a, r = lqr_commands(s, flat, prof, j, self.tracker)
            s = bicycle_step(s, a, r, self.config.dt)
            out.append(s.as_tensor())
        return torch.stack(out, 1).reshape(b, q, n, 7)

    def _score(self, observation, paths, s_ego, sim) -> tuple[torch.Tensor, torch.Tensor]:
        """Scores ``(B, Q)`` and time (s) of the first at-fault collision ``(B, Q)`` (inf if none)."""
        cfg, veh = self.config, observation.vehicle
        batch, k = observation.batch, observation.agent_step
        b, q, n = sim.shape[:3]
        dt = cfg.dt
        t = torch.arange(n, dtype=torch.float64, device=sim.device) * dt
        x, y, h, v = sim[..., 0], sim[..., 1], sim[..., 2], sim[..., 3]
        center = torch.stack([x + veh.rear_to_center * torch.cos(h), y + veh.rear_to_center * torch.sin(h)], -1)
        # Agents at constant velocity: (B, A, N).
        a_pos = batch.agent_position[:, :, k, None] + batch.agent_velocity[:, :, k, None] * t[:, None]
        a_head = batch.agent_heading[:, :, k, None].expand(-1, -1, n)
        a_size = batch.agent_size[:, :, k]
        a_valid = batch.agent_valid[:, :, k]
        ego_len, ego_w = veh.length, veh.width
        a_pos_t = a_pos.permute(0, 2, 1, 3)  # (B, N, A, 2)
        rad2 = (0.5 * (math.hypot(ego_len, ego_w) + torch.linalg.norm(a_size, dim=-1))) ** 2  # (B, A)

        def hits(shift: float, max_angle: float, steps: torch.Tensor) -> torch.Tensor:
            """``(B, Q, len(steps))``: the ego box shifted ``shift`` s ahead at its speed overlaps an agent seen within
            ``max_angle`` of the heading from the rear axle, the ego moving (> 0.05 m/s) and not overlapping it now."""
            hh, vv = h[:, :, steps], v[:, :, steps]
            c = center[:, :, steps] + (vv * shift)[..., None] * torch.stack([torch.cos(hh), torch.sin(hh)], -1)
            d = c[:, :, :, None] - a_pos_t[:, None, steps]  # (B, Q, S, A, 2)
            near = ((d**2).sum(-1) < rad2[:, None, None]) & a_valid[:, None, None] & (vv[..., None] > 0.05)
            near &= ~overlap_now[:, :, None]
            out = torch.zeros(near.shape[:3], dtype=torch.bool, device=near.device)
            ib, iq, it, ia = torch.nonzero(near, as_tuple=True)
            if len(ib):
                st = steps[it]
                ok = rect_overlap(
                    d[ib, iq, it, ia],
                    hh[ib, iq, it],
                    a_head[ib, ia, st],
                    ego_len,
                    ego_w,
                    a_size[ib, ia, 0],
                    a_size[ib, ia, 1],
                )
                rel = a_pos[ib, ia, st] - sim[ib, iq, st, :2]
                ang = wrap_angle(torch.atan2(rel[:, 1], rel[:, 0]) - hh[ib, iq, it]).abs()
                ok &= ang <= max_angle
                out.index_put_((ib[ok], iq[ok], it[ok]), torch.ones_like(ib[ok], dtype=torch.bool))
            return out

        d0 = center[:, :, 0, None] - a_pos_t[:, None, 0]  # (B, Q, A, 2)
        overlap_now = (
            rect_overlap(
                d0,
                h[:, :, :1].expand_as(d0[..., 0]),
                a_head[:, None, :, 0].expand_as(d0[..., 0]),
                ego_len,
                ego_w,
                a_size[:, None, :, 0],
                a_size[:, None, :, 1],
            )
            & a_valid[:, None]
        )
        all_steps = torch.arange(1, n, device=sim.device)
        fault_step = hits(0.0, math.radians(150.0), all_steps)  # (B, Q, N - 1)
        first = torch.where(fault_step, t[1:], torch.full_like(t[1:], math.inf)).amin(-1)
        no_collision = (~fault_step.any(-1)).to(torch.float64)

        ttc_steps = torch.arange(1, n, cfg.check_every, device=sim.device)
        ttc_bad = torch.zeros_like(no_collision, dtype=torch.bool)
        for shift in cfg.ttc_shifts:
            ttc_bad |= hits(shift, math.radians(30.0), ttc_steps).any(-1)
        ttc = (~ttc_bad).to(torch.float64)

        # Drivable area and driving direction every check_every steps (shapely, per scenario).
        steps = torch.arange(1, n, cfg.check_every, device=sim.device)
        corners = box_corners_torch(center[:, :, steps], h[:, :, steps], torch.tensor(ego_len), torch.tensor(ego_w))
        corners_np = corners.cpu().numpy()
        centers_np = center[:, :, steps].cpu().numpy()
        drivable = np.ones((b, q), bool)
        in_route = np.ones((b, q, len(steps)), bool)
        for i, spec in enumerate(batch.scenarios):
            m = spec.scene.map
            drivable[i] = m.drivable_mask(corners_np[i]).all(axis=(-1, -2))
            flat = centers_np[i].reshape(-1, 2)
            in_route[i] = shapely.contains_xy(paths.route_areas[i], flat[:, 0], flat[:, 1]).reshape(q, -1)
        drivable_t = torch.as_tensor(drivable, device=sim.device)
        drivable_t = drivable_t | ~drivable_t.any(-1, keepdim=True)  # no proposal on the road: ignore the term
        travelled = torch.linalg.norm(torch.diff(center[:, :, steps], dim=2, prepend=center[:, :, :1]), dim=-1)
        onc = torch.cumsum(travelled * torch.as_tensor(~in_route, device=sim.device), -1)
        reset = torch.where(torch.as_tensor(in_route, device=sim.device), onc, torch.zeros_like(onc))
        oncoming = (onc - torch.cummax(reset, -1).values).amax(-1)
        direction = torch.where(oncoming < 2.0, 1.0, torch.where(oncoming < 6.0, 0.5, 0.0)).to(torch.float64)

        # Comfort over the rollout.
        acc, yaw = sim[..., 4], sim[..., 6]
        jerk = torch.diff(acc, dim=-1) / dt
        yaw_acc = torch.diff(yaw, dim=-1) / dt
        comfort = (
            (acc > LON_ACCEL_BOUNDS[0]).all(-1)
            & (acc < LON_ACCEL_BOUNDS[1]).all(-1)
            & (jerk.abs() < MAX_LON_JERK).all(-1)
            & (yaw.abs() < MAX_YAW_RATE).all(-1)
            & (yaw_acc.abs() < MAX_YAW_ACCEL).all(-1)
        ).to(torch.float64)

        multiplicative = no_collision * drivable_t.to(torch.float64) * direction
        s_end, _ = project_on_path(sim[:, :, -1, :2], paths.points, paths.spacing)
        progress = (s_end - s_ego[:, None]).clamp(min=0.0) * multiplicative
        best = progress.amax(-1, keepdim=True)
        progress = torch.where(best > 0.1, progress / best.clamp(min=0.1), (multiplicative > 0).to(torch.float64))
        w_p, w_t, w_c = cfg.weights
        weighted = (w_p * progress + w_t * ttc + w_c * comfort) / (w_p + w_t + w_c)
        return multiplicative * weighted, first


class IDMPolicy(PDMClosedPolicy):
    """IDM lane following: PDM's generator with one proposal (centerline, full speed limit), no scoring."""

    def __init__(self, config: PDMConfig = PDMConfig(lateral_offsets=(0.0,), speed_fractions=(1.0,))) -> None:
        if config.num_proposals != 1:
            raise ValueError("IDMPolicy takes one proposal (one offset, one speed fraction)")
        super().__init__(config, score=False)
