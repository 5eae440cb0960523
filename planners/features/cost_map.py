"""Drivable-area signed distance field in the ego frame (PLUTO's cost map, spec §1.7), for the collision loss.

Grid: ``size x size`` pixels of ``resolution`` m centred on the ego frame's origin (the ego's box centre), axes
along the ego frame: pixel ``[i, j]`` has its centre at ``x_j = (j - (size - 1) / 2) * resolution``,
``y_i = (i - (size - 1) / 2) * resolution`` (row = y, column = x, the layout ``torch.nn.functional.grid_sample``
reads with ``align_corners=True``). Drivable = the lane polygons ∪ the map's extra drivable areas; a pixel is
drivable when its centre is (``shapely.contains_xy``).

SDF (m) = EDT(inside) - EDT(outside) with scipy's Euclidean distance transform, each shifted by half a pixel
towards the boundary (so the zero level lies on the boundary between a drivable and a non-drivable pixel and the
field has slope 1 across it): ``(EDT_in - 1/2) * resolution`` on drivable pixels, ``-(EDT_out - 1/2) *
resolution`` elsewhere. Positive = drivable.
"""

from __future__ import annotations

import numpy as np
import shapely
from scipy.ndimage import distance_transform_edt

from planners.features.ragged import ragged_bounds, ragged_rows
from surround_aug.datatypes.map import MapData

_F32 = np.float32


def pixel_centres(size: int, resolution: float) -> np.ndarray:
    """``(size,)`` pixel-centre coordinates (m) along one axis, symmetric about 0."""
    return (np.arange(size) - (size - 1) / 2.0) * resolution


def ring_polygons(points: np.ndarray, ring_offsets: np.ndarray) -> np.ndarray:
    """Polygons (shapely array) from ragged outlines ``points (P, 2)`` / ``ring_offsets (K + 1,)``; invalid ones
    (self-intersecting outlines on tight curves) are repaired with ``make_valid``."""
    counts = np.diff(ring_offsets)
    ring_id = np.repeat(np.arange(len(counts)), counts)
    polygons = shapely.polygons(shapely.linearrings(points, indices=ring_id))
    bad = ~shapely.is_valid(polygons)
    if bad.any():
        polygons[bad] = shapely.make_valid(polygons[bad])
    return polygons


def lane_outlines(map_data: MapData, lanes: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Outlines of ``lanes`` (left boundary, then the right boundary reversed) as ragged ``(P, 2)`` points and
    ``(K + 1,)`` offsets, in one vectorized gather."""
    left, right = map_data.left_boundaries, map_data.right_boundaries
    li, lo = ragged_rows(left.offsets, lanes)
    ri, ro = ragged_rows(right.offsets, lanes)
    r_counts = np.diff(ro)
    # reverse each right boundary: position p of a run [s, e) reads s + e - 1 - p
    r_start = np.repeat(ro[:-1], r_counts)
    r_end = np.repeat(ro[1:], r_counts)
    ri = ri[r_start + r_end - 1 - np.arange(len(ri))]
    l_lane = np.repeat(np.arange(len(lanes)), np.diff(lo))
    r_lane = np.repeat(np.arange(len(lanes)), r_counts)
    lane_of = np.concatenate([l_lane, r_lane])
    order = np.argsort(lane_of, kind="stable")  # per lane: its left points, then its reversed right points
    points = np.concatenate([left.points[li], right.points[ri]])[order]
    offsets = np.concatenate([[0], np.cumsum(np.diff(lo) + r_counts)]).astype(np.int64)
    return points, offsets


def _near(points: np.ndarray, offsets: np.ndarray, half: float) -> np.ndarray:
    """Indices of the ragged polylines whose bounding box meets the square ``[-half, half]^2``."""
    if len(offsets) < 2:
        return np.zeros(0, np.int64)
    lo, hi = ragged_bounds(points, offsets)
    return np.flatnonzero((lo <= half).all(-1) & (hi >= -half).all(-1))


def drivable_geometry(map_data: MapData, half: float):
    """Prepared union (shapely) of the lane polygons and drivable areas that meet ``[-half, half]^2``, or None."""
    parts = []
    if map_data.num_lanes:
        left, right = map_data.left_boundaries, map_data.right_boundaries
        lanes = np.union1d(_near(left.points, left.offsets, half), _near(right.points, right.offsets, half))
        if len(lanes):
            parts.append(ring_polygons(*lane_outlines(map_data, lanes)))
    areas = map_data.drivable_areas
    if len(areas):
        keep = _near(areas.points, areas.offsets, half)
        keep = keep[np.diff(areas.offsets)[keep] >= 3]
        if len(keep):
            index, offsets = ragged_rows(areas.offsets, keep)
            parts.append(ring_polygons(areas.points[index], offsets))
    if not parts:
        return None
    union = shapely.union_all(np.concatenate(parts))
    shapely.prepare(union)
    return union


def drivable_sdf(map_data: MapData, size: int, resolution: float) -> np.ndarray:
    """``(size, size)`` float32 signed distance (m) to the drivable-area boundary, positive on the drivable area,
    in the frame of ``map_data`` (the ego frame for a featurized sample); layout in the module docstring."""
    if size < 2 or resolution <= 0:
        raise ValueError(f"cost map needs size >= 2 and resolution > 0, got {size}, {resolution}")
    axis = pixel_centres(size, resolution)
    geometry = drivable_geometry(map_data, float(axis[-1]) + resolution)
    far = np.float32(size * resolution)  # beyond any distance measurable on the grid
    if geometry is None:
        return np.full((size, size), -far, _F32)
    xs, ys = np.meshgrid(axis, axis)  # (size, size): [i, j] -> (x_j, y_i)
    inside = shapely.contains_xy(geometry, xs, ys)
    if inside.all():
        return np.full((size, size), far, _F32)
    if not inside.any():
        return np.full((size, size), -far, _F32)
    sdf = np.where(inside, distance_transform_edt(inside) - 0.5, 0.5 - distance_transform_edt(~inside))
    return (sdf * resolution).astype(_F32)


def resample_sdf(sdf: np.ndarray, resolution: float, pose: np.ndarray) -> np.ndarray:
    """The cost map ``sdf (C, C)`` of one frame seen from a frame whose pose in it is ``pose (3,)`` (x m, y m,
    yaw rad): pixel centre ``q`` of the new grid samples the old one at ``R(yaw) q + (x, y)``, bilinearly, edge
    pixels repeated beyond the old grid. PLUTO shifts and rotates the anchor's cost map the same way for a CIL
    positive instead of rasterising the map again (its fill value -200 only ever lands in the border it crops)."""
    from scipy.ndimage import map_coordinates

    size = sdf.shape[-1]
    axis = pixel_centres(size, resolution)
    xs, ys = np.meshgrid(axis, axis)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    x = c * xs - s * ys + pose[0]
    y = s * xs + c * ys + pose[1]
    centre = (size - 1) / 2.0
    rows, cols = y / resolution + centre, x / resolution + centre
    return map_coordinates(sdf, [rows, cols], order=1, mode="nearest").astype(_F32)
