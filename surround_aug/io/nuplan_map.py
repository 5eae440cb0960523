"""nuPlan GeoPackage map (``map.gpkg``) -> :class:`~surround_aug.datatypes.MapData`, without the devkit.

A GeoPackage is SQLite whose geometry cells are a GPKG header followed by WKB
(OGC GeoPackage 1.2, §2.1.3); this reader uses :mod:`sqlite3` and
``shapely.from_wkb`` only. Layers and columns follow nuplan-devkit ``e924167``
(maps v1.0, read by ``NuPlanMap``; see ``NUPLAN_SCHEMA.md`` §2):

- lanes = ``lanes_polygons`` + ``lane_connectors`` (``is_connector``); centerline = the
  ``baseline_paths`` row of the lane (``lane_fid``) or connector (``lane_connector_fid``);
  left/right boundaries = ``boundaries`` rows named by ``left_boundary_fid``/``right_boundary_fid``
  (connectors: from ``gen_lane_connectors_scaled_width_polygons``), each oriented along the centerline.
- graph: connector ``exit_lane_fid`` -> connector -> ``entry_lane_fid``; neighbours: same
  ``lane_group_fid``, ``lane_index`` - 1 on the left, + 1 on the right.
- ``speed_limit_mps`` (NULL -> NaN), ``crosswalks`` (outlines), ``stop_polygons`` (stop lines: the
  long axis of the polygon's minimum rotated rectangle, on the lane whose centerline crosses it),
  drivable areas = ``road_segments`` ∪ ``intersections`` ∪ ``generic_drivable_areas`` ∪ ``carpark_areas``.
- lane ids are ``"<roadblock fid>:<lane fid>"`` (roadblock = ``lane_group_fid`` or
  ``lane_group_connector_fid``), so the route (roadblock ids) and PLUTO's ``polygon_road_block_id``
  are recoverable; :attr:`NuPlanMap.lane_fid` / :attr:`NuPlanMap.roadblock_fid` hold them as ints.
- coordinates: layers stored in EPSG:4326 are projected to the UTM zone named by the ``meta``
  table's ``projectedCoordSystem`` (as the devkit's ``to_crs``) with :func:`utm_forward` (Krüger
  series, sub-mm within a zone); layers already in that UTM EPSG code are read as they are.

Missing tables or columns raise :class:`~surround_aug.errors.DataFormatError` naming the file, the
table and the column. Lanes without a baseline path or a boundary are skipped, counted in
:attr:`NuPlanMap.skipped_lanes` and logged.
"""

from __future__ import annotations

import functools
import logging
import re
import sqlite3
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely

from surround_aug.datatypes import MapData, Polylines
from surround_aug.errors import DataFormatError

log = logging.getLogger(__name__)

#: WGS84 ellipsoid.
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
#: UTM scale factor on the central meridian, false easting, false northing (south).
UTM_K0 = 0.9996
UTM_E0 = 500000.0
UTM_N0_SOUTH = 10000000.0

#: Layers that must exist, with the columns read from them.
REQUIRED_LAYERS: dict[str, tuple[str, ...]] = {
    "lanes_polygons": ("lane_group_fid", "lane_index", "left_boundary_fid", "right_boundary_fid", "speed_limit_mps"),
    "lane_connectors": ("exit_lane_fid", "entry_lane_fid", "lane_group_connector_fid", "speed_limit_mps"),
    "gen_lane_connectors_scaled_width_polygons": ("lane_connector_fid", "left_boundary_fid", "right_boundary_fid"),
    "baseline_paths": ("lane_fid", "lane_connector_fid"),
    "boundaries": (),
}
#: Optional polygon layers: crosswalks, stop polygons, drivable areas.
CROSSWALK_LAYER = "crosswalks"
STOP_LAYER = "stop_polygons"
DRIVABLE_LAYERS = ("road_segments", "intersections", "generic_drivable_areas", "carpark_areas")

_GPKG_ENVELOPE_BYTES = {0: 0, 1: 32, 2: 48, 3: 48, 4: 64}


# ---- projection -------------------------------------------------------------------------------------------------


def utm_forward(
    lon_deg: np.ndarray, lat_deg: np.ndarray, zone: int, north: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """WGS84 lon/lat (deg) -> UTM easting, northing (m) in ``zone`` (Krüger's series to n^3, Karney 2011 §4)."""
    lon = np.radians(np.asarray(lon_deg, float))
    lat = np.radians(np.asarray(lat_deg, float))
    n = WGS84_F / (2.0 - WGS84_F)
    big_a = WGS84_A / (1.0 + n) * (1.0 + n**2 / 4.0 + n**4 / 64.0)
    alpha = (n / 2.0 - 2.0 * n**2 / 3.0 + 5.0 * n**3 / 16.0, 13.0 * n**2 / 48.0 - 3.0 * n**3 / 5.0, 61.0 * n**3 / 240.0)
    c = 2.0 * np.sqrt(n) / (1.0 + n)
    s = np.sin(lat)
    t = np.sinh(np.arctanh(s) - c * np.arctanh(c * s))
    dlon = lon - np.radians(zone * 6.0 - 183.0)
    xi = np.arctan2(t, np.cos(dlon))
    eta = np.arctanh(np.sin(dlon) / np.sqrt(1.0 + t**2))
    e_sum, n_sum = eta.copy(), xi.copy()
    for j, a in enumerate(alpha, start=1):
        e_sum += a * np.cos(2 * j * xi) * np.sinh(2 * j * eta)
        n_sum += a * np.sin(2 * j * xi) * np.cosh(2 * j * eta)
    easting = UTM_E0 + UTM_K0 * big_a * e_sum
    northing = UTM_K0 * big_a * n_sum + (0.0 if north else UTM_N0_SOUTH)
    return easting, northing


def parse_utm_crs(text: str, file: str) -> tuple[int, int, bool]:
    """``(epsg, zone, north)`` of a UTM CRS: ``EPSG:326NN`` / ``327NN`` or a proj string ``+proj=utm +zone=NN``."""
    s = str(text).strip().lower()
    m = re.search(r"(?:epsg:)?\b(32[67])(\d{2})\b", s)
    if m:
        zone = int(m.group(2))
        return int(m.group(1) + m.group(2)), zone, m.group(1) == "326"
    m = re.search(r"\+zone=(\d+)", s)
    if "+proj=utm" in s and m:
        zone, north = int(m.group(1)), "+south" not in s
        return (32600 if north else 32700) + zone, zone, north
    raise DataFormatError(
        file, "meta.projectedCoordSystem", f"{text!r} is not a UTM CRS (EPSG:326NN/327NN or +proj=utm)"
    )


# ---- GeoPackage access ------------------------------------------------------------------------------------------


def gpkg_to_wkb(blob: bytes, file: str, table: str) -> bytes:
    """The WKB part of a GeoPackage geometry blob (strips the ``GP`` header and its envelope)."""
    if blob is None or len(blob) < 8 or blob[:2] != b"GP":
        raise DataFormatError(file, f"{table}.geom", "not a GeoPackage geometry blob (no 'GP' magic)")
    envelope = (blob[3] >> 1) & 0x07
    if envelope not in _GPKG_ENVELOPE_BYTES:
        raise DataFormatError(file, f"{table}.geom", f"invalid envelope code {envelope} in the GPKG header")
    return blob[8 + _GPKG_ENVELOPE_BYTES[envelope] :]


def _columns(con: sqlite3.Connection, table: str) -> list[str]:
    return [row[1] for row in con.execute(f'PRAGMA table_info("{table}")')]


def _has_table(con: sqlite3.Connection, table: str) -> bool:
    return con.execute("SELECT 1 FROM sqlite_master WHERE type='table' AND name=?", (table,)).fetchone() is not None


@dataclass(frozen=True)
class _Layer:
    fid: np.ndarray  # (N,) int64
    columns: dict[str, np.ndarray]  # (N,) float64 (NULL -> NaN) per requested column
    geometry: np.ndarray  # (N,) shapely geometries, projected


class _GeoPackage:
    """Layer reader with CRS handling; one open read-only connection."""

    def __init__(self, path: Path) -> None:
        self.file = str(path)
        if not path.is_file():
            raise FileNotFoundError(f"nuPlan map '{path}' does not exist")
        self.con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        for table in ("gpkg_geometry_columns", "meta"):
            if not _has_table(self.con, table):
                raise DataFormatError(self.file, table, "table missing: not a nuPlan GeoPackage map")
        meta = dict(self.con.execute("SELECT key, value FROM meta").fetchall())
        if "projectedCoordSystem" not in meta:
            raise DataFormatError(self.file, "meta.projectedCoordSystem", "key missing (the map's UTM zone)")
        self.epsg, self.zone, self.north = parse_utm_crs(meta["projectedCoordSystem"], self.file)
        self.geom = {
            t: (c, int(s))
            for t, c, s in self.con.execute("SELECT table_name, column_name, srs_id FROM gpkg_geometry_columns")
        }

    def has(self, table: str) -> bool:
        return _has_table(self.con, table)

    def layer(self, table: str, columns: tuple[str, ...]) -> _Layer:
        if not self.has(table):
            raise DataFormatError(self.file, table, "table missing (a layer nuPlan maps v1.0 have)")
        present = set(_columns(self.con, table))
        for col in ("fid", *columns):
            if col not in present:
                raise DataFormatError(self.file, f"{table}.{col}", "column missing")
        if table not in self.geom:
            raise DataFormatError(self.file, f"gpkg_geometry_columns.{table}", "layer has no geometry column entry")
        gcol, srs = self.geom[table]
        sel = ", ".join(f'"{c}"' for c in ("fid", *columns, gcol))
        rows = self.con.execute(f'SELECT {sel} FROM "{table}" ORDER BY fid').fetchall()
        fid = np.asarray([r[0] for r in rows], np.int64)
        cols = {}
        for k, c in enumerate(columns, start=1):
            try:
                cols[c] = np.asarray([np.nan if r[k] is None else float(r[k]) for r in rows], float)
            except (TypeError, ValueError) as exc:
                raise DataFormatError(self.file, f"{table}.{c}", f"non-numeric value: {exc}") from exc
        wkb = [gpkg_to_wkb(r[-1], self.file, table) for r in rows]
        geoms = shapely.from_wkb(wkb) if wkb else np.zeros(0, object)
        return _Layer(fid, cols, self._project(geoms, srs, table))

    def _project(self, geoms: np.ndarray, srs: int, table: str) -> np.ndarray:
        if srs == self.epsg or len(geoms) == 0:
            return geoms
        if srs != 4326:
            raise DataFormatError(
                self.file,
                f"gpkg_geometry_columns.{table}.srs_id",
                f"layer CRS EPSG:{srs} is neither EPSG:4326 nor the map's UTM EPSG:{self.epsg}",
            )
        zone, north = self.zone, self.north

        def fn(xy: np.ndarray) -> np.ndarray:
            e, n = utm_forward(xy[:, 0], xy[:, 1], zone, north)
            return np.stack([e, n], -1)

        return shapely.transform(geoms, fn)


# ---- the map ----------------------------------------------------------------------------------------------------


def _ragged(geoms: np.ndarray) -> Polylines:
    """Polylines of the coordinates of line geometries ``(N,)`` (one vectorized shapely call)."""
    pts, idx = shapely.get_coordinates(geoms, return_index=True)
    counts = np.bincount(idx, minlength=len(geoms))
    return Polylines(points=pts, offsets=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64))


def _outlines(geoms: np.ndarray) -> Polylines:
    """Exterior rings of polygons ``(N,)`` (single parts) without the repeated closing point."""
    if len(geoms) == 0:
        return Polylines.empty()
    rings = shapely.get_exterior_ring(geoms)
    pts, idx = shapely.get_coordinates(rings, return_index=True)
    counts = np.bincount(idx, minlength=len(rings))
    last = np.cumsum(counts) - 1
    keep = np.ones(len(pts), bool)
    keep[last[counts > 0]] = False
    counts = counts - (counts > 0)
    return Polylines(points=pts[keep], offsets=np.concatenate([[0], np.cumsum(counts)]).astype(np.int64))


def _polygons(geoms: np.ndarray) -> np.ndarray:
    """Each (multi)polygon as its largest polygon part."""
    parts, idx = shapely.get_parts(geoms, return_index=True)
    area = shapely.area(parts)
    order = np.lexsort((-area, idx))
    first = np.ones(len(order), bool)
    first[1:] = idx[order][1:] != idx[order][:-1]
    return parts[order][first]


def _index_of(keys: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Position of each ``query`` value in ``keys`` (unique int64), -1 where absent or NaN."""
    q = np.where(np.isfinite(query), query, -(2**62)).astype(np.int64) if query.dtype.kind == "f" else query
    order = np.argsort(keys)
    pos = np.clip(np.searchsorted(keys[order], q), 0, max(len(keys) - 1, 0))
    if len(keys) == 0:
        return np.full(len(q), -1, np.int64)
    hit = keys[order][pos] == q
    return np.where(hit, order[pos], -1).astype(np.int64)


def _orient(bounds: Polylines, centers: Polylines) -> Polylines:
    """Reverse each boundary whose direction opposes its centerline's (start-to-end vectors)."""
    first, last = bounds.offsets[:-1], bounds.offsets[1:] - 1
    d_b = bounds.points[last] - bounds.points[first]
    d_c = centers.points[centers.offsets[1:] - 1] - centers.points[centers.offsets[:-1]]
    flip = (d_b * d_c).sum(-1) < 0
    lane = np.repeat(np.arange(len(bounds)), bounds.counts)
    k = np.arange(len(bounds.points)) - bounds.offsets[lane]
    src = np.where(flip[lane], bounds.offsets[lane + 1] - 1 - k, bounds.offsets[lane] + k)
    return bounds.with_points(bounds.points[src])


def _stop_segments(geoms: np.ndarray) -> np.ndarray:
    """``(S, 2, 2)`` long axis of each polygon's minimum rotated rectangle."""
    if len(geoms) == 0:
        return np.zeros((0, 2, 2))
    rect = shapely.minimum_rotated_rectangle(geoms)
    corners = shapely.get_coordinates(shapely.get_exterior_ring(rect)).reshape(len(geoms), 5, 2)[:, :4]
    e01 = np.linalg.norm(corners[:, 1] - corners[:, 0], axis=-1)
    e12 = np.linalg.norm(corners[:, 2] - corners[:, 1], axis=-1)
    long01 = (e01 >= e12)[:, None]
    a = np.where(long01, 0.5 * (corners[:, 0] + corners[:, 3]), 0.5 * (corners[:, 0] + corners[:, 1]))
    b = np.where(long01, 0.5 * (corners[:, 1] + corners[:, 2]), 0.5 * (corners[:, 3] + corners[:, 2]))
    return np.stack([a, b], 1)


@dataclass(frozen=True, eq=False)
class NuPlanMap:
    """A whole city map in its UTM frame, ready to crop.

    Attributes:
        name: map name (the gpkg's location folder).
        epsg: UTM EPSG code of the frame.
        map: :class:`MapData`, UTM m.
        lane_fid: ``(L,)`` int64 lane / lane-connector fid.
        roadblock_fid: ``(L,)`` int64 ``lane_group_fid`` / ``lane_group_connector_fid``.
        centerline_geoms: ``(L,)`` shapely LineStrings (for cropping).
        crosswalk_geoms, drivable_geoms: ``(C,)`` / ``(D,)`` shapely polygons.
        stop_geoms: ``(S,)`` shapely polygons of the stop lines.
        skipped_lanes: lanes left out for a missing baseline path or boundary.
        file: the gpkg.
    """

    name: str
    epsg: int
    map: MapData
    lane_fid: np.ndarray
    roadblock_fid: np.ndarray
    centerline_geoms: np.ndarray
    crosswalk_geoms: np.ndarray
    drivable_geoms: np.ndarray
    stop_geoms: np.ndarray
    skipped_lanes: int
    file: str

    def lanes_of_roadblocks(self, roadblock_ids: np.ndarray) -> np.ndarray:
        """``(R,)`` lane indices whose roadblock is in ``roadblock_ids`` (int64)."""
        return np.flatnonzero(np.isin(self.roadblock_fid, np.asarray(roadblock_ids, np.int64))).astype(np.int64)

    def crop(self, points: np.ndarray, radius: float) -> tuple[MapData, np.ndarray]:
        """The part of the map within ``radius`` (m) of any of ``points`` ``(N, 2)`` (UTM m).

        Returns the cropped :class:`MapData` (same frame) and ``(L',)`` the kept lanes' indices in :attr:`map`.
        """
        probe = shapely.multipoints(np.asarray(points, float).reshape(-1, 2))
        lanes = (
            np.flatnonzero(shapely.dwithin(self.centerline_geoms, probe, radius))
            if self.map.num_lanes
            else np.zeros(0, np.int64)
        )
        m = self.map
        remap = np.full(m.num_lanes, -1, np.int64)
        remap[lanes] = np.arange(len(lanes))

        def edges(e: np.ndarray) -> np.ndarray:
            r = remap[e] if len(e) else e.reshape(0, 2)
            return r[(r >= 0).all(1)] if len(r) else r

        def sub(pl: Polylines, rows: np.ndarray) -> Polylines:
            return Polylines.from_list([pl[i] for i in rows])

        cw = np.flatnonzero(shapely.dwithin(self.crosswalk_geoms, probe, radius)) if len(self.crosswalk_geoms) else []
        dr = np.flatnonzero(shapely.dwithin(self.drivable_geoms, probe, radius)) if len(self.drivable_geoms) else []
        sl = (
            np.flatnonzero(shapely.dwithin(self.stop_geoms, probe, radius))
            if len(self.stop_geoms)
            else np.zeros(0, np.int64)
        )
        sl_lane = remap[m.stop_line_lane[sl]] if len(sl) else np.zeros(0, np.int64)
        sl_lane = np.where(m.stop_line_lane[sl] >= 0, sl_lane, -1) if len(sl) else sl_lane
        cropped = MapData(
            lane_ids=m.lane_ids[lanes],
            centerlines=sub(m.centerlines, lanes),
            left_boundaries=sub(m.left_boundaries, lanes),
            right_boundaries=sub(m.right_boundaries, lanes),
            successors=edges(m.successors),
            left_neighbors=edges(m.left_neighbors),
            right_neighbors=edges(m.right_neighbors),
            is_connector=m.is_connector[lanes],
            speed_limit=m.speed_limit[lanes],
            crosswalks=sub(m.crosswalks, np.asarray(cw, np.int64)),
            stop_lines=m.stop_lines[sl].reshape(-1, 2, 2),
            stop_line_lane=sl_lane.astype(np.int64),
            drivable_areas=sub(m.drivable_areas, np.asarray(dr, np.int64)),
        )
        return cropped, lanes.astype(np.int64)


def read_nuplan_map(path: str | Path, name: str = "") -> NuPlanMap:
    """Read a nuPlan ``map.gpkg`` (see the module docstring); cached per resolved path in this process."""
    return _read_cached(str(Path(path).resolve()), name)


@functools.lru_cache(maxsize=4)
def _read_cached(path: str, name: str) -> NuPlanMap:
    gp = _GeoPackage(Path(path))
    file = gp.file
    lanes = gp.layer("lanes_polygons", REQUIRED_LAYERS["lanes_polygons"])
    conns = gp.layer("lane_connectors", REQUIRED_LAYERS["lane_connectors"])
    cp_name = "gen_lane_connectors_scaled_width_polygons"
    cpoly = gp.layer(cp_name, REQUIRED_LAYERS[cp_name])
    base = gp.layer("baseline_paths", REQUIRED_LAYERS["baseline_paths"])
    bounds = gp.layer("boundaries", ())

    n_l = len(lanes.fid)
    fid = np.concatenate([lanes.fid, conns.fid])
    is_conn = np.concatenate([np.zeros(n_l, bool), np.ones(len(conns.fid), bool)])
    roadblock = np.concatenate([lanes.columns["lane_group_fid"], conns.columns["lane_group_connector_fid"]])
    speed = np.concatenate([lanes.columns["speed_limit_mps"], conns.columns["speed_limit_mps"]])
    # boundaries: lanes from their own row, connectors from the scaled-width polygon layer
    cp_row = (
        _index_of(cpoly.columns["lane_connector_fid"].astype(np.int64), conns.fid)
        if len(cpoly.fid)
        else np.full(len(conns.fid), -1)
    )
    left_fid = np.concatenate(
        [
            lanes.columns["left_boundary_fid"],
            np.where(cp_row >= 0, cpoly.columns["left_boundary_fid"][cp_row], np.nan)
            if len(conns.fid)
            else np.zeros(0),
        ]
    )
    right_fid = np.concatenate(
        [
            lanes.columns["right_boundary_fid"],
            np.where(cp_row >= 0, cpoly.columns["right_boundary_fid"][cp_row], np.nan)
            if len(conns.fid)
            else np.zeros(0),
        ]
    )
    left_row, right_row = _index_of(bounds.fid, left_fid), _index_of(bounds.fid, right_fid)
    # baseline path of each lane / connector
    base_lane, base_conn = base.columns["lane_fid"], base.columns["lane_connector_fid"]
    path_row = np.full(len(fid), -1, np.int64)
    li = _index_of(lanes.fid, base_lane)
    ci = _index_of(conns.fid, base_conn)
    rows = np.arange(len(base.fid))
    path_row[li[li >= 0]] = rows[li >= 0]
    path_row[n_l + ci[ci >= 0]] = rows[ci >= 0]
    ok = (path_row >= 0) & (left_row >= 0) & (right_row >= 0) & np.isfinite(roadblock)
    skipped = int((~ok).sum())
    if skipped:
        bad = fid[~ok][:5].tolist()
        log.warning(
            "%s: skipped %d lane(s)/connector(s) without a baseline path or boundary (fids %s...)", file, skipped, bad
        )
    keep = np.flatnonzero(ok)
    centers = _ragged(base.geometry[path_row[keep]])
    left = _orient(_ragged(bounds.geometry[left_row[keep]]), centers)
    right = _orient(_ragged(bounds.geometry[right_row[keep]]), centers)
    fid, is_conn, roadblock, speed = fid[keep], is_conn[keep], roadblock[keep].astype(np.int64), speed[keep]
    kept_lane = keep[keep < n_l]

    # graph: lane -> connector (exit_lane_fid) and connector -> lane (entry_lane_fid)
    lane_rows = np.flatnonzero(~is_conn)
    conn_rows = np.flatnonzero(is_conn)
    lane_fids = fid[lane_rows]
    conn_src = np.full(len(conns.fid), -1, np.int64)
    conn_src[keep[keep >= n_l] - n_l] = conn_rows
    exit_l = _index_of(lane_fids, conns.columns["exit_lane_fid"])
    entry_l = _index_of(lane_fids, conns.columns["entry_lane_fid"])
    c_ok = conn_src >= 0
    e1 = np.stack([lane_rows[exit_l], conn_src], 1)[c_ok & (exit_l >= 0)]
    e2 = np.stack([conn_src, lane_rows[entry_l]], 1)[c_ok & (entry_l >= 0)]
    successors = np.concatenate([e1, e2]).astype(np.int64).reshape(-1, 2)
    # neighbours: same lane group, lane_index - 1 (left) / + 1 (right)
    group = lanes.columns["lane_group_fid"][kept_lane].astype(np.int64)
    index = lanes.columns["lane_index"][kept_lane].astype(np.int64)
    key = group * 4096 + index  # lane_index is small; one sorted lookup instead of an (L, L) matrix
    left_of, right_of = _index_of(key, key - 1), _index_of(key, key + 1)
    has_l, has_r = left_of >= 0, right_of >= 0
    left_nb = np.stack([lane_rows[has_l], lane_rows[left_of[has_l]]], 1).astype(np.int64).reshape(-1, 2)
    right_nb = np.stack([lane_rows[has_r], lane_rows[right_of[has_r]]], 1).astype(np.int64).reshape(-1, 2)

    cw_geoms = _polygons(gp.layer(CROSSWALK_LAYER, ()).geometry) if gp.has(CROSSWALK_LAYER) else np.zeros(0, object)
    drv = [gp.layer(t, ()).geometry for t in DRIVABLE_LAYERS if gp.has(t)]
    drv_geoms = _polygons(np.concatenate(drv)) if drv and sum(map(len, drv)) else np.zeros(0, object)
    stop_geoms = _polygons(gp.layer(STOP_LAYER, ()).geometry) if gp.has(STOP_LAYER) else np.zeros(0, object)
    center_geoms = base.geometry[path_row[keep]]
    stop_lane = np.full(len(stop_geoms), -1, np.int64)
    if len(stop_geoms) and len(center_geoms):
        tree = shapely.STRtree(center_geoms)
        s_idx, l_idx = tree.query(stop_geoms, predicate="intersects")
        order = np.lexsort((is_conn[l_idx], s_idx))  # a lane before a connector
        s_idx, l_idx = s_idx[order], l_idx[order]
        first = np.ones(len(s_idx), bool)
        first[1:] = s_idx[1:] != s_idx[:-1]
        stop_lane[s_idx[first]] = l_idx[first]
    speed = np.where(np.isfinite(speed) & (speed > 0), speed, np.nan)
    mapdata = MapData(
        lane_ids=np.asarray([f"{r}:{f}" for r, f in zip(roadblock.tolist(), fid.tolist(), strict=True)]),
        centerlines=centers,
        left_boundaries=left,
        right_boundaries=right,
        successors=successors,
        left_neighbors=left_nb,
        right_neighbors=right_nb,
        is_connector=is_conn,
        speed_limit=speed,
        crosswalks=_outlines(cw_geoms),
        stop_lines=_stop_segments(stop_geoms),
        stop_line_lane=stop_lane,
        drivable_areas=_outlines(drv_geoms),
    )
    mapdata.validate(f"map:{name or Path(path).parent.parent.name}", file)
    return NuPlanMap(
        name=name or Path(path).parent.parent.name,
        epsg=gp.epsg,
        map=mapdata,
        lane_fid=fid,
        roadblock_fid=roadblock,
        centerline_geoms=center_geoms,
        crosswalk_geoms=cw_geoms,
        drivable_geoms=drv_geoms,
        stop_geoms=stop_geoms,
        skipped_lanes=skipped,
        file=file,
    )


def find_map_file(maps_root: str | Path, map_name: str) -> Path:
    """``<maps_root>/<map_name>/<version>/map.gpkg``: the version from ``nuplan-maps-v1.0.json`` when present,
    else the only (or newest by name) version folder. ``FileNotFoundError`` naming what is missing."""
    import json

    root = Path(maps_root)
    meta = root / "nuplan-maps-v1.0.json"
    if meta.is_file():
        try:
            version = json.loads(meta.read_text())[map_name]["version"]
        except (KeyError, TypeError, ValueError) as exc:
            raise DataFormatError(str(meta), map_name, f"no version entry for map '{map_name}'") from exc
        path = root / map_name / str(version) / "map.gpkg"
        if not path.is_file():
            raise FileNotFoundError(f"nuPlan map '{path}' (from {meta}) does not exist")
        return path
    found = sorted((root / map_name).glob("*/map.gpkg"))
    if not found:
        raise FileNotFoundError(
            f"no nuPlan map '{map_name}' under '{root}' (expected {root}/{map_name}/<version>/map.gpkg)"
        )
    return found[-1]
