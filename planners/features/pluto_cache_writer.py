"""Writing PLUTO feature caches, and :class:`PlutoFeatureTransform`: a Sample as the dict PLUTO's feature builder
produces (the ``data`` of a cache's ``feature.gz``), so that
``SurroundAugDataset(..., transform=PlutoFeatureTransform())`` yields PLUTO's own inputs. The layout and what is
simplified: :mod:`surround_aug.io.pluto_cache`'s docstring (the reader stays in the plugin; writing needs the
planner's reference lines).
"""

from __future__ import annotations

import gzip
import hashlib
import io
import pickle
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import shapely

from surround_aug.datatypes import (
    AgentType,
    MapData,
    PolygonType,
    Polylines,
    Sample,
    TrafficLight,
)
from surround_aug.geometry.boxes import box_corners
from surround_aug.geometry.se2 import compose
from surround_aug.io.pluto_cache import (
    COST_MAP_RESOLUTION,
    COST_MAP_SIZE,
    FEATURE_FILE,
    MAP_RADIUS,
    MAX_AGENTS,
    POLYGON_POINTS,
    REAR_AXLE_TO_CENTER,
    SIDES,
    TRAJECTORY_FILE,
)
from surround_aug.reframe import recenter_on, reframe


class _Numpy1Pickler(pickle._Pickler):
    """Writes ``numpy._core.*`` globals as ``numpy.core.*`` so numpy 1.x can load the file."""

    def save_global(self, obj, name=None):
        name = name or getattr(obj, "__qualname__", None) or obj.__name__
        module = pickle.whichmodule(obj, name)
        if module.startswith("numpy._core"):
            self.save(module.replace("numpy._core", "numpy.core", 1))
            self.save(name)
            self.write(pickle.STACK_GLOBAL)
            self.memoize(obj)
            return
        super().save_global(obj, name)


def dumps_numpy1(obj: Any) -> bytes:
    """Protocol-4 pickle of ``obj`` with numpy-1 module names."""
    buf = io.BytesIO()
    _Numpy1Pickler(buf, protocol=4).dump(obj)
    return buf.getvalue()


def _write_gz(path: Path, obj: dict) -> None:
    with gzip.open(path, "wb", compresslevel=1) as fh:
        fh.write(dumps_numpy1(obj))


# ---- writing --------------------------------------------------------------------------------------------------


def resample_polylines(pl: Polylines, num_points: int) -> np.ndarray:
    """``(N, num_points, 2)`` evenly spaced by arc length along each polyline (vectorized over all points)."""
    n = len(pl)
    if n == 0:
        return np.zeros((0, num_points, 2))
    pts, off = pl.points, pl.offsets
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=-1)
    seg[off[1:-1] - 1] = 0.0  # no segment between polylines
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    start, stop = arc[off[:-1]], arc[off[1:] - 1]
    target = start[:, None] + (stop - start)[:, None] * np.linspace(0.0, 1.0, num_points)[None]
    idx = np.searchsorted(arc, target, side="right")
    idx = np.clip(idx, off[:-1, None] + 1, off[1:, None] - 1)
    a0, a1 = arc[idx - 1], arc[idx]
    w = np.where(a1 > a0, (target - a0) / np.where(a1 > a0, a1 - a0, 1.0), 0.0)[..., None]
    return pts[idx - 1] * (1.0 - w) + pts[idx] * w


def _road_block_ids(lane_ids: np.ndarray) -> np.ndarray:
    """int32 road block of each lane: the prefix of ``"<block>:<lane>"`` ids, a numeric id itself, else 0."""
    out = []
    for lid in lane_ids.tolist():
        head = str(lid).split(":")[0]
        out.append(int(head) if head.lstrip("-").isdigit() else 0)
    return np.asarray(out, np.int64).clip(-(2**31), 2**31 - 1).astype(np.int32)


def _crosswalk_edges(outlines: Polylines, num_points: int) -> np.ndarray:
    """``(C, 3, num_points, 2)``: midline and the two long edges of each outline's minimum rotated rectangle."""
    c = len(outlines)
    if c == 0:
        return np.zeros((0, 3, num_points, 2))
    rect = shapely.minimum_rotated_rectangle(shapely.polygons([np.asarray(o) for o in outlines]))
    corners = shapely.get_coordinates(shapely.get_exterior_ring(rect)).reshape(c, 5, 2)[:, :4]
    long01 = (
        np.linalg.norm(corners[:, 1] - corners[:, 0], axis=-1) >= np.linalg.norm(corners[:, 2] - corners[:, 1], axis=-1)
    )[:, None, None]
    a = np.where(long01, corners[:, [0, 1]], corners[:, [1, 2]])
    b = np.where(long01, corners[:, [3, 2]], corners[:, [0, 3]])
    s = np.linspace(0.0, 1.0, num_points)[None, :, None]
    edge = lambda e: e[:, :1] * (1 - s) + e[:, 1:] * s  # noqa: E731
    return np.stack([edge(0.5 * (a + b)), edge(a), edge(b)], 1)


def _polygon_features(sample: Sample) -> dict[str, np.ndarray]:
    """PLUTO's ``map`` group for a sample in the rear-axle ego frame."""
    m, cur = sample.map, sample.current
    k = POLYGON_POINTS + 1
    lane_pts = np.stack([resample_polylines(pl, k) for pl in (m.centerlines, m.left_boundaries, m.right_boundaries)], 1)
    walk_pts = _crosswalk_edges(m.crosswalks, k)
    pts = np.concatenate([lane_pts.reshape(-1, 3, k, 2), walk_pts])
    n_l, n_c = m.num_lanes, len(walk_pts)
    ptype = np.concatenate(
        [np.where(m.is_connector, PolygonType.LANE_CONNECTOR, PolygonType.LANE), np.full(n_c, PolygonType.CROSSWALK)]
    ).astype(np.int8)
    on_route = np.concatenate([np.isin(np.arange(n_l), sample.route_lanes), np.zeros(n_c, bool)])
    tl = np.concatenate([sample.traffic_lights[:, cur], np.full(n_c, TrafficLight.UNKNOWN)]).astype(np.int8)
    limit = np.concatenate([m.speed_limit, np.full(n_c, np.nan)])
    block = np.concatenate([_road_block_ids(m.lane_ids), np.zeros(n_c, np.int32)]).astype(np.int32)
    pos, vec = pts[:, :, :-1], np.diff(pts, axis=2)
    orient = np.arctan2(vec[..., 1], vec[..., 0])
    valid = (np.abs(pos[:, 0]) < MAP_RADIUS).all(-1)
    keep = valid.any(-1)
    mid = POLYGON_POINTS // 2
    out = {
        "point_position": pos,
        "point_vector": vec,
        "point_orientation": orient,
        "point_side": np.tile(SIDES, (len(pts), 1)),
        "polygon_center": np.concatenate([pos[:, 0, mid], orient[:, 0, mid, None]], -1),
        "polygon_position": pos[:, 0, 0],
        "polygon_orientation": orient[:, 0, 0],
        "polygon_type": ptype,
        "polygon_on_route": on_route,
        "polygon_tl_status": tl,
        "polygon_speed_limit": np.where(np.isfinite(limit), limit, 0.0),
        "polygon_has_speed_limit": np.isfinite(limit),
        "polygon_road_block_id": block,
        "valid_mask": valid,
    }
    return {key: np.ascontiguousarray(v[keep]) for key, v in out.items()}


def _cost_map(m: MapData) -> np.ndarray:
    """``(600, 600, 1)`` float16 signed distance (m, + inside) to the drivable-area edge; row = 300 - y / 0.2."""
    from scipy.ndimage import distance_transform_edt

    half = COST_MAP_SIZE // 2
    ij = np.arange(COST_MAP_SIZE)
    x = (ij - half) * COST_MAP_RESOLUTION
    y = (half - ij) * COST_MAP_RESOLUTION
    xx, yy = np.meshgrid(x, y)
    inside = (
        m.drivable_mask(np.stack([xx, yy], -1))
        if m.num_lanes or len(m.drivable_areas)
        else np.zeros((COST_MAP_SIZE, COST_MAP_SIZE), bool)
    )
    sdf = (distance_transform_edt(inside) - distance_transform_edt(~inside)) * COST_MAP_RESOLUTION
    return sdf.astype(np.float16)[..., None]


@dataclass(frozen=True, eq=False)
class CausalLabels:
    """PLUTO's ``causal`` labels of a sample, per row of its tracks (row 0 = ego).

    Attributes:
        interaction_label: ``(A,)`` int64, ``ego_step - agent_step`` of the closest overlapping pair of future
            boxes within 4 s (0 = none; positive = the agent passes the conflict point first).
        leading: ``(A,)`` bool, agents on the ego's path ahead now.
        leading_distance: ``(A,)`` float64, m, their arc length along the path from the ego (inf if not leading).
        free_path_points: ``(K, 3)`` float64 (x, y, heading) in the cache's rear-axle frame, the ego path's points
            where a leading agent may be inserted; ``(0,)`` when there is no room (PLUTO's empty value).
        waiting_for_red_light: the ego waits (below 2 m/s) before a red lane of its path with no leading agent
            before it.
    """

    interaction_label: np.ndarray
    leading: np.ndarray
    leading_distance: np.ndarray
    free_path_points: np.ndarray
    waiting_for_red_light: bool


def causal_labels(centred: Sample) -> CausalLabels:
    """The causal labels of an ego-centred sample (box centre at the origin), by the rules the contrastive
    augmenter applies to training samples (:mod:`planners.pluto.contrastive`; PLUTO's feature builder, spec §4.2):
    the ego path is the reference line its GT future follows best, leading agents lie on it ahead within half the
    two widths, and the free path runs from ``v^2 / 10 + L / 2 + 3`` m to ``max(7, v^2 / 3) - 3`` m, cut at the
    first leading agent or red lane."""
    from planners.pluto.contrastive import ContrastiveAugmenter, ego_path, interaction_labels, leading_agents

    augmenter = ContrastiveAugmenter()
    cfg = augmenter.config
    path = ego_path(centred, cfg)
    labels = interaction_labels(centred.tracks, centred.current, cfg.interaction_horizon, cfg.interaction_distance)
    leading, lead_arc = leading_agents(centred, path)
    red = augmenter.red_lanes(centred, path, lead_arc)
    start, end = augmenter.free_path(centred, path, lead_arc, red)
    points = path.points
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(points, axis=0), axis=-1))])
    keep = (arc >= start) & (arc <= end)
    free = np.zeros(0)
    if keep.any() and len(points) > 1:
        step = np.diff(points, axis=0)
        heading = np.arctan2(step[:, 1], step[:, 0])
        heading = np.concatenate([heading, heading[-1:]])
        free = np.concatenate([points[keep] + [REAR_AXLE_TO_CENTER, 0.0], heading[keep, None]], -1).astype(np.float64)
    return CausalLabels(labels, leading, lead_arc, free, bool(len(red)))


def sample_to_feature(sample: Sample, max_agents: int = MAX_AGENTS) -> tuple[dict, np.ndarray]:
    """A Sample (any frame; row 0 = ego) -> ``(PLUTO data dict, trajectory (8, 3) float32)`` (module docstring).

    Raises ``ValueError`` naming the scene when no reference line can be built (PLUTO asserts on load).
    """
    from planners.features.ragged import project_on_lines
    from planners.features.reference_lines import build_reference_lines
    from planners.features.types import PlutoFeatureConfig
    from surround_aug.ego_state import ego_current_state

    cur, fut = sample.current, sample.window.future_steps
    centred = recenter_on(sample, 0)  # ego box centre at the origin
    rear = np.array([-REAR_AXLE_TO_CENTER, 0.0, 0.0])
    world = compose(centred.scene_from_sample, rear)
    s = reframe(centred, np.array([REAR_AXLE_TO_CENTER, 0.0, 0.0]))
    tr = s.tracks
    # agents: ego + the nearest present now
    present = np.flatnonzero(tr.valid[1:, cur]) + 1
    dist = np.linalg.norm(tr.position[present, cur] - tr.position[0, cur], axis=-1)
    order = np.concatenate([[0], present[np.argsort(dist, kind="stable")[:max_agents]]]).astype(np.int64)
    valid = tr.valid[order]
    pos = tr.position[order].copy()
    head = tr.heading[order].copy()
    pos[0] -= REAR_AXLE_TO_CENTER * np.stack([np.cos(head[0]), np.sin(head[0])], -1)
    v3 = valid[..., None]
    pos, head = np.where(v3, pos, 0.0), np.where(valid, head, 0.0)
    vel = np.where(v3, tr.velocity[order], 0.0)
    shape = np.where(v3, tr.size[order][..., ::-1], 0.0)
    cat = tr.agent_type[order].astype(np.int8)
    cat[cat == AgentType.EGO] = AgentType.VEHICLE
    cat[0] = AgentType.EGO
    ok_t = valid[:, cur + 1 :]
    target = np.concatenate(
        [pos[:, cur + 1 :] - pos[:, cur : cur + 1], (head[:, cur + 1 :] - head[:, cur : cur + 1])[..., None]], -1
    )
    target = np.where(ok_t[..., None], target, 0.0)
    state = ego_current_state(tr, 0, cur, s.dt)
    state[0:3] = 0.0
    # map, static objects
    polys = _polygon_features(s)
    objs = s.map.static_objects
    centre = np.array([REAR_AXLE_TO_CENTER, 0.0])
    near = np.linalg.norm(objs.position - centre, axis=-1) <= MAP_RADIUS
    if near.any():
        corners = box_corners(objs.position[near], objs.heading[near], objs.size[near, 0], objs.size[near, 1])
        probe = np.concatenate([corners, objs.position[near, None]], 1)
        near[np.flatnonzero(near)] = s.map.drivable_mask(probe).any(-1)
    # reference lines and the ego's GT projection on them
    cfg = PlutoFeatureConfig()
    lines = build_reference_lines(s.map, s.route_lanes, cfg)
    if len(lines) == 0 or not lines.valid.any():
        raise ValueError(f"scene '{sample.provenance.scene_id}': no reference line for the ego, PLUTO would reject it")
    lvec = np.zeros_like(lines.position)
    lvec[:, :-1] = np.diff(lines.position, axis=1)
    lvec = np.where(lines.valid[..., None], lvec, 0.0)
    lorient = np.where(lines.valid, np.arctan2(lvec[..., 1], lvec[..., 0]), 0.0)
    gt_steps = cur + np.arange(1, 9) * int(round(1.0 / s.dt))
    gt_steps = np.minimum(gt_steps, tr.num_steps - 1)
    arc, lateral = project_on_lines(pos[0, gt_steps], lines.position, lines.valid)
    projection = np.where(np.isfinite(np.stack([arc, lateral], -1)), np.stack([arc, lateral], -1), 0.0)
    causal = causal_labels(centred)
    red_route = polys["polygon_on_route"] & (polys["polygon_tl_status"] == TrafficLight.RED)
    data = {
        "current_state": state.astype(np.float64),
        "origin": np.asarray(world[:2], np.float64),
        "angle": np.float64(world[2]),
        "agent": {
            "position": pos,
            "heading": head,
            "velocity": vel,
            "shape": shape,
            "category": cat,
            "valid_mask": valid.copy(),
            "target": target,
        },
        "static_objects": {
            "position": objs.position[near].astype(np.float64).reshape(-1, 2),
            "heading": objs.heading[near].astype(np.float64).reshape(-1),
            "shape": objs.size[near][:, ::-1].astype(np.float64).reshape(-1, 2),
            "category": objs.object_type[near].astype(np.float64).reshape(-1),
            "valid_mask": np.ones(int(near.sum()), bool),
        },
        "map": polys,
        "reference_line": {
            "position": lines.position.astype(np.float64),
            "vector": lvec,
            "orientation": lorient,
            "valid_mask": lines.valid.copy(),
            "future_projection": projection,
        },
        "causal": {
            "leading_agent_mask": causal.leading[order],
            "leading_distance": np.where(causal.leading, causal.leading_distance, 0.0)[order],
            "interaction_label": causal.interaction_label[order].astype(np.float64),
            "ego_care_red_light_mask": red_route,
            "fixed_ego_future_valid_mask": valid[0, cur + 1 : cur + 1 + fut].copy(),
            "free_path_points": causal.free_path_points,
            "is_waiting_for_red_light_without_lead": causal.waiting_for_red_light,
        },
        "cost_maps": _cost_map(s.map),
    }
    traj = np.concatenate([pos[0, gt_steps], head[0, gt_steps, None]], -1).astype(np.float32)
    return data, traj


def write_entry(root: str | Path, log_name: str, scenario_type: str, token: str, sample: Sample) -> Path:
    """Write ``<root>/<log>/<type>/<token>/{feature,trajectory}.gz`` for ``sample``; returns the entry folder."""
    if any(ch.isdigit() for ch in scenario_type):
        raise ValueError(f"scenario type '{scenario_type}' has a digit: PLUTO's type filter would not find it")
    data, traj = sample_to_feature(sample)
    folder = Path(root) / log_name / scenario_type / token
    folder.mkdir(parents=True, exist_ok=True)
    _write_gz(folder / FEATURE_FILE, {"data": data})
    _write_gz(folder / TRAJECTORY_FILE, {"data": traj})
    return folder


def write_samples(root: str | Path, samples: Sequence[Sample], log_name: str, scenario_type: str) -> list[Path]:
    """Write many samples as entries of one log and type; tokens are 16 hex digits of a hash of the provenance."""
    out = []
    for s in samples:
        p = s.provenance
        key = f"{p.scene_id}|{p.current_step}|{p.ego_track_id}".encode()
        out.append(write_entry(root, log_name, scenario_type, hashlib.blake2b(key, digest_size=8).hexdigest(), s))
    return out


class PlutoFeatureTransform:
    """``Sample -> dict``: the arrays PLUTO's feature builder writes to ``feature.gz`` (names, shapes, dtypes and
    the ego frame as :func:`sample_to_feature`), for ``SurroundAugDataset(transform=...)``; picklable for workers."""

    def __init__(self, max_agents: int = MAX_AGENTS) -> None:
        self.max_agents = int(max_agents)

    def __call__(self, sample: Sample) -> dict:
        return sample_to_feature(sample, self.max_agents)[0]
