"""Map polygons of PLUTO's features: lanes, lane connectors and crosswalks as 3 resampled polylines each.

All functions take the map in the ego frame (origin at the ego, heading 0) and return arrays in it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import shapely

from planners.features.ragged import ragged_bounds, ragged_rows, resample_ragged
from surround_aug.datatypes.enums import PolygonType, TrafficLight
from surround_aug.datatypes.map import MapData


@dataclass(frozen=True, eq=False)
class MapPolygons:
    """``M`` polygons of ``3`` polylines of ``K`` points each (ego frame).

    Attributes:
        points: ``(M, 3, K, 2)`` float64, m: centerline, left boundary, right boundary.
        polygon_type: ``(M,)`` int64 :class:`PolygonType`.
        lane: ``(M,)`` int64 lane index (-1 for crosswalks).
    """

    points: np.ndarray
    polygon_type: np.ndarray
    lane: np.ndarray


def _in_square(lo: np.ndarray, hi: np.ndarray, radius: float) -> np.ndarray:
    """``(N,)`` bool: bounding boxes ``lo``/``hi`` ``(N, 2)`` intersect the open square ``(-r, r)^2``."""
    return (lo < radius).all(-1) & (hi > -radius).all(-1)


def lane_polygons(map_data: MapData, radius: float, num_points: int) -> MapPolygons:
    """Lanes and connectors whose centerline's bounding box meets the ``radius`` square, resampled."""
    cl = map_data.centerlines
    if map_data.num_lanes == 0:
        return MapPolygons(np.zeros((0, 3, num_points, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64))
    lo, hi = ragged_bounds(cl.points, cl.offsets)
    lanes = np.flatnonzero(_in_square(lo, hi, radius))
    layers = (cl, map_data.left_boundaries, map_data.right_boundaries)
    parts, offsets, shift = [], [np.zeros(1, np.int64)], 0
    for layer in layers:  # three layers concatenated into one ragged set -> one resample call
        index, off = ragged_rows(layer.offsets, lanes)
        parts.append(layer.points[index])
        offsets.append(off[1:] + shift)
        shift += off[-1]
    points = resample_ragged(np.concatenate(parts), np.concatenate(offsets), num_points)
    points = points.reshape(3, len(lanes), num_points, 2).transpose(1, 0, 2, 3)
    ptype = np.where(map_data.is_connector[lanes], PolygonType.LANE_CONNECTOR, PolygonType.LANE).astype(np.int64)
    return MapPolygons(points, ptype, lanes.astype(np.int64))


def crosswalk_edges(corners: np.ndarray) -> np.ndarray:
    """Centerline, left and right edges ``(C, 3, 2, 2)`` (start, end) of rectangles with corners ``(C, 4, 2)``.

    The centerline is the midline between the two long edges, running along them; its direction is chosen
    with a non-negative x component (a crosswalk has no driving direction), and "left" is the long edge on
    the left of that direction.
    """
    c0, c1, c2, c3 = (corners[:, i] for i in range(4))
    long01 = np.linalg.norm(c1 - c0, axis=-1) >= np.linalg.norm(c2 - c1, axis=-1)
    a = np.where(long01[:, None, None], np.stack([c0, c1], 1), np.stack([c1, c2], 1))  # (C, 2, 2)
    b = np.where(long01[:, None, None], np.stack([c3, c2], 1), np.stack([c0, c3], 1))
    d = a[:, 1] - a[:, 0]
    flip = (d[:, 0] < 0) | ((d[:, 0] == 0) & (d[:, 1] < 0))
    a = np.where(flip[:, None, None], a[:, ::-1], a)
    b = np.where(flip[:, None, None], b[:, ::-1], b)
    d = a[:, 1] - a[:, 0]
    mid = 0.5 * (a + b)
    side = d[:, 0] * (a[:, 0, 1] - mid[:, 0, 1]) - d[:, 1] * (a[:, 0, 0] - mid[:, 0, 0])
    a_left = (side > 0)[:, None, None]
    return np.stack([mid, np.where(a_left, a, b), np.where(a_left, b, a)], 1)


def crosswalk_rectangles(map_data: MapData, rows: np.ndarray) -> np.ndarray:
    """Minimum rotated rectangles ``(C, 4, 2)`` of crosswalk outlines ``rows`` (shapely, vectorized).

    A degenerate outline (all points on a line) gives a zero-width rectangle along that line.
    """
    cw = map_data.crosswalks
    if len(rows) == 0:
        return np.zeros((0, 4, 2))
    index, off = ragged_rows(cw.offsets, rows)
    closed = np.insert(cw.points[index], off[1:], cw.points[index][off[:-1]], axis=0)  # close every ring
    ring_id = np.repeat(np.arange(len(rows)), np.diff(off) + 1)
    rects = shapely.minimum_rotated_rectangle(shapely.polygons(shapely.linearrings(closed, indices=ring_id)))
    out = np.zeros((len(rows), 4, 2))
    is_poly = shapely.get_type_id(rects) == 3
    if is_poly.any():
        out[is_poly] = shapely.get_coordinates(rects[is_poly]).reshape(-1, 5, 2)[:, :4]
    for i in np.flatnonzero(~is_poly):  # degenerate outlines are rare: one small loop
        xy = shapely.get_coordinates(rects[i])
        out[i] = np.stack([xy[0], xy[-1], xy[-1], xy[0]])
    return out


def crosswalk_polygons(map_data: MapData, radius: float, num_points: int) -> MapPolygons:
    """Crosswalks whose outline's bounding box meets the ``radius`` square, as 3 straight polylines each."""
    cw = map_data.crosswalks
    if len(cw) == 0:
        return MapPolygons(np.zeros((0, 3, num_points, 2)), np.zeros(0, np.int64), np.zeros(0, np.int64))
    lo, hi = ragged_bounds(cw.points, cw.offsets)
    rows = np.flatnonzero(_in_square(lo, hi, radius))
    edges = crosswalk_edges(crosswalk_rectangles(map_data, rows))  # (C, 3, 2, 2)
    t = np.linspace(0.0, 1.0, num_points)[None, None, :, None]
    points = edges[:, :, :1] + (edges[:, :, 1:] - edges[:, :, :1]) * t
    return MapPolygons(points, np.full(len(rows), PolygonType.CROSSWALK, np.int64), np.full(len(rows), -1, np.int64))


@dataclass(frozen=True, eq=False)
class PolygonFeatures:
    """PLUTO map-polygon arrays (float32 unless said); see :class:`~planners.features.types.PlutoFeatures`."""

    point_position: np.ndarray
    point_vector: np.ndarray
    point_orientation: np.ndarray
    polygon_center: np.ndarray
    polygon_position: np.ndarray
    polygon_orientation: np.ndarray
    polygon_type: np.ndarray
    polygon_on_route: np.ndarray
    polygon_tl_status: np.ndarray
    polygon_speed_limit: np.ndarray
    polygon_has_speed_limit: np.ndarray
    valid: np.ndarray


def on_drivable_area(map_data: MapData, lanes: MapPolygons, points: np.ndarray) -> np.ndarray:
    """Whether points ``(..., 2)`` (m) lie inside a lane polygon of ``lanes`` (resampled boundaries) or one of the
    map's extra drivable areas. Vectorized: one shapely ``contains_xy`` over (polygon, point) pairs."""
    flat = np.asarray(points, float).reshape(-1, 2)
    outline = np.concatenate([lanes.points[:, 1], lanes.points[:, 2, ::-1]], 1)  # (M, 2K, 2)
    polys = list(shapely.polygons(outline)) if len(outline) else []
    polys += [shapely.Polygon(p) for p in map_data.drivable_areas if len(p) >= 3]
    if not polys:
        return np.zeros(np.shape(points)[:-1], bool)
    inside = shapely.contains_xy(np.asarray(polys)[:, None], flat[None, :, 0], flat[None, :, 1]).any(0)
    return inside.reshape(np.shape(points)[:-1])


def polygon_features(
    map_data: MapData,
    lanes: MapPolygons,
    crosswalks: MapPolygons,
    route_lanes: np.ndarray,
    traffic_lights: np.ndarray,
    radius: float,
    max_polygons: int | None = None,
) -> PolygonFeatures:
    """Map polygons (lanes, connectors, crosswalks) near the ego, as PLUTO encodes them.

    Args:
        map_data: the map in the ego frame.
        lanes, crosswalks: from :func:`lane_polygons` / :func:`crosswalk_polygons` (same ``radius``).
        route_lanes: ``(R,)`` int64 lane indices of the route.
        traffic_lights: ``(L,)`` int TrafficLight of every lane at the current step.
        radius: m; a point is valid when its centerline segment start is strictly inside ``(-r, r)^2``.
        max_polygons: keep the nearest ones (by their nearest valid point) when set.
    """
    cross = crosswalks
    num_points = lanes.points.shape[2]
    pts = np.concatenate([lanes.points, cross.points])  # (M, 3, K, 2)
    ptype = np.concatenate([lanes.polygon_type, cross.polygon_type])
    lane = np.concatenate([lanes.lane, cross.lane])
    start = pts[:, :, :-1]
    valid = (np.abs(start[:, 0]) < radius).all(-1)  # (M, P)
    keep = valid.any(-1)
    if max_polygons is not None and keep.sum() > max_polygons:
        dist = np.where(valid, np.linalg.norm(start[:, 0], axis=-1), np.inf).min(-1)
        nearest = np.argsort(dist, kind="stable")[:max_polygons]
        keep = np.zeros_like(keep)
        keep[nearest] = True
    pts, ptype, lane, valid = pts[keep], ptype[keep], lane[keep], valid[keep]
    start = pts[:, :, :-1]
    vector = np.diff(pts, axis=2)
    orientation = np.arctan2(vector[..., 1], vector[..., 0])
    mid = (num_points - 1) // 2
    is_lane = lane >= 0
    lane_idx = np.where(is_lane, lane, 0)
    limit = map_data.speed_limit[lane_idx] if len(lane) else np.zeros(0)
    has_limit = is_lane & np.isfinite(limit)
    tl = np.where(is_lane, traffic_lights[lane_idx] if len(lane) else 0, TrafficLight.UNKNOWN)
    f32 = np.float32
    return PolygonFeatures(
        point_position=start.astype(f32),
        point_vector=vector.astype(f32),
        point_orientation=orientation.astype(f32),
        polygon_center=np.concatenate([start[:, 0, mid], orientation[:, 0, mid, None]], -1).astype(f32),
        polygon_position=start[:, 0, 0].astype(f32),
        polygon_orientation=orientation[:, 0, 0].astype(f32),
        polygon_type=ptype.astype(np.int64),
        polygon_on_route=is_lane & np.isin(lane, route_lanes),
        polygon_tl_status=tl.astype(np.int64),
        polygon_speed_limit=np.where(has_limit, limit, 0.0).astype(f32),
        polygon_has_speed_limit=has_limit,
        valid=valid,
    )
