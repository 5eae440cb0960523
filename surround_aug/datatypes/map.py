"""The map: lanes with their graph, crosswalks, stop lines, static objects, drivable area.

Polylines of different lengths are stored ragged (:class:`Polylines`: one
``(P, 2)`` point array plus offsets), so that a rigid transform of the whole map
is one vectorized operation over all its points.
"""

from __future__ import annotations

import hashlib
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from functools import cached_property

import numpy as np
import shapely

from surround_aug.errors import SceneValidationError
from surround_aug.geometry.components import min_label_components
from surround_aug.geometry.polylines import ragged_arc_length


@dataclass(frozen=True, eq=False)
class Polylines:
    """``N`` polylines of varying length.

    Attributes:
        points: ``(P, 2)`` float64, m, all polylines' points back to back.
        offsets: ``(N + 1,)`` int64; polyline ``i`` is ``points[offsets[i]:offsets[i + 1]]``.
    """

    points: np.ndarray
    offsets: np.ndarray

    @classmethod
    def from_list(cls, polylines: Sequence[np.ndarray]) -> Polylines:
        counts = [len(p) for p in polylines]
        offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
        points = (
            np.concatenate([np.asarray(p, float).reshape(-1, 2) for p in polylines]) if polylines else np.zeros((0, 2))
        )
        return cls(points=points, offsets=offsets)

    @classmethod
    def empty(cls) -> Polylines:
        return cls(points=np.zeros((0, 2)), offsets=np.zeros(1, np.int64))

    def __len__(self) -> int:
        return len(self.offsets) - 1

    def __getitem__(self, i: int) -> np.ndarray:
        return self.points[self.offsets[i] : self.offsets[i + 1]]

    def __iter__(self):
        for i in range(len(self)):
            yield self[i]

    @property
    def counts(self) -> np.ndarray:
        """``(N,)`` number of points of each polyline."""
        return np.diff(self.offsets)

    def with_points(self, points: np.ndarray) -> Polylines:
        return Polylines(points=points, offsets=self.offsets)

    def validate(self, scene_id: str, name: str, file: str | None = None) -> None:
        if self.points.ndim != 2 or self.points.shape[1] != 2:
            raise SceneValidationError(scene_id, name, f"points must be (P, 2), got {self.points.shape}", file)
        if self.offsets[0] != 0 or self.offsets[-1] != len(self.points) or (np.diff(self.offsets) < 0).any():
            raise SceneValidationError(scene_id, name, "offsets do not partition the points", file)
        short = np.flatnonzero(self.counts < 2)
        if len(short):
            raise SceneValidationError(
                scene_id, name, f"polyline {short[0]} has {self.counts[short[0]]} point(s); at least 2 are needed", file
            )
        if not np.isfinite(self.points).all():
            raise SceneValidationError(scene_id, name, "non-finite point coordinates", file)


@dataclass(frozen=True, eq=False)
class StaticObjects:
    """``O`` static obstacles (cones, barriers, generic objects).

    Attributes:
        position: ``(O, 2)`` float64, m, box centre.
        heading: ``(O,)`` float64, rad.
        size: ``(O, 2)`` float64, m, (length, width).
        object_type: ``(O,)`` int8, :class:`~surround_aug.datatypes.enums.StaticObjectType`.
    """

    position: np.ndarray
    heading: np.ndarray
    size: np.ndarray
    object_type: np.ndarray

    @classmethod
    def empty(cls) -> StaticObjects:
        return cls(np.zeros((0, 2)), np.zeros(0), np.zeros((0, 2)), np.zeros(0, np.int8))

    def __len__(self) -> int:
        return len(self.position)


#: Drivable-area unions by map content: maps read again from disk (or shared by many
#: scenes, as procedural layouts and nuPlan cities are) reuse the union, which is the
#: costly part of the drivable test. A memo of pure results, bounded; no randomness.
_DRIVABLE_CACHE: dict[bytes, object] = {}
_DRIVABLE_CACHE_SIZE = 64


def _geometry_key(map_data: MapData) -> bytes:
    h = hashlib.blake2b(digest_size=16)
    for pl in (map_data.left_boundaries, map_data.right_boundaries, map_data.drivable_areas):
        h.update(np.ascontiguousarray(pl.points, np.float64).tobytes())
        h.update(np.ascontiguousarray(pl.offsets, np.int64).tobytes())
    return h.digest()


def _empty_edges() -> np.ndarray:
    return np.zeros((0, 2), np.int64)


@dataclass(frozen=True, eq=False)
class MapData:
    """A vector map in one frame.

    Attributes:
        lane_ids: ``(L,)`` str, the source's lane ids.
        centerlines, left_boundaries, right_boundaries: :class:`Polylines` of ``L`` lanes, m,
            ordered in the driving direction.
        successors: ``(E, 2)`` int64 lane-index pairs ``(from, to)``.
        left_neighbors, right_neighbors: ``(E, 2)`` int64 pairs ``(lane, neighbour)``,
            same-direction neighbours only.
        is_connector: ``(L,)`` bool, lane connector (inside an intersection).
        speed_limit: ``(L,)`` float64, m/s; NaN where unknown.
        crosswalks: :class:`Polylines`, closed outlines (first point not repeated), m.
        stop_lines: ``(S, 2, 2)`` float64, m, segments.
        stop_line_lane: ``(S,)`` int64, lane index each stop line belongs to, -1 if none.
        drivable_areas: :class:`Polylines`, extra drivable outlines beyond the lanes
            (intersections, car parks), m.
        static_objects: :class:`StaticObjects`.
    """

    lane_ids: np.ndarray
    centerlines: Polylines
    left_boundaries: Polylines
    right_boundaries: Polylines
    successors: np.ndarray = field(default_factory=_empty_edges)
    left_neighbors: np.ndarray = field(default_factory=_empty_edges)
    right_neighbors: np.ndarray = field(default_factory=_empty_edges)
    is_connector: np.ndarray | None = None
    speed_limit: np.ndarray | None = None
    crosswalks: Polylines = field(default_factory=Polylines.empty)
    stop_lines: np.ndarray = field(default_factory=lambda: np.zeros((0, 2, 2)))
    stop_line_lane: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    drivable_areas: Polylines = field(default_factory=Polylines.empty)
    static_objects: StaticObjects = field(default_factory=StaticObjects.empty)

    def __post_init__(self) -> None:
        n = len(self.lane_ids)
        if self.is_connector is None:
            object.__setattr__(self, "is_connector", np.zeros(n, bool))
        if self.speed_limit is None:
            object.__setattr__(self, "speed_limit", np.full(n, np.nan))

    @property
    def num_lanes(self) -> int:
        return len(self.lane_ids)

    @property
    def predecessors(self) -> np.ndarray:
        """``(E, 2)`` pairs ``(lane, predecessor)``, derived from :attr:`successors`."""
        return self.successors[:, ::-1]

    def successors_of(self, lane: int) -> np.ndarray:
        return self.successors[self.successors[:, 0] == lane, 1]

    def predecessors_of(self, lane: int) -> np.ndarray:
        return self.successors[self.successors[:, 1] == lane, 0]

    @cached_property
    def lane_index(self) -> dict[str, int]:
        """Lane id -> lane index."""
        return {str(k): i for i, k in enumerate(self.lane_ids.tolist())}

    def replace(self, **changes) -> MapData:
        return replace(self, **changes)

    @cached_property
    def roadblocks(self) -> np.ndarray:
        """``(L,)`` int64 roadblock of each lane: lanes joined by same-direction left/right neighbour edges
        (transitively) form one, labelled by its smallest lane index. nuPlan's roadblocks are the same groups."""
        edges = np.concatenate([self.left_neighbors, self.right_neighbors]).reshape(-1, 2)
        return min_label_components(self.num_lanes, edges)

    @cached_property
    def centerline_arc(self) -> np.ndarray:
        """``(P,)`` float64 arc length (m) of every centerline point from the start of its lane (a rigid transform
        keeps it, so reframed copies share it)."""
        return ragged_arc_length(self.centerlines.points, self.centerlines.offsets)

    @property
    def lane_lengths(self) -> np.ndarray:
        """``(L,)`` float64 centerline length (m) of every lane."""
        if self.num_lanes == 0:
            return np.zeros(0)
        return self.centerline_arc[self.centerlines.offsets[1:] - 1]

    def lane_polygon(self, lane: int) -> np.ndarray:
        """Outline ``(K, 2)`` of a lane: left boundary then reversed right boundary."""
        return np.concatenate([self.left_boundaries[lane], self.right_boundaries[lane][::-1]])

    @cached_property
    def _drivable_geometry(self):
        key = _geometry_key(self)
        union = _DRIVABLE_CACHE.get(key)
        if union is None:
            polys = [shapely.Polygon(self.lane_polygon(i)) for i in range(self.num_lanes)]
            polys += [shapely.Polygon(p) for p in self.drivable_areas if len(p) >= 3]
            polys = [shapely.make_valid(p) if not p.is_valid else p for p in polys]
            union = shapely.union_all(polys) if polys else shapely.Polygon()
            shapely.prepare(union)
            if len(_DRIVABLE_CACHE) >= _DRIVABLE_CACHE_SIZE:
                _DRIVABLE_CACHE.pop(next(iter(_DRIVABLE_CACHE)))
            _DRIVABLE_CACHE[key] = union
        return union

    def drivable_mask(self, points: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
        """Whether points ``(..., 2)`` (m) lie on the drivable area (lanes ∪ drivable areas).

        ``tolerance`` (m) also accepts points within that distance of it. Vectorized
        with shapely 2's ``contains_xy`` / ``dwithin`` on a cached, prepared union.
        """
        pts = np.asarray(points, float)
        flat = pts.reshape(-1, 2)
        geom = self._drivable_geometry
        inside = shapely.contains_xy(geom, flat[:, 0], flat[:, 1])
        if tolerance > 0.0 and not inside.all():
            out = ~inside
            near = shapely.dwithin(geom, shapely.points(flat[out]), tolerance)
            inside[out] = near
        return inside.reshape(pts.shape[:-1])

    def validate(self, scene_id: str, file: str | None = None) -> None:
        n = self.num_lanes
        for name in ("centerlines", "left_boundaries", "right_boundaries"):
            pl = getattr(self, name)
            if len(pl) != n:
                raise SceneValidationError(scene_id, f"map.{name}", f"{len(pl)} polylines for {n} lanes", file)
            pl.validate(scene_id, f"map.{name}", file)
        self.crosswalks.validate(scene_id, "map.crosswalks", file)
        self.drivable_areas.validate(scene_id, "map.drivable_areas", file)
        for name in ("successors", "left_neighbors", "right_neighbors"):
            edges = getattr(self, name)
            if edges.ndim != 2 or edges.shape[1] != 2:
                raise SceneValidationError(scene_id, f"map.{name}", f"expected (E, 2), got {edges.shape}", file)
            bad = (edges < 0) | (edges >= n)
            if bad.any():
                row = int(np.argwhere(bad.any(1))[0, 0])
                raise SceneValidationError(
                    scene_id,
                    f"map.{name}",
                    f"edge {tuple(edges[row].tolist())} refers to a lane that does not exist (L={n})",
                    file,
                )
        for name, shape in (("is_connector", (n,)), ("speed_limit", (n,))):
            if getattr(self, name).shape != shape:
                raise SceneValidationError(
                    scene_id, f"map.{name}", f"expected {shape}, got {getattr(self, name).shape}", file
                )
        if self.stop_lines.shape[1:] != (2, 2) or len(self.stop_line_lane) != len(self.stop_lines):
            raise SceneValidationError(scene_id, "map.stop_lines", "expected (S, 2, 2) with one lane per line", file)
        if ((self.stop_line_lane < -1) | (self.stop_line_lane >= n)).any():
            raise SceneValidationError(scene_id, "map.stop_line_lane", "refers to a lane that does not exist", file)
        lim = self.speed_limit[np.isfinite(self.speed_limit)]
        if (lim <= 0).any() or (lim > 70).any():
            raise SceneValidationError(scene_id, "map.speed_limit", "speed limits must be in m/s within (0, 70]", file)
