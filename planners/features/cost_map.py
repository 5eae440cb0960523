"""Drivable-area signed distance field in the ego frame (PLUTO's cost map, spec §1.7), for the collision loss.

Grid: ``size x size`` pixels of ``resolution`` m centred on the ego frame's origin (the ego's box centre), axes
along the ego frame: pixel ``[i, j]`` has its centre at ``x_j = (j - (size - 1) / 2) * resolution``,
``y_i = (i - (size - 1) / 2) * resolution`` (row = y, column = x, the layout ``torch.nn.functional.grid_sample``
reads with ``align_corners=True``). Drivable = the lane polygons ∪ the map's extra drivable areas; a pixel is
drivable when its centre lies inside one of their outlines by the even-odd rule (a self-intersecting outline on a
tight curve counts as ``shapely.make_valid`` repairs it), by a vectorized scanline fill (:func:`ring_interiors`;
tests: equal to ``shapely.contains_xy`` on the union of the repaired polygons at every pixel centre off their
boundaries, for random rings with distinct vertices and on real samples).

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


def drivable_outlines(map_data: MapData, half: float) -> tuple[np.ndarray, np.ndarray]:
    """The outlines of the lane polygons and drivable areas that meet ``[-half, half]^2`` (m, the map's frame) as
    ragged rings: ``(P, 2)`` points and ``(K + 1,)`` offsets (K = 0: none)."""
    points, offsets = [np.zeros((0, 2))], [np.zeros(1, np.int64)]
    if map_data.num_lanes:
        left, right = map_data.left_boundaries, map_data.right_boundaries
        lanes = np.union1d(_near(left.points, left.offsets, half), _near(right.points, right.offsets, half))
        if len(lanes):
            lane_points, lane_offsets = lane_outlines(map_data, lanes)
            points.append(lane_points)
            offsets.append(lane_offsets[1:])
    areas = map_data.drivable_areas
    if len(areas):
        keep = _near(areas.points, areas.offsets, half)
        keep = keep[np.diff(areas.offsets)[keep] >= 3]
        if len(keep):
            index, area_offsets = ragged_rows(areas.offsets, keep)
            points.append(areas.points[index])
            offsets.append(area_offsets[1:] + sum(len(p) for p in points[:-1]))
    return np.concatenate(points), np.concatenate(offsets)


def ring_interiors(points: np.ndarray, offsets: np.ndarray, axis: np.ndarray) -> np.ndarray:
    """``(S, S)`` bool: pixel centre ``(axis[j], axis[i])`` lies inside the even-odd interior of one of the ragged
    rings ``points (P, 2)`` / ``offsets (K + 1,)`` (each closed from its last point to its first; m). ``axis``
    ``(S,)``: evenly spaced pixel-centre coordinates, the same along x and y.

    A scanline fill, vectorized over every (edge, pixel row) crossing: an edge crosses the rows whose centre ``y``
    lies in ``[min(y1, y2), max(y1, y2))`` (half-open, so a vertex on a row counts once); per (ring, row) the sorted
    crossings pair up into spans ``[x_2k, x_2k+1)`` of inside pixels (a closed ring crosses every row an even
    number of times), and the spans of all rings are summed as +1 / -1 marks whose running sum along the row is
    positive inside their union."""
    size = len(axis)
    if len(offsets) < 2 or size == 0:
        return np.zeros((size, size), bool)
    origin, spacing = float(axis[0]), float(axis[1] - axis[0]) if size > 1 else 1.0
    counts = np.diff(offsets)
    following = np.arange(1, len(points) + 1)
    following[offsets[1:] - 1] = offsets[:-1]  # each ring's last point joins its first
    ring = np.repeat(np.arange(len(counts)), counts)
    start, end = points, points[following]
    low, high = np.minimum(start[:, 1], end[:, 1]), np.maximum(start[:, 1], end[:, 1])
    first_row = np.clip(np.ceil((low - origin) / spacing), 0, size).astype(np.int64)
    row_count = np.clip(np.ceil((high - origin) / spacing), 0, size).astype(np.int64) - first_row
    edge = np.flatnonzero(row_count > 0)  # horizontal edges and edges off the grid cross no row
    if len(edge) == 0:
        return np.zeros((size, size), bool)
    row_count = row_count[edge]
    run_start = np.cumsum(row_count) - row_count
    crossing_edge = np.repeat(edge, row_count)
    row = np.repeat(first_row[edge] - run_start, row_count) + np.arange(int(row_count.sum()))
    a, b = start[crossing_edge], end[crossing_edge]
    x = a[:, 0] + (origin + row * spacing - a[:, 1]) / (b[:, 1] - a[:, 1]) * (b[:, 0] - a[:, 0])
    order = np.lexsort((x, row, ring[crossing_edge]))
    column = np.clip(np.ceil((x[order] - origin) / spacing), 0, size).astype(np.int64)  # first centre >= x
    mark = row[order] * (size + 1) + column
    cells = size * (size + 1)
    cover = np.bincount(mark[0::2], minlength=cells) - np.bincount(mark[1::2], minlength=cells)
    return cover.reshape(size, size + 1)[:, :size].cumsum(-1) > 0


def drivable_sdf(map_data: MapData, size: int, resolution: float) -> np.ndarray:
    """``(size, size)`` float32 signed distance (m) to the drivable-area boundary, positive on the drivable area,
    in the frame of ``map_data`` (the ego frame for a featurized sample); layout in the module docstring."""
    if size < 2 or resolution <= 0:
        raise ValueError(f"cost map needs size >= 2 and resolution > 0, got {size}, {resolution}")
    axis = pixel_centres(size, resolution)
    inside = ring_interiors(*drivable_outlines(map_data, float(axis[-1]) + resolution), axis)  # [i, j]: (x_j, y_i)
    far = np.float32(size * resolution)  # beyond any distance measurable on the grid
    if inside.all():
        return np.full((size, size), far, _F32)
    if not inside.any():
        return np.full((size, size), -far, _F32)
    sdf = np.where(inside, distance_transform_edt(inside) - 0.5, 0.5 - distance_transform_edt(~inside))
    return (sdf * resolution).astype(_F32)


def resample_sdf(sdf: np.ndarray, resolution: float, pose: np.ndarray) -> np.ndarray:
    """The cost map ``sdf (C, C)`` of one frame seen from a frame whose pose in it is ``pose (3,)`` (x m, y m,
    yaw rad): pixel centre ``q`` of the new grid samples the old one at ``R(yaw) q + (x, y)``, bilinearly, edge
    pixels repeated beyond the old grid (``scipy.ndimage.map_coordinates(order=1, mode="nearest")``, here in numpy
    on the 4 neighbours: tests). PLUTO shifts and rotates the anchor's cost map the same way for a CIL positive
    instead of rasterising the map again (its fill value -200 only ever lands in the border it crops)."""
    size = sdf.shape[-1]
    axis = pixel_centres(size, resolution)
    c, s = np.cos(pose[2]), np.sin(pose[2])
    centre = (size - 1) / 2.0
    # pixel coordinates (row, column) in the old grid of every new pixel centre, clamped to the grid (edge repeat)
    rows = np.clip((s * axis[None, :] + c * axis[:, None] + pose[1]) / resolution + centre, 0.0, size - 1.0)
    cols = np.clip((c * axis[None, :] - s * axis[:, None] + pose[0]) / resolution + centre, 0.0, size - 1.0)
    r0 = np.minimum(rows.astype(np.int64), size - 2)
    c0 = np.minimum(cols.astype(np.int64), size - 2)
    wr, wc = rows - r0, cols - c0
    field = sdf.astype(np.float64, copy=False)
    top = field[r0, c0] * (1.0 - wc) + field[r0, c0 + 1] * wc
    bottom = field[r0 + 1, c0] * (1.0 - wc) + field[r0 + 1, c0 + 1] * wc
    return (top * (1.0 - wr) + bottom * wr).astype(_F32)
