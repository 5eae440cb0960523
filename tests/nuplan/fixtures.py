"""Builders of small nuPlan fixture files (log ``.db``, ``map.gpkg``) to the published schema (NUPLAN_SCHEMA.md §1-2).

:func:`write_log_and_map` converts a :class:`Scene` (a real NGSIM scene in the tests) into a nuPlan log
database at 20 Hz (10 Hz steps at even rows, linear interpolation at odd rows) with one vehicle as the ego,
and the scene's lanes into a GeoPackage map in the city's UTM zone (EPSG:32611 for Las Vegas; :data:`CITIES` has
nuPlan's four) or lon/lat (EPSG:4326). Test code: plain
loops are fine here.
"""

from __future__ import annotations

import json
import sqlite3
import struct
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely

from surround_aug.datatypes import Scene, TrafficLight
from surround_aug.io.nuplan import REAR_AXLE_TO_CENTER
from surround_aug.io.nuplan_map import utm_forward


@dataclass(frozen=True)
class City:
    """One of nuPlan's four map locations (NUPLAN_SCHEMA.md §2.1-2.2): map name and version, the ``log.location``
    label, its UTM zone and a UTM offset inside the city for the scene frame's origin (m)."""

    name: str
    version: str
    location: str
    zone: int
    offset: tuple[float, float]

    @property
    def epsg(self) -> int:
        return 32600 + self.zone


CITIES = {
    "las_vegas": City("us-nv-las-vegas-strip", "9.15.1915", "las_vegas", 11, (664450.0, 3998216.0)),
    "boston": City("us-ma-boston", "9.12.1817", "boston", 19, (330150.0, 4690890.0)),
    "pittsburgh": City("us-pa-pittsburgh-hazelwood", "9.17.1937", "pittsburgh", 17, (587350.0, 4474580.0)),
    "singapore": City("sg-one-north", "9.17.1964", "singapore", 48, (365520.0, 143320.0)),
}
LAS_VEGAS = CITIES["las_vegas"]
#: UTM offset of the scene frame's origin (near the Las Vegas Strip), m.
UTM_OFFSET = np.array(LAS_VEGAS.offset)
T0_US = 1_626_469_658_900_000

LOG_DDL = """
CREATE TABLE log (token BLOB NOT NULL, vehicle_name VARCHAR(64), date VARCHAR(64), timestamp INTEGER,
  logfile VARCHAR(64), location VARCHAR(64), map_version VARCHAR(64), PRIMARY KEY (token));
CREATE TABLE ego_pose (token BLOB NOT NULL, timestamp INTEGER, x FLOAT, y FLOAT, z FLOAT, qw FLOAT, qx FLOAT,
  qy FLOAT, qz FLOAT, vx FLOAT, vy FLOAT, vz FLOAT, acceleration_x FLOAT, acceleration_y FLOAT, acceleration_z FLOAT,
  angular_rate_x FLOAT, angular_rate_y FLOAT, angular_rate_z FLOAT, epsg INTEGER, log_token BLOB NOT NULL,
  PRIMARY KEY (token));
CREATE TABLE lidar (token BLOB NOT NULL, log_token BLOB NOT NULL, channel VARCHAR(64), model VARCHAR(64),
  translation BLOB, rotation BLOB, PRIMARY KEY (token));
CREATE TABLE lidar_pc (token BLOB NOT NULL, next_token BLOB, prev_token BLOB, ego_pose_token BLOB NOT NULL,
  lidar_token BLOB NOT NULL, scene_token BLOB, filename VARCHAR(128), timestamp INTEGER, PRIMARY KEY (token));
CREATE TABLE lidar_box (token BLOB NOT NULL, lidar_pc_token BLOB NOT NULL, track_token BLOB, next_token BLOB,
  prev_token BLOB, x FLOAT, y FLOAT, z FLOAT, width FLOAT, length FLOAT, height FLOAT, vx FLOAT, vy FLOAT, vz FLOAT,
  yaw FLOAT, confidence FLOAT, PRIMARY KEY (token));
CREATE TABLE track (token BLOB NOT NULL, category_token BLOB NOT NULL, width FLOAT, length FLOAT, height FLOAT,
  PRIMARY KEY (token));
CREATE TABLE category (token BLOB NOT NULL, name VARCHAR(64), description TEXT, PRIMARY KEY (token));
CREATE TABLE scene (token BLOB NOT NULL, log_token BLOB NOT NULL, name TEXT, goal_ego_pose_token BLOB,
  roadblock_ids TEXT, PRIMARY KEY (token));
CREATE TABLE scenario_tag (token BLOB NOT NULL, lidar_pc_token BLOB NOT NULL, type TEXT, agent_track_token BLOB,
  PRIMARY KEY (token));
CREATE TABLE traffic_light_status (token BLOB NOT NULL, lidar_pc_token BLOB NOT NULL, lane_connector_id INTEGER,
  status VARCHAR(8), PRIMARY KEY (token));
CREATE TABLE camera (token BLOB NOT NULL, log_token BLOB NOT NULL, channel VARCHAR(64), model VARCHAR(64),
  translation BLOB, rotation BLOB, intrinsic BLOB, distortion BLOB, width INTEGER, height INTEGER,
  PRIMARY KEY (token));
CREATE TABLE image (token BLOB NOT NULL, next_token BLOB, prev_token BLOB, ego_pose_token BLOB NOT NULL,
  camera_token BLOB NOT NULL, filename_jpg VARCHAR(128), timestamp INTEGER, PRIMARY KEY (token));
"""


class Tokens:
    """Deterministic unique 8-byte tokens."""

    def __init__(self, seed: int = 7) -> None:
        self.rng = np.random.default_rng(seed)
        self.seen: set[bytes] = set()

    def __call__(self) -> bytes:
        while True:
            tok = self.rng.integers(0, 2**63, dtype=np.int64).item().to_bytes(8, "big")
            if tok not in self.seen:
                self.seen.add(tok)
                return tok


@dataclass
class Fixture:
    """What was written, for the tests to compare against."""

    db: Path
    maps_root: Path
    gpkg: Path
    ego: int  # agent row of the scene used as the ego
    tag_tokens: dict[str, str]  # scenario type -> hex token
    tag_step: int  # scene step of the main tag
    lane_fid: np.ndarray  # (L,) fid written for each scene lane
    roadblock_fid: np.ndarray  # (L,) roadblock (group) fid of each scene lane
    route_roadblocks: list[int]
    static_xy: np.ndarray  # (2,) scene frame, the cone's position
    track_of: dict[str, int]  # hex track token -> scene agent row


# ---- GeoPackage -----------------------------------------------------------------------------------------------


def gpkg_blob(geom, srs_id: int) -> bytes:
    """GeoPackage geometry blob: 'GP', version 0, flags (little endian, xy envelope), srs id, envelope, WKB."""
    minx, miny, maxx, maxy = shapely.bounds(geom)
    header = b"GP" + bytes([0, 0b00000011]) + struct.pack("<i", srs_id) + struct.pack("<4d", minx, maxx, miny, maxy)
    return header + shapely.to_wkb(geom, byte_order=1)


def utm_inverse(e: np.ndarray, n: np.ndarray, zone: int) -> tuple[np.ndarray, np.ndarray]:
    """lon/lat (deg) of UTM points by Newton iterations on :func:`utm_forward` (numerical Jacobian)."""
    lon = np.full_like(e, zone * 6.0 - 183.0)
    lat = np.full_like(n, n / 111_000.0)
    for _ in range(20):
        fe, fn = utm_forward(lon, lat, zone)
        h = 1e-6
        e1, n1 = utm_forward(lon + h, lat, zone)
        e2, n2 = utm_forward(lon, lat + h, zone)
        j = np.stack([np.stack([(e1 - fe) / h, (e2 - fe) / h], -1), np.stack([(n1 - fn) / h, (n2 - fn) / h], -1)], -2)
        step = np.linalg.solve(j, np.stack([e - fe, n - fn], -1)[..., None])[..., 0]
        lon, lat = lon + step[..., 0], lat + step[..., 1]
    return lon, lat


def _write_layer(con, name, geom_type, srs, columns: dict[str, str], rows: list[tuple]) -> None:
    cols = ", ".join(f"{c} {t}" for c, t in columns.items())
    con.execute(f"CREATE TABLE {name} (fid INTEGER PRIMARY KEY, {cols}{', ' if cols else ''}geom BLOB)")
    con.execute("INSERT INTO gpkg_contents (table_name, data_type, srs_id) VALUES (?, 'features', ?)", (name, srs))
    con.execute("INSERT INTO gpkg_geometry_columns VALUES (?, 'geom', ?, ?, 0, 0)", (name, geom_type, srs))
    marks = ",".join("?" * (len(columns) + 2))
    con.executemany(f"INSERT INTO {name} VALUES ({marks})", rows)


#: Where :func:`extra_areas` puts one square (8 m) of each optional drivable layer: off every lane and drivable
#: area of the scene, at this distance (m) from the anchor point.
EXTRA_RING = 35.0


def anchor_lane(scene: Scene, near: np.ndarray) -> int:
    """The lane whose centreline passes nearest to ``near`` ``(2,)`` (scene frame)."""
    m = scene.map
    return int(np.argmin([np.linalg.norm(m.centerlines[i] - near, axis=-1).min() for i in range(m.num_lanes)]))


def extra_areas(scene: Scene, near: np.ndarray) -> dict[str, np.ndarray]:
    """Centres ``(2,)`` (scene frame, m) of one square of each of ``road_segments``, ``generic_drivable_areas``,
    ``carpark_areas`` and ``walkways``: points on a ring of :data:`EXTRA_RING` m around ``near`` whose 8 m square
    touches no lane or drivable area of the scene (so each is drivable only through its own layer)."""
    m = scene.map
    taken = shapely.union_all([shapely.Polygon(m.lane_polygon(i)).buffer(0) for i in range(m.num_lanes)])
    for area in m.drivable_areas:
        if len(area) >= 3:
            taken = taken.union(shapely.Polygon(area).buffer(0))
    start = np.asarray(near, float)
    angles = np.linspace(0.0, 2 * np.pi, 72, endpoint=False)
    ring = start + EXTRA_RING * np.stack([np.cos(angles), np.sin(angles)], -1)
    free = [p for p in ring if not taken.intersects(shapely.box(*(p - 6.0), *(p + 6.0)))]
    names = ("road_segments", "generic_drivable_areas", "carpark_areas", "walkways")
    if len(free) < 2 * len(names):
        raise ValueError(f"scene {scene.scene_id}: no room for the extra layers {EXTRA_RING} m from {near}")
    return {name: free[2 * k] for k, name in enumerate(names)}


def write_gpkg(
    path: Path,
    scene: Scene,
    srs: int | None = None,
    omit: tuple[str, ...] = (),
    city: City = LAS_VEGAS,
    extras_near: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Write the scene's lanes as ``city``'s nuPlan map, its layers in EPSG ``srs`` (the city's UTM code by default,
    or 4326 lon/lat as 3P writers store them); returns ``(lane_fid, roadblock_fid)`` per scene lane.

    ``extras_near``: a point ``(2,)`` (scene frame) near which to add every other layer of nuPlan's 16
    (NUPLAN_SCHEMA.md §2.3): a crosswalk across the middle of :func:`anchor_lane`, a traffic-light stop polygon on
    it at a third of its length, one square of each of ``road_segments`` / ``generic_drivable_areas`` /
    ``carpark_areas`` / ``walkways`` at :func:`extra_areas`, and the layers the devkit has but the reader does not
    read (``lane_groups_polygons``, ``lane_group_connectors``, ``traffic_lights``, ``dubins_nodes``)."""
    m = scene.map
    n = m.num_lanes
    srs = city.epsg if srs is None else srs
    offset = np.asarray(city.offset)

    def world(xy: np.ndarray) -> np.ndarray:
        xy = np.asarray(xy, float) + offset
        if srs == 4326:
            lon, lat = utm_inverse(xy[:, 0], xy[:, 1], city.zone)
            return np.stack([lon, lat], -1)
        return xy

    # lane groups: chains of same-direction neighbours among non-connector lanes
    left = {int(a): int(b) for a, b in m.left_neighbors}
    right = {int(a): int(b) for a, b in m.right_neighbors}
    group, index = np.full(n, -1), np.zeros(n, int)
    gid = 100
    for i in range(n):
        if m.is_connector[i] or group[i] >= 0:
            continue
        start = i
        while start in left and not m.is_connector[left[start]] and left[start] != i:
            start = left[start]
        k, j = 0, start
        while True:
            group[j], index[j] = gid, k
            if j not in right or group[right[j]] >= 0 or m.is_connector[right[j]]:
                break
            j, k = right[j], k + 1
        gid += 1
    conn_group = np.arange(n) + 900
    roadblock = np.where(m.is_connector, conn_group, group)
    lane_fid = np.where(m.is_connector, 5000 + np.arange(n), 1000 + np.arange(n))
    path.parent.mkdir(parents=True, exist_ok=True)
    con = sqlite3.connect(path)
    con.executescript(
        "CREATE TABLE gpkg_spatial_ref_sys (srs_name TEXT, srs_id INTEGER PRIMARY KEY, organization TEXT, "
        "organization_coordsys_id INTEGER, definition TEXT, description TEXT);"
        "CREATE TABLE gpkg_contents (table_name TEXT PRIMARY KEY, data_type TEXT, srs_id INTEGER);"
        "CREATE TABLE gpkg_geometry_columns (table_name TEXT, column_name TEXT, geometry_type_name TEXT, "
        "srs_id INTEGER, z TINYINT, m TINYINT);"
        "CREATE TABLE meta (key TEXT, value TEXT);"
    )
    con.execute("INSERT INTO gpkg_spatial_ref_sys VALUES ('WGS 84', 4326, 'EPSG', 4326, '', '')")
    con.execute(
        "INSERT INTO gpkg_spatial_ref_sys VALUES (?, ?, 'EPSG', ?, '', '')",
        (f"WGS 84 / UTM zone {city.zone}N", city.epsg, city.epsg),
    )
    con.executemany(
        "INSERT INTO meta VALUES (?, ?)",
        [("projectedCoordSystem", f"EPSG:{city.epsg}"), ("geographicCoordSystem", "epsg:4326")],
    )
    bounds, lanes, conns, cpolys, paths = [], [], [], [], []
    for i in range(n):
        lb, rb = world(m.left_boundaries[i]), world(m.right_boundaries[i])
        if i % 2:  # nuPlan boundaries are not oriented with the lane: store every other one reversed
            lb = lb[::-1]
        bounds += [
            (20000 + 2 * i, gpkg_blob(shapely.LineString(lb), srs)),
            (20001 + 2 * i, gpkg_blob(shapely.LineString(rb), srs)),
        ]
        poly = gpkg_blob(shapely.Polygon(world(m.lane_polygon(i))), srs)
        speed = None if not np.isfinite(m.speed_limit[i]) else float(m.speed_limit[i])
        paths.append(
            (
                30000 + i,
                int(lane_fid[i]) if not m.is_connector[i] else None,
                int(lane_fid[i]) if m.is_connector[i] else None,
                gpkg_blob(shapely.LineString(world(m.centerlines[i])), srs),
            )
        )
        if m.is_connector[i]:
            preds, succs = m.predecessors_of(i), m.successors_of(i)
            exit_fid = int(lane_fid[preds[0]]) if len(preds) else None
            entry_fid = int(lane_fid[succs[0]]) if len(succs) else None
            conns.append(
                (
                    int(lane_fid[i]),
                    exit_fid,
                    entry_fid,
                    int(conn_group[i]),
                    speed,
                    "",
                    None,
                    gpkg_blob(shapely.LineString(world(m.centerlines[i])), srs),
                )
            )
            cpolys.append((40000 + i, int(lane_fid[i]), 20000 + 2 * i, 20001 + 2 * i, poly))
        else:
            lanes.append((int(lane_fid[i]), int(group[i]), int(index[i]), 20000 + 2 * i, 20001 + 2 * i, speed, poly))
    layers = {
        "boundaries": ("LINESTRING", {"boundary_type_fid": "INTEGER"}, [(f, 2, g) for f, g in bounds]),
        "lanes_polygons": (
            "POLYGON",
            {
                "lane_group_fid": "INTEGER",
                "lane_index": "INTEGER",
                "left_boundary_fid": "INTEGER",
                "right_boundary_fid": "INTEGER",
                "speed_limit_mps": "REAL",
            },
            lanes,
        ),
        "lane_connectors": (
            "LINESTRING",
            {
                "exit_lane_fid": "INTEGER",
                "entry_lane_fid": "INTEGER",
                "lane_group_connector_fid": "INTEGER",
                "speed_limit_mps": "REAL",
                "traffic_light_stop_line_fids": "TEXT",
                "intersection_fid": "INTEGER",
            },
            conns,
        ),
        "gen_lane_connectors_scaled_width_polygons": (
            "POLYGON",
            {"lane_connector_fid": "INTEGER", "left_boundary_fid": "INTEGER", "right_boundary_fid": "INTEGER"},
            cpolys,
        ),
        "baseline_paths": ("LINESTRING", {"lane_fid": "INTEGER", "lane_connector_fid": "INTEGER"}, paths),
        "crosswalks": (
            "POLYGON",
            {},
            [(60000 + k, gpkg_blob(shapely.Polygon(world(c)), srs)) for k, c in enumerate(m.crosswalks)],
        ),
        "intersections": (
            "POLYGON",
            {},
            [
                (70000 + k, gpkg_blob(shapely.Polygon(world(c)), srs))
                for k, c in enumerate(m.drivable_areas)
                if len(c) >= 3
            ],
        ),
    }
    if extras_near is not None:
        extra = _other_layers(scene, world, srs, roadblock, np.asarray(extras_near, float))
        gtype, cols, rows = layers["crosswalks"]
        layers["crosswalks"] = (gtype, cols, rows + extra.pop("crosswalks")[2])
        layers.update(extra)
    for name, (gtype, cols, rows) in layers.items():
        if name in omit:
            continue
        _write_layer(con, name, gtype, srs, cols, rows)
    con.commit()
    con.close()
    return lane_fid.astype(np.int64), roadblock.astype(np.int64)


def ego_start(scene: Scene, ego: int) -> np.ndarray:
    """``(2,)`` the ego row's first valid position (scene frame): where ``all_layers`` puts its extra layers."""
    return scene.tracks.position[ego, np.flatnonzero(scene.tracks.valid[ego])[0]]


def _across_lane(scene: Scene, near: np.ndarray, part: int, depth: float, width: float) -> np.ndarray:
    """``(4, 2)`` a rectangle ``depth`` m along and ``width`` m across :func:`anchor_lane`, centred on its
    centreline vertex ``len // part`` (scene frame)."""
    line = scene.map.centerlines[anchor_lane(scene, near)]
    k = min(len(line) // part, len(line) - 2)
    d = line[k + 1] - line[max(k - 1, 0)]
    d = d / np.linalg.norm(d)
    n = np.array([-d[1], d[0]])
    a, b = 0.5 * depth * d, 0.5 * width * n
    return np.stack([line[k] - a - b, line[k] + a - b, line[k] + a + b, line[k] - a + b])


def extra_crosswalk(scene: Scene, near: np.ndarray) -> np.ndarray:
    """The ``all_layers`` crosswalk: 4 m x 12 m across :func:`anchor_lane` at its middle, ``(4, 2)`` scene frame."""
    return _across_lane(scene, near, 2, 4.0, 12.0)


def extra_stop_polygon(scene: Scene, near: np.ndarray) -> np.ndarray:
    """The ``all_layers`` stop polygon: 1 m deep, 3.4 m across :func:`anchor_lane` at a third of it, ``(4, 2)``."""
    return _across_lane(scene, near, 3, 1.0, 3.4)


def _square(centre: np.ndarray, half: float) -> np.ndarray:
    """``(4, 2)`` corners of the axis-aligned square of half side ``half`` around ``centre``."""
    return centre + half * np.array([[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]])


def _other_layers(
    scene: Scene, world, srs: int, roadblock: np.ndarray, near: np.ndarray
) -> dict[str, tuple[str, dict, list]]:
    """The layers :func:`write_gpkg` adds with ``extras_near`` (see there)."""
    m = scene.map
    squares = {
        name: (
            "POLYGON",
            {},
            [(80000 + k, gpkg_blob(shapely.Polygon(world(_square(c, 4.0))), srs))],
        )
        for k, (name, c) in enumerate(extra_areas(scene, near).items())
    }
    groups = sorted(set(roadblock[~m.is_connector].tolist()))
    hulls = [
        shapely.union_all([shapely.Polygon(m.lane_polygon(i)).buffer(0) for i in np.flatnonzero(roadblock == g)])
        for g in groups
    ]
    conn_groups = sorted(set(roadblock[m.is_connector].tolist()))
    return {
        "crosswalks": ("POLYGON", {}, [(60000, gpkg_blob(shapely.Polygon(world(extra_crosswalk(scene, near))), srs))]),
        "stop_polygons": (
            "POLYGON",
            {"stop_polygon_type_fid": "INTEGER"},
            [(65000, 2, gpkg_blob(shapely.Polygon(world(extra_stop_polygon(scene, near))), srs))],
        ),
        **squares,
        "lane_groups_polygons": (
            "POLYGON",
            {},
            [(g, gpkg_blob(shapely.Polygon(world(np.asarray(h.convex_hull.exterior.coords))), srs))
             for g, h in zip(groups, hulls, strict=True)],
        ),
        "lane_group_connectors": (
            "POLYGON",
            {"from_lane_group_fid": "INTEGER", "to_lane_group_fid": "INTEGER", "intersection_fid": "INTEGER"},
            [(g, None, None, None,
              gpkg_blob(shapely.Polygon(world(m.lane_polygon(int(np.flatnonzero(roadblock == g)[0])))), srs))
             for g in conn_groups],
        ),
        "traffic_lights": ("POINT", {}, [(90000, gpkg_blob(shapely.Point(world(m.centerlines[0][-1:])[0]), srs))]),
        "dubins_nodes": ("POINT", {}, [(95000, gpkg_blob(shapely.Point(world(m.centerlines[0][:1])[0]), srs))]),
    }  # fmt: skip


# ---- log database ---------------------------------------------------------------------------------------------


def _upsample(arr: np.ndarray, valid: np.ndarray, angle: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """10 Hz ``(T, ...)`` -> 20 Hz ``(2T - 1, ...)``: originals at even rows, midpoints at odd rows."""
    a = np.unwrap(arr) if angle else arr
    mid = 0.5 * (a[1:] + a[:-1])
    out = np.empty((2 * len(a) - 1, *a.shape[1:]))
    out[0::2], out[1::2] = a, mid
    v = np.empty(2 * len(valid) - 1, bool)
    v[0::2], v[1::2] = valid, valid[1:] & valid[:-1]
    if angle:
        out = np.arctan2(np.sin(out), np.cos(out))
    return out, v


def write_log(
    path: Path,
    scene: Scene,
    ego: int,
    lane_fid: np.ndarray,
    roadblock_fid: np.ndarray,
    route_lanes: np.ndarray,
    drop_column: tuple[str, str] | None = None,
    token_seed: int = 7,
    city: City = LAS_VEGAS,
) -> Fixture:
    """Write the nuPlan log of ``scene`` with agent ``ego`` as the ego, driven in ``city`` (its map name, location
    and UTM frame); the main tag is at scene step 20. Every one of the 12 tables is there: ``camera`` and ``image``
    (10 Hz, one camera) as the devkit's test databases hold them, though planning never reads them. Logs of other
    ``token_seed`` have other tokens (a second log of the same drive)."""
    tok = Tokens(token_seed)
    offset = np.asarray(city.offset)
    tr = scene.tracks
    steps = np.flatnonzero(tr.valid[ego])
    t0, t1 = steps[0], steps[-1]
    n_rows = 2 * (t1 - t0) + 1
    con = sqlite3.connect(path)
    con.executescript(LOG_DDL)
    log_tok, lidar_tok = tok(), tok()
    con.execute(
        "INSERT INTO log VALUES (?, 'veh-35', '2021.07.16', ?, 'fixture', ?, ?)",
        (log_tok, T0_US, city.location, city.name),
    )
    con.execute("INSERT INTO lidar VALUES (?, ?, 'MergedPointCloud', 'fixture', NULL, NULL)", (lidar_tok, log_tok))
    cats = {
        name: tok()
        for name in ("vehicle", "pedestrian", "bicycle", "traffic_cone", "barrier", "czone_sign", "generic_object")
    }
    con.executemany("INSERT INTO category VALUES (?, ?, '')", [(t, n) for n, t in cats.items()])
    # scenes: 0/1 and 3/4 are 10 rows each at the ends (the devkit skips them), 2 holds the rest
    bounds = [0, 10, 20, n_rows - 20, n_rows - 10, n_rows]
    scene_toks = [tok() for _ in range(5)]
    rb_text = " ".join(str(int(r)) for r in dict.fromkeys(roadblock_fid[route_lanes].tolist()))
    con.executemany(
        "INSERT INTO scene VALUES (?, ?, ?, NULL, ?)",
        [(scene_toks[k], log_tok, f"scene-{k:04d}", rb_text) for k in range(5)],
    )
    # ego poses (rear axle, quaternion about z, body-frame velocity)
    rng = np.random.default_rng(3)
    pos, _ = _upsample(tr.position[ego, t0 : t1 + 1], tr.valid[ego, t0 : t1 + 1])
    yaw, _ = _upsample(tr.heading[ego, t0 : t1 + 1], tr.valid[ego, t0 : t1 + 1], angle=True)
    vel, _ = _upsample(tr.velocity[ego, t0 : t1 + 1], tr.valid[ego, t0 : t1 + 1])
    rear = pos - REAR_AXLE_TO_CENTER * np.stack([np.cos(yaw), np.sin(yaw)], -1) + offset
    body = np.stack(
        [np.cos(yaw) * vel[:, 0] + np.sin(yaw) * vel[:, 1], -np.sin(yaw) * vel[:, 0] + np.cos(yaw) * vel[:, 1]], -1
    )
    frame_toks = [tok() for _ in range(n_rows)]
    ts = T0_US + np.arange(n_rows) * 50_000 + rng.integers(-800, 800, n_rows)  # jittered 20 Hz
    pose_toks = []
    for r in range(n_rows):
        pose_tok = tok()
        pose_toks.append(pose_tok)
        scene_k = int(np.searchsorted(bounds, r, side="right") - 1)
        con.execute(
            "INSERT INTO ego_pose VALUES (?,?,?,?,0,?,0,0,?,?,?,0,0,0,0,0,0,0,?,?)",
            (
                pose_tok,
                int(ts[r]) + 317,
                float(rear[r, 0]),
                float(rear[r, 1]),
                float(np.cos(yaw[r] / 2)),
                float(np.sin(yaw[r] / 2)),
                float(body[r, 0]),
                float(body[r, 1]),
                city.epsg,
                log_tok,
            ),
        )
        con.execute(
            "INSERT INTO lidar_pc VALUES (?,?,?,?,?,?,?,?)",
            (frame_toks[r], None, None, pose_tok, lidar_tok, scene_toks[scene_k], f"{r}.pcd", int(ts[r])),
        )
    # other vehicles
    track_of = {}
    for a in range(tr.num_agents):
        if a == ego:
            continue
        seg = slice(t0, t1 + 1)
        p, v = _upsample(tr.position[a, seg], tr.valid[a, seg])
        h, _ = _upsample(tr.heading[a, seg], tr.valid[a, seg], angle=True)
        vv, _ = _upsample(tr.velocity[a, seg], tr.valid[a, seg])
        sz, _ = _upsample(tr.size[a, seg], tr.valid[a, seg])
        if not v.any():
            continue
        track_tok = tok()
        track_of[track_tok.hex()] = a
        length, width = tr.size[a, np.flatnonzero(tr.valid[a])[0]]
        con.execute("INSERT INTO track VALUES (?,?,?,?,1.5)", (track_tok, cats["vehicle"], float(width), float(length)))
        rows = [
            (
                tok(),
                frame_toks[r],
                track_tok,
                None,
                None,
                float(p[r, 0] + offset[0]),
                float(p[r, 1] + offset[1]),
                0.0,
                float(sz[r, 1]),
                float(sz[r, 0]),
                1.5,
                float(vv[r, 0]),
                float(vv[r, 1]),
                0.0,
                float(h[r]),
                0.9,
            )
            for r in np.flatnonzero(v)
        ]
        con.executemany("INSERT INTO lidar_box VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)", rows)
    # a traffic cone beside the ego at the main tag
    tag_row = 40
    cone_tok = tok()
    cone_xy = pos[tag_row] + np.array([3.0, 4.0])
    con.execute("INSERT INTO track VALUES (?,?,0.4,0.4,0.7)", (cone_tok, cats["traffic_cone"]))
    for r in range(tag_row - 4, tag_row + 5, 2):
        con.execute(
            "INSERT INTO lidar_box VALUES (?,?,?,NULL,NULL,?,?,0,0.4,0.5,0.7,0,0,0,0.3,0.9)",
            (tok(), frame_toks[r], cone_tok, float(cone_xy[0] + offset[0]), float(cone_xy[1] + offset[1])),
        )
    # traffic lights on connectors, every frame (10 Hz states held over the odd rows)
    names = {TrafficLight.GREEN: "green", TrafficLight.YELLOW: "yellow", TrafficLight.RED: "red"}
    conns = np.flatnonzero(scene.map.is_connector)
    for r in range(n_rows):
        step = t0 + r // 2
        for lane in conns:
            state = int(scene.traffic_lights[lane, step])
            if state != TrafficLight.UNKNOWN:
                con.execute(
                    "INSERT INTO traffic_light_status VALUES (?,?,?,?)",
                    (tok(), frame_toks[r], int(lane_fid[lane]), names[TrafficLight(state)]),
                )
    # tags: the main one at row 40 (step 20), a second type at row 60, one in scene 0 (skipped), two on row 40
    tags = [
        (40, "starting_left_turn"),
        (40, "near_multiple_vehicles"),
        (60, "stationary_in_traffic"),
        (4, "changing_lane"),
    ]
    con.executemany("INSERT INTO scenario_tag VALUES (?,?,?,NULL)", [(tok(), frame_toks[r], k) for r, k in tags])
    cam_tok = tok()
    con.execute(
        "INSERT INTO camera VALUES (?, ?, 'CAM_F0', 'fixture', NULL, NULL, NULL, NULL, 1920, 1080)", (cam_tok, log_tok)
    )
    images = [tok() for _ in range(0, n_rows, 2)]
    con.executemany(
        "INSERT INTO image VALUES (?,?,?,?,?,?,?)",
        [
            (t, images[k + 1] if k + 1 < len(images) else None, images[k - 1] if k else None, pose_toks[2 * k],
             cam_tok, f"CAM_F0/{k:06d}.jpg", int(ts[2 * k]) + 1_000)
            for k, t in enumerate(images)
        ],
    )  # fmt: skip
    if drop_column is not None:
        table, col = drop_column
        con.execute(f"ALTER TABLE {table} DROP COLUMN {col}")
    con.commit()
    con.close()
    return Fixture(
        db=path,
        maps_root=Path(),
        gpkg=Path(),
        ego=ego,
        tag_tokens={k: frame_toks[r].hex() for r, k in tags},
        tag_step=20,
        lane_fid=lane_fid,
        roadblock_fid=roadblock_fid,
        route_roadblocks=[int(x) for x in rb_text.split()],
        static_xy=cone_xy,
        track_of=track_of,
    )


def write_log_and_map(
    folder: Path,
    scene: Scene,
    ego: int,
    route_lanes: np.ndarray,
    srs: int | None = None,
    drop_column: tuple[str, str] | None = None,
    omit_layers: tuple[str, ...] = (),
    city: City = LAS_VEGAS,
    all_layers: bool = False,
) -> Fixture:
    """A nuPlan dataset tree under ``folder``: ``maps/`` (json + ``city``'s gpkg, its layers in EPSG ``srs``, the
    city's UTM code by default; with ``all_layers`` every layer of nuPlan's 16, the extras near
    :func:`ego_start`, :func:`write_gpkg`) and ``nuplan-v1.1/splits/mini/<log>.db`` driven there."""
    maps = folder / "maps"
    gpkg = maps / city.name / city.version / "map.gpkg"
    near = ego_start(scene, ego) if all_layers else None
    lane_fid, roadblock = write_gpkg(gpkg, scene, srs, omit_layers, city, near)
    (maps / "nuplan-maps-v1.0.json").write_text(json.dumps({city.name: {"version": city.version}}))
    db_dir = folder / "nuplan-v1.1" / "splits" / "mini"
    db_dir.mkdir(parents=True, exist_ok=True)
    fx = write_log(
        db_dir / "2021.07.16.20.45.29_veh-35_01095_01486.db",
        scene,
        ego,
        lane_fid,
        roadblock,
        route_lanes,
        drop_column,
        city=city,
    )
    fx.maps_root, fx.gpkg = maps, gpkg
    return fx
