"""PLUTO-like feature containers (numpy, one sample) and the feature configuration.

Shapes use ``N`` non-ego agents, ``H`` history steps (the current step included), ``F`` future steps,
``M`` map polygons, ``P = points_per_polyline - 1`` segments per polyline, ``S`` static objects,
``R`` reference lines of ``Q`` points. Everything is in the ego frame: origin = the ego's BOX CENTRE at
the current step, x-axis = its heading (PLUTO uses the rear axle; our scenes store box centres).
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from surround_aug.errors import SurroundAugError

#: Seconds of the ego future projected on every reference line (label assignment).
PROJECTION_SECONDS = 8


class NoReferenceLineError(SurroundAugError, ValueError):
    """A sample has no reference line: PLUTO cannot train on it (its lateral queries would be empty).

    Raised by :class:`~planners.features.pluto.PlutoFeaturizer`; :class:`~planners.features.pluto.SkipInvalid`
    turns it into ``None`` so that :func:`~planners.collate.collate` drops the item and counts it in
    ``PlutoBatch.num_skipped``.
    """

    def __init__(self, scene_id: str, current_step: int, ego_track_id: str) -> None:
        self.scene_id = scene_id
        self.current_step = current_step
        self.ego_track_id = ego_track_id
        super().__init__(
            f"scene '{scene_id}', field 'reference_lines': no reference line for ego track '{ego_track_id}' "
            f"at step {current_step} (no heading-compatible lane near the ego)"
        )


@dataclass(frozen=True)
class PlutoFeatureConfig:
    """Feature-builder settings (PLUTO's defaults). Radii and lengths in m.

    Attributes:
        max_agents: non-ego agents kept, nearest first by box-centre distance.
        agent_radius: keep only agents within this distance (None: no radius, as PLUTO).
        map_radius: half side of the square a map point must lie strictly inside to be valid.
        points_per_polyline: points per resampled polyline (segments = points - 1).
        max_polygons: keep at most this many polygons, nearest first (None: all).
        static_radius: static objects within this distance of the ego centre (and on the drivable area).
        ref_line_length: length of each reference line ahead of the ego's projection.
        ref_line_spacing: spacing of reference-line points.
        max_ref_points: points per reference line (Q).
        max_ref_lines: keep at most this many reference lines, on-route first (None: all).
        num_modes: longitudinal modes of the model; the label bin width is ``ref_line_length / num_modes``.
        ref_start_distance: lanes whose centerline passes within this distance of the ego (and whose heading is
            compatible) start a reference line; the nearest compatible lane always does. These are "the ego's
            lanes".
        ref_line_mode: how reference lines are built (see :mod:`planners.features.reference_lines`).
            ``"route"`` (default, PLUTO's route manager): the ego's lanes plus the other lanes of their roadblock
            (same-direction left/right neighbours, transitively) within ``ref_neighbour_distance`` start lines, so
            a lane change to an adjacent lane is its own line; the search follows only successors on the route's
            roadblocks (all successors where the route is empty or ends). ``"successors"`` (the former rule):
            only the ego's lanes start lines and every successor is followed.
        ref_neighbour_distance: ``"route"`` mode: a lane of the ego's roadblock starts a line if its
            heading-compatible centerline passes within this distance of the ego. The default (8 m) reaches
            the second lane over on each side with 3.5 m lanes (centerlines 3.5 m and 7 m away).
        ref_max_start_distance: no reference line if the nearest compatible lane is farther than this.
        ref_merge_gap: two lines closer than this everywhere over their common length are merged.
        ref_short_ratio: lines shorter than ``ref_short_ratio * ref_line_length`` are dropped if some are longer.
        max_ref_paths: cap on depth-first-search paths (guards maps with dense branching).
        cost_map_size: pixels per side of the drivable-area SDF (0: no cost map); see
            :mod:`planners.features.cost_map`. PLUTO: 600 (cropped to 500).
        cost_map_resolution: m per pixel of the cost map. PLUTO: 0.2.
        mask_red_light_future: invalidate the ego's GT future from the first step it enters a lane that is RED at
            the current step (PLUTO's feature builder), so a planner is never taught to run a red light that later
            turned green (:func:`planners.features.red_light.red_light_entry`).
    """

    max_agents: int = 48
    agent_radius: float | None = None
    map_radius: float = 120.0
    points_per_polyline: int = 21
    max_polygons: int | None = None
    static_radius: float = 120.0
    ref_line_length: float = 120.0
    ref_line_spacing: float = 1.0
    max_ref_points: int = 120
    max_ref_lines: int | None = None
    num_modes: int = 12
    ref_start_distance: float = 2.0
    ref_line_mode: str = "route"
    ref_neighbour_distance: float = 8.0
    ref_max_start_distance: float = 10.0
    ref_merge_gap: float = 0.5
    ref_short_ratio: float = 0.8
    max_ref_paths: int = 64
    cost_map_size: int = 0
    cost_map_resolution: float = 1.0
    mask_red_light_future: bool = True

    def __post_init__(self) -> None:
        if self.max_agents < 0 or self.points_per_polyline < 3 or self.max_ref_points < 2 or self.num_modes < 1:
            raise ValueError(f"invalid feature config {self}")
        positive = ("map_radius", "static_radius", "ref_line_length", "ref_line_spacing", "ref_merge_gap")
        if any(getattr(self, name) <= 0 for name in positive):
            raise ValueError(f"{positive} must be positive, got {self}")
        if self.ref_max_start_distance < self.ref_start_distance:
            raise ValueError("ref_max_start_distance must be >= ref_start_distance")
        if self.ref_line_mode not in ("route", "successors"):
            raise ValueError(f"ref_line_mode must be 'route' or 'successors', got {self.ref_line_mode!r}")
        if self.ref_neighbour_distance < 0:
            raise ValueError(f"ref_neighbour_distance must be >= 0, got {self.ref_neighbour_distance}")
        if self.cost_map_size < 0 or self.cost_map_size == 1 or self.cost_map_resolution <= 0:
            raise ValueError(f"cost map needs size 0 (off) or >= 2 and resolution > 0, got {self}")

    @property
    def mode_bin_width(self) -> float:
        """Arc length (m) covered by one longitudinal mode."""
        return self.ref_line_length / self.num_modes


@dataclass(frozen=True, eq=False)
class PlutoFeatures:
    """PLUTO-like inputs and targets of one sample. float32 unless said; ego frame.

    Attributes:
        ego_state: ``(7,)`` [x, y, yaw, v, a, steering, yaw_rate] (x, y, yaw are 0); m, rad, m/s, m/s^2, rad, rad/s.
        agent_history: ``(N, H-1, 9)`` [dx, dy, dvx, dvy, cos dpsi, sin dpsi, width, length, pair_valid] between
            consecutive history steps; all 0 where either step is invalid.
        agent_position: ``(N, 2)`` m, box centre at the current step.
        agent_heading: ``(N,)`` rad.
        agent_velocity: ``(N, 2)`` m/s.
        agent_shape: ``(N, 2)`` m, (width, length).
        agent_type: ``(N,)`` int64: 1 vehicle, 2 pedestrian, 3 bicycle.
        agent_valid: ``(N,)`` bool, present at the current step (True for every kept agent).
        agent_target: ``(N, F, 6)`` [x - x_cur, y - y_cur, cos(psi - psi_cur), sin(psi - psi_cur), vx, vy]; 0 where
            invalid.
        agent_target_valid: ``(N, F)`` bool.
        ego_target: ``(F, 6)`` [x, y, cos psi, sin psi, vx, vy] of the ego's GT future; 0 where invalid.
        ego_target_valid: ``(F,)`` bool.
        map_point_position: ``(M, 3, P, 2)`` m, segment starts of centerline / left / right boundary.
        map_point_vector: ``(M, 3, P, 2)`` m, segment vectors.
        map_point_orientation: ``(M, 3, P)`` rad.
        map_polygon_center: ``(M, 3)`` (x, y, heading) of the centerline's middle point.
        map_polygon_position: ``(M, 2)`` m, first centerline point.
        map_polygon_orientation: ``(M,)`` rad, first centerline segment.
        map_polygon_type: ``(M,)`` int64: 0 lane, 1 lane connector, 2 crosswalk.
        map_polygon_on_route: ``(M,)`` bool.
        map_polygon_tl_status: ``(M,)`` int64 GREEN 0, YELLOW 1, RED 2, UNKNOWN 3 at the current step.
        map_polygon_speed_limit: ``(M,)`` m/s (0 where unknown).
        map_polygon_has_speed_limit: ``(M,)`` bool.
        map_valid: ``(M, P)`` bool, the centerline segment start is strictly inside the map square.
        static_position: ``(S, 2)`` m.
        static_heading: ``(S,)`` rad.
        static_shape: ``(S, 2)`` m, (width, length).
        static_type: ``(S,)`` int64 StaticObjectType.
        static_valid: ``(S,)`` bool.
        reference_position: ``(R, Q, 2)`` m, points every ``ref_line_spacing`` from the ego's projection.
        reference_vector: ``(R, Q, 2)`` m, vector to the next point (the last repeats the previous one).
        reference_orientation: ``(R, Q)`` rad.
        reference_valid: ``(R, Q)`` bool.
        reference_future_projection: ``(R, 8, 2)`` (arc length, signed lateral offset) in m of the ego GT future
            at 1..8 s on each line; 0 where that future step is missing or invalid.
        scene_id: source scene id.
        augmented: True when the ego is a surrounding vehicle (not the scene's expert).
        cost_map: ``(C, C)`` float32 drivable-area signed distance (m, positive on the drivable area), pixel
            ``[i, j]`` centred at ``((j - (C-1)/2) res, (i - (C-1)/2) res)``; None when ``cost_map_size`` is 0.
        cost_map_resolution: ``res``, m per pixel (0 without a cost map).
    """

    ego_state: np.ndarray
    agent_history: np.ndarray
    agent_position: np.ndarray
    agent_heading: np.ndarray
    agent_velocity: np.ndarray
    agent_shape: np.ndarray
    agent_type: np.ndarray
    agent_valid: np.ndarray
    agent_target: np.ndarray
    agent_target_valid: np.ndarray
    ego_target: np.ndarray
    ego_target_valid: np.ndarray
    map_point_position: np.ndarray
    map_point_vector: np.ndarray
    map_point_orientation: np.ndarray
    map_polygon_center: np.ndarray
    map_polygon_position: np.ndarray
    map_polygon_orientation: np.ndarray
    map_polygon_type: np.ndarray
    map_polygon_on_route: np.ndarray
    map_polygon_tl_status: np.ndarray
    map_polygon_speed_limit: np.ndarray
    map_polygon_has_speed_limit: np.ndarray
    map_valid: np.ndarray
    static_position: np.ndarray
    static_heading: np.ndarray
    static_shape: np.ndarray
    static_type: np.ndarray
    static_valid: np.ndarray
    reference_position: np.ndarray
    reference_vector: np.ndarray
    reference_orientation: np.ndarray
    reference_valid: np.ndarray
    reference_future_projection: np.ndarray
    scene_id: str = ""
    augmented: bool = False
    cost_map: np.ndarray | None = None
    cost_map_resolution: float = 0.0

    @property
    def num_agents(self) -> int:
        return int(self.agent_position.shape[0])

    @property
    def num_polygons(self) -> int:
        return int(self.map_polygon_type.shape[0])

    @property
    def num_static(self) -> int:
        return int(self.static_position.shape[0])

    @property
    def num_reference_lines(self) -> int:
        return int(self.reference_position.shape[0])


#: Array fields of :class:`PlutoFeatures`, in declaration order.
#: (The optional cost map is stacked separately.)
ARRAY_FIELDS: tuple[str, ...] = tuple(
    f.name for f in fields(PlutoFeatures) if f.name not in ("scene_id", "augmented", "cost_map", "cost_map_resolution")
)

#: Padded groups: the leading axis of every field with this prefix is padded and masked together.
GROUPS: tuple[str, ...] = ("agent", "map", "static", "reference")

#: Which padded group the leading axis of each array field belongs to; None = fixed size (ego fields).
FIELD_GROUP: dict[str, str | None] = {
    name: next((g for g in GROUPS if name.startswith(f"{g}_")), None) for name in ARRAY_FIELDS
}


@dataclass(frozen=True, eq=False)
class ContrastiveFeatures:
    """One contrastive item: the anchor, its behaviour-preserving positive and behaviour-changing negative.

    ``negative`` is a copy of ``anchor`` with ``negative_valid=False`` when no negative generator applied.
    """

    anchor: PlutoFeatures
    positive: PlutoFeatures
    negative: PlutoFeatures
    negative_valid: bool
