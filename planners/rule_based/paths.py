"""Route centerlines for the rule-based planner and scorer, built once per batch, and path-frame kernels.

A path is the route's centerline from the expert's initial pose, resampled every ``spacing`` m (``(B, P, 2)``, scene
frame), extended straight past the route's end. Arc length ``s`` (m) and signed lateral offset (m, left positive)
are measured along it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
import torch

from planners.sim.scenarios import ScenarioBatch
from surround_aug.datatypes import MapData
from surround_aug.geometry.polylines import resample_by_spacing
from surround_aug.geometry.se2_torch import wrap_angle
from surround_aug.route import nearest_lanes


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
        spacing: m between points.
        point_speed_limit: ``(B, P)`` float64, m/s, speed limit of the lane each point lies on (the fallback where
            unknown; the last lane's past the route's end).
        stop_pose: ``(B, S, 3)`` float64 ``[x, y, heading]`` of the start of each path lane (red-light obstacles).
        stop_width: ``(B, S)`` float64, m, lane width there.
    """

    points: torch.Tensor
    heading: torch.Tensor
    speed_limit: torch.Tensor
    stop_s: torch.Tensor
    stop_lane: torch.Tensor
    route_areas: tuple
    spacing: float
    point_speed_limit: torch.Tensor
    stop_pose: torch.Tensor
    stop_width: torch.Tensor

    def index(self, rows: torch.Tensor) -> RoutePaths:
        """The paths of batch ``rows`` (a 1-D index tensor)."""
        r = rows.tolist()
        return RoutePaths(
            points=self.points[rows],
            heading=self.heading[rows],
            speed_limit=self.speed_limit[rows],
            stop_s=self.stop_s[rows],
            stop_lane=self.stop_lane[rows],
            route_areas=tuple(self.route_areas[i] for i in r),
            spacing=self.spacing,
            point_speed_limit=self.point_speed_limit[rows],
            stop_pose=self.stop_pose[rows],
            stop_width=self.stop_width[rows],
        )


def _lane_length(map_data: MapData, lane: int) -> float:
    return float(np.linalg.norm(np.diff(map_data.centerlines[lane], axis=0), axis=-1).sum())


def path_lanes(map_data: MapData, route: np.ndarray, pose: np.ndarray, length: float) -> list[int]:
    """Lanes from the ego's lane along the route (else the first successor) until ``length`` m are covered."""
    lane, _ = nearest_lanes(map_data, pose[None, :2], pose[None, 2])
    if lane[0] < 0:
        lane, _ = nearest_lanes(map_data, pose[None, :2])
    lanes = [int(lane[0])]
    route_list = [int(r) for r in route]
    total = _lane_length(map_data, lanes[0])
    while total < length and len(lanes) < 64:
        succ = [int(s) for s in map_data.successors_of(lanes[-1]) if int(s) not in lanes]
        if not succ:
            break
        on_route = [s for s in succ if s in route_list]
        lanes.append(on_route[0] if on_route else succ[0])
        total += _lane_length(map_data, lanes[-1])
    return lanes


def build_route_paths(
    batch: ScenarioBatch, length: float = 300.0, spacing: float = 1.0, fallback_speed_limit: float = 15.0
) -> RoutePaths:
    """Centerlines of ``length`` m from each expert's initial pose along its route (see :class:`RoutePaths`)."""
    n = int(round(length / spacing)) + 1
    pts, limits, point_limits, stops, stop_lanes, areas, stop_pose, stop_width = [], [], [], [], [], [], [], []
    init = batch.initial_state.pose.cpu().numpy()
    for i, spec in enumerate(batch.scenarios):
        m = spec.scene.map
        lanes = path_lanes(m, batch.route_lanes[i], init[i], length)
        parts = [m.centerlines[lanes[0]]] + [m.centerlines[k][1:] for k in lanes[1:]]
        lengths = np.asarray([_lane_length(m, k) for k in lanes])
        line = np.concatenate(parts)
        line = line[np.r_[True, np.linalg.norm(np.diff(line, axis=0), axis=-1) > 1e-6]]
        res = resample_by_spacing(line, spacing, max_points=n)
        if len(res) < n:  # extend straight along the last direction
            d = res[-1] - res[-2]
            d = d / max(np.linalg.norm(d), 1e-9)
            extra = res[-1] + np.outer(np.arange(1, n - len(res) + 1) * spacing, d)
            res = np.concatenate([res, extra])
        pts.append(res)
        lane_limits = np.where(np.isfinite(m.speed_limit[lanes]), m.speed_limit[lanes], fallback_speed_limit)
        limits.append(float(lane_limits[0]))
        starts = np.cumsum(np.r_[0.0, lengths[:-1]])
        which = np.clip(np.searchsorted(starts, np.arange(n) * spacing, side="right") - 1, 0, len(lanes) - 1)
        point_limits.append(lane_limits[which])
        stops.append(starts)
        stop_lanes.append(np.asarray(lanes))
        first = np.stack([m.centerlines[k][0] for k in lanes])
        second = np.stack([m.centerlines[k][1] for k in lanes])
        d = second - first
        stop_pose.append(np.concatenate([first, np.arctan2(d[:, 1], d[:, 0])[:, None]], -1))
        stop_width.append(
            np.asarray([np.linalg.norm(m.left_boundaries[k][0] - m.right_boundaries[k][0]) for k in lanes])
        )
        area = shapely.union_all([shapely.make_valid(shapely.Polygon(m.lane_polygon(k))) for k in lanes])
        shapely.prepare(area)
        areas.append(area)
    s_max = max(len(s) for s in stops)
    b = len(stops)
    stop_s = np.full((b, s_max), np.inf)
    stop_lane = np.full((b, s_max), -1, np.int64)
    pose_pad = np.zeros((b, s_max, 3))
    width_pad = np.zeros((b, s_max))
    for i in range(b):
        k = len(stops[i])
        stop_s[i, :k], stop_lane[i, :k], pose_pad[i, :k], width_pad[i, :k] = (
            stops[i],
            stop_lanes[i],
            stop_pose[i],
            stop_width[i],
        )
    points = np.stack(pts)
    seg = np.diff(points, axis=1)
    seg_h = np.arctan2(seg[..., 1], seg[..., 0])
    heading = np.unwrap(np.concatenate([seg_h[:, :1], seg_h], 1), axis=1)
    heading[:, 1:-1] = 0.5 * (heading[:, 1:-1] + heading[:, 2:])
    dev = batch.device

    def t(x, dtype=torch.float64):
        return torch.as_tensor(np.asarray(x), dtype=dtype, device=dev)

    return RoutePaths(
        points=t(points),
        heading=t(heading),
        speed_limit=t(limits),
        stop_s=t(stop_s),
        stop_lane=t(stop_lane, torch.int64),
        route_areas=tuple(areas),
        spacing=spacing,
        point_speed_limit=t(np.stack(point_limits)),
        stop_pose=t(pose_pad),
        stop_width=t(width_pad),
    )


def project_on_path(
    points: torch.Tensor,
    path: torch.Tensor,
    spacing: float,
    start: torch.Tensor | None = None,
    window: int | torch.Tensor | None = None,
) -> tuple[torch.Tensor, torch.Tensor]:
    """Arc length and signed lateral offset (m, left positive) of points ``(B, N, 2)`` on paths ``(B, P, 2)``.

    The nearest path vertex (one batched matmul), then the exact projection on its two adjacent segments: on paths
    resampled every ``spacing`` m this is the nearest point of the polyline. ``start (B,)`` (m) and ``window``
    (segments; an int, or ``(B,)`` long for a window per row) restrict the search to ``[start, start + window *
    spacing]`` (no jumps to a far part of a path that passes near itself). Points beyond the ends project on the end
    points. A row's answer depends on its own inputs only, never on the other rows of the batch.
    """
    p = path.shape[1]
    offset = torch.zeros(path.shape[0], 1, dtype=torch.long, device=path.device)
    segments = torch.full((path.shape[0], 1), p - 1, dtype=torch.long, device=path.device)  # per row, in the search
    if start is not None:
        rows = torch.as_tensor(window if window is not None else 0, device=path.device).long().expand(path.shape[0])
        if window is None or bool((rows < 1).any()):
            raise ValueError("project_on_path: a start needs a window of >= 1 segments")
        offset = (start / spacing).floor().long().clamp(0, p - 2)[:, None]
        segments = (offset + rows[:, None]).clamp(max=p - 1) - offset
        idx = (offset + torch.arange(int(rows.max()) + 1, device=path.device)).clamp(max=p - 1)
        path = torch.gather(path, 1, idx[..., None].expand(*idx.shape, 2))
    # Vertices past a row's own window (the padding of a shorter window, or copies of the last vertex) are never
    # nearest: a row's answer does not depend on the other rows, and s never runs past the path's end.
    outside = torch.arange(path.shape[1], device=path.device) > segments  # (B, W + 1)
    d2v = (points**2).sum(-1)[..., None] - 2.0 * points @ path.transpose(1, 2) + (path**2).sum(-1)[:, None]
    nearest = d2v.masked_fill(outside[:, None], math.inf).argmin(-1)  # (B, N)
    seg = torch.minimum(torch.stack([nearest - 1, nearest], 0).clamp(min=0), segments[None] - 1)  # (2, B, N)
    flat = seg.permute(1, 0, 2).reshape(path.shape[0], -1)  # (B, 2N)
    a = torch.gather(path, 1, flat[..., None].expand(*flat.shape, 2)).reshape(path.shape[0], 2, -1, 2)
    b = torch.gather(path, 1, (flat + 1)[..., None].expand(*flat.shape, 2)).reshape(path.shape[0], 2, -1, 2)
    ab = b - a
    ap = points[:, None] - a
    u = ((ap * ab).sum(-1) / (ab**2).sum(-1).clamp(min=1e-12)).clamp(0.0, 1.0)
    d2 = ((ap - u[..., None] * ab) ** 2).sum(-1)  # (B, 2, N)
    pick = d2.argmin(1, keepdim=True)  # (B, 1, N)
    seg_k = torch.gather(seg.permute(1, 0, 2), 1, pick).squeeze(1)
    uk = torch.gather(u, 1, pick).squeeze(1)
    dk = torch.gather(d2, 1, pick).squeeze(1)
    abk = torch.gather(ab, 1, pick[..., None].expand(-1, -1, -1, 2)).squeeze(1)
    apk = torch.gather(ap, 1, pick[..., None].expand(-1, -1, -1, 2)).squeeze(1)
    s = (offset + seg_k).to(points.dtype) * spacing + uk * spacing
    cross = abk[..., 0] * apk[..., 1] - abk[..., 1] * apk[..., 0]
    return s, torch.sign(cross) * dk.sqrt()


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


def path_speed_limit(paths: RoutePaths, s: torch.Tensor) -> torch.Tensor:
    """Speed limit (m/s) at arc lengths ``s (B, ...)`` (the nearest point's lane)."""
    b, p = paths.point_speed_limit.shape
    idx = (s / paths.spacing).round().long().clamp(0, p - 1)
    return torch.gather(paths.point_speed_limit, 1, idx.reshape(b, -1)).reshape(s.shape)
