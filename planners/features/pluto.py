"""PLUTO-like featurizer: ``Sample -> PlutoFeatures`` (spec §1), vectorized over agents, steps and polygons.

Frame: the ego frame's origin is the ego's BOX CENTRE at the current step (PLUTO uses the rear axle), x along
its heading. A sample not already in that frame is re-centred with :func:`surround_aug.reframe.recenter_on`.
A sample with no reference line raises :class:`NoReferenceLineError`; wrap the featurizer in
:class:`SkipInvalid` to get ``None`` instead, which :func:`planners.collate.collate` drops and counts.
"""

from __future__ import annotations

import numpy as np

from planners.features.cost_map import drivable_sdf
from planners.features.map_polygons import (
    MapPolygons,
    crosswalk_polygons,
    lane_polygons,
    on_drivable_area,
    polygon_features,
)
from planners.features.ragged import project_on_lines
from planners.features.red_light import red_light_entry
from planners.features.reference_lines import ReferenceLines, build_reference_lines
from planners.features.types import (
    PROJECTION_SECONDS,
    ContrastiveFeatures,
    NoReferenceLineError,
    PlutoFeatureConfig,
    PlutoFeatures,
)
from surround_aug.datatypes.enums import AgentType
from surround_aug.datatypes.sample import Sample
from surround_aug.ego_state import ego_current_state
from surround_aug.geometry.boxes import box_corners
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.reframe import recenter_on

__all__ = [
    "ContrastiveFeatures",
    "NoReferenceLineError",
    "PlutoFeatureConfig",
    "PlutoFeaturizer",
    "PlutoFeatures",
    "SkipInvalid",
    "ego_centred",
]

#: A sample is taken as ego-centred when the ego's current pose is within this of the origin (m, rad).
CENTRED_TOLERANCE = 1e-6

_F32 = np.float32


def ego_centred(sample: Sample) -> Sample:
    """``sample`` itself if row 0 sits at the origin with heading 0 at the current step, else re-centred on it."""
    cur = sample.current
    pose = np.abs([*sample.tracks.position[0, cur], wrap_angle(sample.tracks.heading[0, cur])])
    return sample if pose.max() <= CENTRED_TOLERANCE else recenter_on(sample, 0)


def agent_rows(sample: Sample, max_agents: int, radius: float | None) -> np.ndarray:
    """``(N,)`` rows of the non-ego agents present at the current step, nearest first (box-centre distance)."""
    tracks, cur = sample.tracks, sample.current
    rows = np.flatnonzero(tracks.valid[1:, cur]) + 1
    dist = np.linalg.norm(tracks.position[rows, cur] - tracks.position[0, cur], axis=-1)
    if radius is not None:
        rows, dist = rows[dist <= radius], dist[dist <= radius]
    return rows[np.argsort(dist, kind="stable")[:max_agents]]


def history_differences(position, heading, velocity, size, valid) -> np.ndarray:
    """``(N, H-1, 9)`` [dx, dy, dvx, dvy, cos dpsi, sin dpsi, width, length, pair_valid] from ``(N, H, ...)`` arrays
    (``size`` is (length, width)); 0 wherever either step of the pair is invalid."""
    pair = valid[:, 1:] & valid[:, :-1]
    dpsi = wrap_angle(heading[:, 1:] - heading[:, :-1])
    out = np.concatenate(
        [
            np.diff(position, axis=1),
            np.diff(velocity, axis=1),
            np.cos(dpsi)[..., None],
            np.sin(dpsi)[..., None],
            size[:, 1:, ::-1],
            pair[..., None].astype(float),
        ],
        -1,
    )
    return np.where(pair[..., None], out, 0.0).astype(_F32)


def future_targets(position, heading, velocity, valid, current: int, relative: bool) -> tuple[np.ndarray, np.ndarray]:
    """``(N, F, 6)`` [x, y, cos psi, sin psi, vx, vy] over the future steps (relative to the current pose when
    ``relative``) and ``(N, F)`` validity; 0 where invalid. Inputs ``(N, T, ...)`` in the ego frame."""
    fut = slice(current + 1, None)
    pos, psi = position[:, fut], heading[:, fut]
    if relative:
        pos = pos - position[:, current : current + 1]
        psi = psi - heading[:, current : current + 1]
    ok = valid[:, fut]
    target = np.concatenate([pos, np.cos(psi)[..., None], np.sin(psi)[..., None], velocity[:, fut]], -1)
    return np.where(ok[..., None], target, 0.0).astype(_F32), ok


def future_projection(lines: ReferenceLines, ego_future: np.ndarray, ego_valid: np.ndarray, dt: float) -> np.ndarray:
    """``(R, 8, 2)`` (arc, lateral) m of the ego GT future at 1..8 s on each line; 0 where the step is missing."""
    steps = np.rint(np.arange(1, PROJECTION_SECONDS + 1) / dt).astype(np.int64) - 1
    present = steps < len(ego_future)
    idx = np.where(present, steps, 0)
    ok = present & ego_valid[idx]
    if not ok.any():  # no known future (closed loop): nothing to project
        return np.zeros((len(lines), PROJECTION_SECONDS, 2), _F32)
    arc, lateral = project_on_lines(ego_future[idx], lines.position, lines.valid)
    out = np.stack([arc, lateral], -1)
    return np.where(ok[None, :, None] & np.isfinite(out), out, 0.0).astype(_F32)


def reference_arrays(lines: ReferenceLines) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """``(R, Q, 2)`` vectors to the next point (the last valid one repeats the previous), orientation ``(R, Q)``."""
    pos = lines.position
    vec = np.zeros_like(pos)
    vec[:, :-1] = np.diff(pos, axis=1)
    n = lines.valid.sum(-1)
    last = np.maximum(n - 1, 0)
    r = np.arange(len(pos))
    vec[r, last] = vec[r, np.maximum(last - 1, 0)]
    vec = np.where(lines.valid[..., None], vec, 0.0)
    orient = np.where(lines.valid, np.arctan2(vec[..., 1], vec[..., 0]), 0.0)
    return pos.astype(_F32), vec.astype(_F32), orient.astype(_F32)


class PlutoFeaturizer:
    """``Sample -> PlutoFeatures``; stateless apart from its config (safe in DataLoader workers)."""

    def __init__(self, config: PlutoFeatureConfig | None = None) -> None:
        self.config = config or PlutoFeatureConfig()

    def __call__(self, sample: Sample) -> PlutoFeatures:
        return self.featurize(sample)[0]

    def featurize(self, sample: Sample, cost_map: np.ndarray | None = None) -> tuple[PlutoFeatures, ReferenceLines]:
        """The features of ``sample`` (re-centred on the ego when needed) and the reference lines they hold.
        ``cost_map``: the sample's cost map when the caller already has it (a CIL positive's, resampled from the
        anchor's), else it is rasterised here when ``cost_map_size > 0``."""
        cfg = self.config
        sample = ego_centred(sample)
        tracks, cur = sample.tracks, sample.current
        lines = build_reference_lines(sample.map, sample.route_lanes, cfg)
        if len(lines) == 0:
            prov = sample.provenance
            raise NoReferenceLineError(prov.scene_id, prov.current_step, prov.ego_track_id)
        ego_state = ego_current_state(tracks, 0, cur, sample.dt)
        ego_state[0:3] = 0.0
        ego_target, ego_target_valid = future_targets(
            tracks.position[:1], tracks.heading[:1], tracks.velocity[:1], tracks.valid[:1], cur, relative=False
        )
        ego_target_valid = ego_target_valid[0].copy()  # a view of the tracks' validity: never written through
        if cfg.mask_red_light_future:
            cut = red_light_entry(sample)
            if cut is not None:
                ego_target_valid[cut:] = False
        ego_target = np.where(ego_target_valid[:, None], ego_target[0], 0.0).astype(_F32)

        lanes = lane_polygons(sample.map, cfg.map_radius, cfg.points_per_polyline)
        crosswalks = crosswalk_polygons(sample.map, cfg.map_radius, cfg.points_per_polyline)
        polys = polygon_features(
            sample.map,
            lanes,
            crosswalks,
            sample.route_lanes,
            sample.traffic_lights[:, cur],
            cfg.map_radius,
            cfg.max_polygons,
        )
        static = self._static_objects(sample, lanes)
        ref_pos, ref_vec, ref_orient = reference_arrays(lines)
        projection = future_projection(lines, tracks.position[0, cur + 1 :], ego_target_valid, sample.dt)
        prov = sample.provenance
        if cost_map is None and cfg.cost_map_size:
            cost_map = drivable_sdf(sample.map, cfg.cost_map_size, cfg.cost_map_resolution)
        features = PlutoFeatures(
            ego_state=ego_state.astype(_F32),
            **self.agent_fields(sample),
            ego_target=ego_target,
            ego_target_valid=ego_target_valid,
            map_point_position=polys.point_position,
            map_point_vector=polys.point_vector,
            map_point_orientation=polys.point_orientation,
            map_polygon_center=polys.polygon_center,
            map_polygon_position=polys.polygon_position,
            map_polygon_orientation=polys.polygon_orientation,
            map_polygon_type=polys.polygon_type,
            map_polygon_on_route=polys.polygon_on_route,
            map_polygon_tl_status=polys.polygon_tl_status,
            map_polygon_speed_limit=polys.polygon_speed_limit,
            map_polygon_has_speed_limit=polys.polygon_has_speed_limit,
            map_valid=polys.valid,
            static_position=static[0],
            static_heading=static[1],
            static_shape=static[2],
            static_type=static[3],
            static_valid=static[4],
            reference_position=ref_pos,
            reference_vector=ref_vec,
            reference_orientation=ref_orient,
            reference_valid=lines.valid.copy(),
            reference_future_projection=projection,
            scene_id=prov.scene_id,
            augmented=bool(prov.augmented),
            cost_map=cost_map,
            cost_map_resolution=cfg.cost_map_resolution if cost_map is not None else 0.0,
        )
        return features, lines

    def agent_fields(self, sample: Sample) -> dict[str, np.ndarray]:
        """The ``agent_*`` fields of an ego-centred ``sample``: the nearest ``max_agents`` non-ego agents present
        now, history differences ``(N, H-1, 9)``, current pose / velocity / shape, type, and future targets
        relative to each agent's current pose ``(N, F, 6)``. A CIL negative that only adds or removes agents is the
        anchor's features with these replaced."""
        cfg = self.config
        tracks, cur, window = sample.tracks, sample.current, sample.window
        rows = agent_rows(sample, cfg.max_agents, cfg.agent_radius)
        hist = slice(cur - window.history_steps + 1, cur + 1)
        position, heading = tracks.position[rows], tracks.heading[rows]
        velocity, size, valid = tracks.velocity[rows], tracks.size[rows], tracks.valid[rows]
        agent_type = tracks.agent_type[rows].astype(np.int64)
        agent_type[agent_type == AgentType.EGO] = AgentType.VEHICLE  # a former ego is an ordinary vehicle
        agent_target, agent_target_valid = future_targets(position, heading, velocity, valid, cur, relative=True)
        return {
            "agent_history": history_differences(
                position[:, hist], heading[:, hist], velocity[:, hist], size[:, hist], valid[:, hist]
            ),
            "agent_position": position[:, cur].astype(_F32),
            "agent_heading": heading[:, cur].astype(_F32),
            "agent_velocity": velocity[:, cur].astype(_F32),
            "agent_shape": size[:, cur, ::-1].astype(_F32),
            "agent_type": agent_type,
            "agent_valid": valid[:, cur].copy(),
            "agent_target": agent_target,
            "agent_target_valid": agent_target_valid,
        }

    def _static_objects(self, sample: Sample, lanes: MapPolygons) -> tuple[np.ndarray, ...]:
        """Static objects within ``static_radius`` whose box (corners or centre) lies on the drivable area
        (the resampled lane polygons near the ego, plus the map's extra drivable areas)."""
        objs = sample.map.static_objects
        keep = np.linalg.norm(objs.position, axis=-1) <= self.config.static_radius
        if keep.any():
            corners = box_corners(objs.position[keep], objs.heading[keep], objs.size[keep, 0], objs.size[keep, 1])
            probe = np.concatenate([corners, objs.position[keep, None]], 1)  # (K, 5, 2)
            keep[np.flatnonzero(keep)] = on_drivable_area(sample.map, lanes, probe).any(-1)
        return (
            objs.position[keep].astype(_F32),
            objs.heading[keep].astype(_F32),
            objs.size[keep, ::-1].astype(_F32),
            objs.object_type[keep].astype(np.int64),
            np.ones(int(keep.sum()), bool),
        )


class SkipInvalid:
    """Wrap a featurizer: samples it rejects with :class:`NoReferenceLineError` give ``None``.

    ``collate`` drops ``None`` items and counts them in ``PlutoBatch.num_skipped``, so the DataModule can
    report how many samples were skipped (nothing is dropped silently). ``skipped`` counts them per process.
    """

    def __init__(self, featurizer: PlutoFeaturizer) -> None:
        self.featurizer = featurizer
        self.skipped = 0

    def __call__(self, sample: Sample) -> PlutoFeatures | None:
        try:
            return self.featurizer(sample)
        except NoReferenceLineError:
            self.skipped += 1
            return None
