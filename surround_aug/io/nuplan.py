"""nuPlan log database (``.db``, SQLite) -> :class:`~surround_aug.datatypes.Scene` (source ``nuplan``), no devkit.

Schema: nuPlan v1.1 log databases as read by nuplan-devkit ``e924167``
(``nuplan_scenario_queries.py``; tables and decoding in ``NUPLAN_SCHEMA.md`` §1). Read with
:mod:`sqlite3`; tokens are 8-byte BLOBs shown as 16 hex digits; timestamps are microseconds.

- Frame clock: ``lidar_pc`` rows of the ``MergedPointCloud`` lidar ordered by timestamp (20 Hz),
  subsampled to 10 Hz by taking every 2nd row from the tagged one. Rows are counted, not timed
  (as the devkit does), so scene timestamps are the nominal ``k * 0.1`` s, 0 at the tagged frame.
- Scenarios: one per tagged ``lidar_pc`` (``scenario_tag``; several tags on a frame: ``MAX(type)``
  among the allowed types, as the devkit), except frames of the first 2 and last 2 scenes of the
  log (scenes ordered by name). The scene spans ``[tag - 3 s, tag + 15 s]`` (nuPlan's closed-loop
  extent, at most 181 steps; cut at the log ends), so it holds the 2 s history and 8 s future of
  the tagged frame. ``tags = (type,)``, ``scene_id`` = the token, selection by
  :class:`~surround_aug.io.scenario_filter.ScenarioFilter`.
- Ego (row 0, ``expert_index = 0``, track id ``ego``): ``ego_pose`` of each frame; box centre = rear
  axle + 1.461 m along the yaw; yaw from the quaternion with the devkit's (pyquaternion) minus form
  :func:`quaternion_yaw`; body-frame ``vx, vy`` rotated to the world; size 5.176 x 2.297 m (Pacifica).
- Agents: ``lidar_box`` ⋈ ``track`` ⋈ ``category``; vehicle / pedestrian / bicycle -> agents (box
  centre, yaw, global velocity, (length, width)), associated across frames by ``track_token``;
  traffic_cone / barrier / czone_sign / generic_object at the tagged frame -> static objects.
- Traffic lights: ``traffic_light_status`` per frame on the connector ``lane_connector_id``
  (green 0, yellow 1, red 2, else unknown).
- Route: the tagged frame's ``scene.roadblock_ids`` split on spaces -> the lanes and connectors of
  those roadblocks / roadblock connectors (in route order).
- Map: ``log.map_version`` names the city map under ``maps_root`` (:func:`~surround_aug.io.nuplan_map.find_map_file`),
  cropped to ``map_radius`` m around the ego's path. The scene frame is the UTM frame translated to the
  ego's box centre at the tagged frame (``world_from_scene`` = that offset).

A missing table or column, a token of the wrong length or an unknown category raises
:class:`~surround_aug.errors.DataFormatError` naming the file and the ``table.column``.
"""

from __future__ import annotations

import logging
import os
import sqlite3
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from surround_aug.datatypes import (
    AgentTracks,
    AgentType,
    MapData,
    Polylines,
    Scene,
    StaticObjects,
    StaticObjectType,
    TrafficLight,
)
from surround_aug.errors import DataFormatError
from surround_aug.io.kinematics import check_kinematics
from surround_aug.io.nuplan_map import NuPlanMap, find_map_file, read_nuplan_map
from surround_aug.io.scenario_filter import ScenarioFilter

log = logging.getLogger(__name__)

SOURCE = "nuplan"
#: Schema version this reader follows.
SCHEMA_VERSION = "nuPlan v1.1 (nuplan-devkit e924167)"
#: Chrysler Pacifica (nuplan-devkit ``vehicle_parameters.py``): rear axle -> box centre, length, width (m).
REAR_AXLE_TO_CENTER = 1.461
EGO_LENGTH = 5.176
EGO_WIDTH = 2.297
#: lidar_pc rate (Hz), output step (s), rows per output step.
LIDAR_HZ = 20
DT = 0.1
ROW_STEP = 2
#: Closed-loop extent around the tagged frame (s): nuPlan's ``[15.0, -3.0]``.
SCENARIO_OFFSET_S = 3.0
SCENARIO_DURATION_S = 15.0
#: Scenes dropped at each end of a log when discovering scenarios.
EDGE_SCENES = 2
LIDAR_CHANNEL = "MergedPointCloud"
#: A default crop radius around the ego's path (m): PLUTO's map radius.
MAP_RADIUS = 120.0
#: The loader registry's filter: one scenario per type every 15 s (the val14 / test14 threshold).
DEFAULT_FILTER = ScenarioFilter(timestamp_threshold_s=15.0)

#: Columns read from each table.
REQUIRED_COLUMNS: dict[str, tuple[str, ...]] = {
    "log": ("token", "map_version", "location"),
    "lidar": ("token", "channel"),
    "lidar_pc": ("token", "timestamp", "ego_pose_token", "lidar_token", "scene_token"),
    "ego_pose": ("token", "x", "y", "qw", "qx", "qy", "qz", "vx", "vy", "acceleration_x", "acceleration_y"),
    "lidar_box": ("token", "lidar_pc_token", "track_token", "x", "y", "yaw", "vx", "vy", "width", "length"),
    "track": ("token", "category_token"),
    "category": ("token", "name"),
    "scene": ("token", "name", "roadblock_ids"),
    "scenario_tag": ("lidar_pc_token", "type"),
    "traffic_light_status": ("lidar_pc_token", "lane_connector_id", "status"),
}

AGENT_CATEGORIES = {"vehicle": AgentType.VEHICLE, "pedestrian": AgentType.PEDESTRIAN, "bicycle": AgentType.BICYCLE}
STATIC_CATEGORIES = {
    "czone_sign": StaticObjectType.CZONE_SIGN,
    "barrier": StaticObjectType.BARRIER,
    "traffic_cone": StaticObjectType.TRAFFIC_CONE,
    "generic_object": StaticObjectType.GENERIC_OBJECT,
}
LIGHT_STATUS = {"green": TrafficLight.GREEN, "yellow": TrafficLight.YELLOW, "red": TrafficLight.RED}


# ---- pure decoding ------------------------------------------------------------------------------------------------


def quaternion_yaw(qw: np.ndarray, qx: np.ndarray, qy: np.ndarray, qz: np.ndarray) -> np.ndarray:
    """Yaw (rad) as pyquaternion's ``yaw_pitch_roll[0]``: ``atan2(2(qw qz - qx qy), 1 - 2(qy^2 + qz^2))``
    on the normalised quaternion (the devkit's form; the textbook ZYX has ``+ qx qy``)."""
    q = np.stack(np.broadcast_arrays(*(np.asarray(v, float) for v in (qw, qx, qy, qz))))
    w, x, y, z = q / np.linalg.norm(q, axis=0)
    return np.arctan2(2.0 * (w * z - x * y), 1.0 - 2.0 * (y * y + z * z))


def scenario_rows(num_rows: int, tag_row: int) -> np.ndarray:
    """``(T,)`` lidar_pc rows of the scenario of ``tag_row``: every 2nd row over ``[tag - 3 s, tag + 15 s]``,
    inclusive, cut to ``[0, num_rows)``."""
    before = int(round(SCENARIO_OFFSET_S * LIDAR_HZ))
    after = int(round(SCENARIO_DURATION_S * LIDAR_HZ))
    rows = np.arange(tag_row - before, tag_row + after + 1, ROW_STEP)
    return rows[(rows >= 0) & (rows < num_rows)]


def tokens_to_int(blobs: list, file: str, element: str) -> np.ndarray:
    """8-byte BLOB tokens -> ``(N,)`` uint64 (big-endian, so ``hex`` matches ``bytes.hex()``); errors name
    ``file`` and ``element`` (``table.column``). NULL gives 0."""
    bad = [i for i, b in enumerate(blobs) if b is not None and (not isinstance(b, bytes) or len(b) != 8)]
    if bad:
        b = blobs[bad[0]]
        raise DataFormatError(
            file, element, f"token {b!r} (row {bad[0]}) is not an 8-byte BLOB ({len(bad)} bad row(s))"
        )
    if not blobs:
        return np.zeros(0, np.uint64)
    raw = b"".join(b"\0" * 8 if b is None else b for b in blobs)
    return np.frombuffer(raw, ">u8").astype(np.uint64)


def token_hex(value: int) -> str:
    return int(value).to_bytes(8, "big").hex()


def _lookup(keys: np.ndarray, query: np.ndarray) -> np.ndarray:
    """Position of each ``query`` in ``keys`` (unique uint64), -1 where absent."""
    if len(keys) == 0:
        return np.full(len(query), -1, np.int64)
    order = np.argsort(keys)
    pos = np.clip(np.searchsorted(keys[order], query), 0, len(keys) - 1)
    return np.where(keys[order][pos] == query, order[pos], -1).astype(np.int64)


# ---- the log ------------------------------------------------------------------------------------------------------


def check_schema(con: sqlite3.Connection, file: str) -> None:
    """:class:`DataFormatError` naming the file and the ``table`` / ``table.column`` missing from the schema."""
    tables = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
    for table, cols in REQUIRED_COLUMNS.items():
        if table not in tables:
            raise DataFormatError(file, table, f"table missing ({SCHEMA_VERSION} log database)")
        present = {r[1] for r in con.execute(f'PRAGMA table_info("{table}")')}
        for col in cols:
            if col not in present:
                raise DataFormatError(file, f"{table}.{col}", f"column missing ({SCHEMA_VERSION} log database)")


def is_nuplan_db(path: str | Path) -> bool:
    """Whether ``path`` is an SQLite file with nuPlan's ``lidar_pc`` and ``ego_pose`` tables."""
    path = Path(path)
    if path.suffix != ".db" or not path.is_file():
        return False
    try:
        with open(path, "rb") as fh:
            if fh.read(16) != b"SQLite format 3\0":
                return False
        con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
        try:
            names = {r[0] for r in con.execute("SELECT name FROM sqlite_master WHERE type='table'")}
        finally:
            con.close()
    except (OSError, sqlite3.Error):
        return False
    return {"lidar_pc", "ego_pose"} <= names


@dataclass(frozen=True, eq=False)
class NuPlanLog:
    """The frame clock and ego poses of one log (world = UTM frame).

    Attributes:
        file: the ``.db``; log_name: its stem; map_name: ``log.map_version``.
        frame_token: ``(N,)`` uint64 lidar_pc tokens in time order; timestamp_us: ``(N,)`` int64.
        scene_of_frame: ``(N,)`` int64 row in :attr:`scene_token` of each frame.
        ego_xy: ``(N, 2)`` m rear axle; ego_yaw: ``(N,)`` rad; ego_velocity: ``(N, 2)`` m/s world frame.
        scene_token: ``(S,)`` uint64 scenes ordered by name; scene_roadblocks: their ``roadblock_ids`` text.
        tag_row: ``(K,)`` frame rows of the tags; tag_type: ``(K,)`` str.
    """

    file: str
    log_name: str
    map_name: str
    frame_token: np.ndarray
    timestamp_us: np.ndarray
    scene_of_frame: np.ndarray
    ego_xy: np.ndarray
    ego_yaw: np.ndarray
    ego_velocity: np.ndarray
    scene_token: np.ndarray
    scene_roadblocks: tuple[str, ...]
    tag_row: np.ndarray
    tag_type: np.ndarray

    def candidates(self, scenario_filter: ScenarioFilter | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(rows, types)`` of the scenarios kept: tagged frames outside the 2 first / 2 last scenes,
        one type per frame (``MAX`` among the allowed), then ``scenario_filter``."""
        f = scenario_filter or ScenarioFilter()
        if not f.accepts_log(self.log_name):
            return np.zeros(0, np.int64), np.zeros(0, object)
        rows, types = self.tag_row, self.tag_type
        if f.scenario_types is not None:
            allowed = np.isin(types, list(f.scenario_types))
            rows, types = rows[allowed], types[allowed]
        order = np.lexsort((types.astype(str), rows))  # per frame, the last is MAX(type)
        rows, types = rows[order], types[order]
        last = np.ones(len(rows), bool)
        last[:-1] = rows[1:] != rows[:-1]
        rows, types = rows[last], types[last]
        n_scenes = len(self.scene_token)
        scene = self.scene_of_frame[rows]
        inner = (scene >= EDGE_SCENES) & (scene < n_scenes - EDGE_SCENES)
        rows, types = rows[inner], types[inner]
        tokens = [token_hex(t) for t in self.frame_token[rows]]
        kept = f.select(tokens, types, self.timestamp_us[rows])
        return rows[kept].astype(np.int64), types[kept]


@contextmanager
def _connect(path: Path) -> Iterator[sqlite3.Connection]:
    """A read-only connection, closed on exit; a corrupt or truncated database is a :class:`DataFormatError`."""
    if not path.is_file():
        raise FileNotFoundError(f"nuPlan log '{path}' does not exist")
    con = sqlite3.connect(f"file:{path}?mode=ro", uri=True)
    try:
        yield con
    except sqlite3.DatabaseError as exc:
        raise DataFormatError(str(path), "sqlite", f"unreadable log database ({type(exc).__name__}: {exc})") from exc
    finally:
        con.close()


def read_log(path: str | Path) -> NuPlanLog:
    """Frame clock, ego poses, scenes and tags of a log database (see the module docstring)."""
    path = Path(path)
    file = str(path)
    with _connect(path) as con:
        check_schema(con, file)
        logs = con.execute("SELECT map_version FROM log").fetchall()
        if len(logs) != 1:
            raise DataFormatError(file, "log", f"expected 1 row, found {len(logs)}")
        frames = con.execute(
            "SELECT lp.token, lp.timestamp, lp.ego_pose_token, lp.scene_token FROM lidar_pc lp "
            "JOIN lidar l ON lp.lidar_token = l.token WHERE l.channel = ? ORDER BY lp.timestamp",
            (LIDAR_CHANNEL,),
        ).fetchall()
        if not frames:
            raise DataFormatError(file, "lidar_pc", f"no frame of the '{LIDAR_CHANNEL}' lidar")
        frame_token = tokens_to_int([r[0] for r in frames], file, "lidar_pc.token")
        ego_token = tokens_to_int([r[2] for r in frames], file, "lidar_pc.ego_pose_token")
        scene_tok = tokens_to_int([r[3] for r in frames], file, "lidar_pc.scene_token")
        ts = np.asarray([r[1] for r in frames], np.int64)
        poses = con.execute("SELECT token, x, y, qw, qx, qy, qz, vx, vy FROM ego_pose").fetchall()
        pose_tok = tokens_to_int([r[0] for r in poses], file, "ego_pose.token")
        vals = np.asarray([r[1:] for r in poses], float).reshape(-1, 8)
        row = _lookup(pose_tok, ego_token)
        if (row < 0).any():
            k = int(np.flatnonzero(row < 0)[0])
            raise DataFormatError(
                file,
                "lidar_pc.ego_pose_token",
                f"frame {token_hex(frame_token[k])} names an ego_pose that does not exist",
            )
        v = vals[row]
        yaw = quaternion_yaw(v[:, 2], v[:, 3], v[:, 4], v[:, 5])
        c, s = np.cos(yaw), np.sin(yaw)
        velocity = np.stack([c * v[:, 6] - s * v[:, 7], s * v[:, 6] + c * v[:, 7]], -1)
        scenes = con.execute("SELECT token, roadblock_ids FROM scene ORDER BY name").fetchall()
        scene_token = tokens_to_int([r[0] for r in scenes], file, "scene.token")
        scene_of_frame = _lookup(scene_token, scene_tok)
        tags = con.execute("SELECT lidar_pc_token, type FROM scenario_tag").fetchall()
        tag_tok = tokens_to_int([r[0] for r in tags], file, "scenario_tag.lidar_pc_token")
        tag_row = _lookup(frame_token, tag_tok)
        tag_type = np.asarray([str(r[1]) for r in tags], dtype=object)
        on_clock = tag_row >= 0
    return NuPlanLog(
        file=file,
        log_name=path.stem,
        map_name=str(logs[0][0]),
        frame_token=frame_token,
        timestamp_us=ts,
        scene_of_frame=scene_of_frame,
        ego_xy=v[:, :2].copy(),
        ego_yaw=yaw,
        ego_velocity=velocity,
        scene_token=scene_token,
        scene_roadblocks=tuple(str(r[1] or "") for r in scenes),
        tag_row=tag_row[on_clock],
        tag_type=tag_type[on_clock],
    )


def _in_frames(con: sqlite3.Connection, sql: str, tokens: np.ndarray) -> list:
    blobs = [int(t).to_bytes(8, "big") for t in tokens]
    marks = ",".join("?" * len(blobs))
    return con.execute(sql.format(marks=marks), blobs).fetchall()


def _translate_map(m: MapData, origin: np.ndarray) -> MapData:
    def tr(pl: Polylines) -> Polylines:
        return pl.with_points(pl.points - origin)

    return m.replace(
        centerlines=tr(m.centerlines),
        left_boundaries=tr(m.left_boundaries),
        right_boundaries=tr(m.right_boundaries),
        crosswalks=tr(m.crosswalks),
        drivable_areas=tr(m.drivable_areas),
        stop_lines=m.stop_lines - origin,
    )


def build_scene(
    nlog: NuPlanLog, tag_row: int, scenario_type: str, city: NuPlanMap, map_radius: float = MAP_RADIUS
) -> Scene:
    """The :class:`Scene` of the scenario tagged at frame ``tag_row`` (see the module docstring)."""
    file = nlog.file
    rows = scenario_rows(len(nlog.frame_token), tag_row)
    t = len(rows)
    cur = int(np.flatnonzero(rows == tag_row)[0])
    yaw = nlog.ego_yaw[rows]
    centre = nlog.ego_xy[rows] + REAR_AXLE_TO_CENTER * np.stack([np.cos(yaw), np.sin(yaw)], -1)
    origin = centre[cur].copy()
    with _connect(Path(file)) as con:
        boxes = _in_frames(
            con,
            "SELECT lb.lidar_pc_token, lb.track_token, lb.x, lb.y, lb.yaw, lb.vx, lb.vy, lb.length, lb.width, c.name "
            "FROM lidar_box lb JOIN track t ON lb.track_token = t.token JOIN category c ON t.category_token = c.token "
            "WHERE lb.lidar_pc_token IN ({marks})",
            nlog.frame_token[rows],
        )
        lights = _in_frames(
            con,
            "SELECT lidar_pc_token, lane_connector_id, status FROM traffic_light_status "
            "WHERE lidar_pc_token IN ({marks})",
            nlog.frame_token[rows],
        )
    frame = _lookup(nlog.frame_token[rows], tokens_to_int([b[0] for b in boxes], file, "lidar_box.lidar_pc_token"))
    track = tokens_to_int([b[1] for b in boxes], file, "lidar_box.track_token")
    vals = np.asarray([b[2:9] for b in boxes], float).reshape(-1, 7)
    cat = np.asarray([b[9] for b in boxes], dtype=object)
    unknown = ~np.isin(cat, list(AGENT_CATEGORIES) + list(STATIC_CATEGORIES))
    if unknown.any():
        raise DataFormatError(file, "category.name", f"unknown category '{cat[unknown][0]}'")
    is_agent = np.isin(cat, list(AGENT_CATEGORIES))

    # agents: one row per track token, one column per frame
    a_tr, a_fr, a_val, a_cat = track[is_agent], frame[is_agent], vals[is_agent], cat[is_agent]
    ids, agent = np.unique(a_tr, return_inverse=True)
    n = len(ids) + 1
    if len(a_tr) and len(np.unique(agent * t + a_fr)) != len(a_tr):
        raise DataFormatError(file, "lidar_box.track_token", "a track has two boxes in one frame")
    position = np.zeros((n, t, 2))
    heading, velocity = np.zeros((n, t)), np.zeros((n, t, 2))
    size, valid = np.ones((n, t, 2)), np.zeros((n, t), bool)
    r = agent + 1
    position[r, a_fr] = a_val[:, 0:2] - origin
    heading[r, a_fr] = a_val[:, 2]
    velocity[r, a_fr] = a_val[:, 3:5]
    size[r, a_fr] = a_val[:, 5:7]
    valid[r, a_fr] = True
    agent_type = np.full(n, AgentType.VEHICLE, np.int8)
    if len(a_cat):
        agent_type[r] = np.vectorize(AGENT_CATEGORIES.__getitem__, otypes=[np.int8])(a_cat)
    position[0], heading[0], velocity[0] = centre - origin, yaw, nlog.ego_velocity[rows]
    size[0] = (EGO_LENGTH, EGO_WIDTH)
    valid[0] = True
    heading = np.arctan2(np.sin(heading), np.cos(heading))
    tracks = AgentTracks(
        position=position,
        heading=heading,
        velocity=velocity,
        size=size,
        valid=valid,
        agent_type=agent_type,
        track_id=np.asarray(["ego"] + [token_hex(i) for i in ids]),
    )

    # map around the ego path, static objects at the tagged frame
    mapdata, kept = city.crop(centre, map_radius)
    s_mask = ~is_agent & (frame == cur)
    statics = StaticObjects(
        position=vals[s_mask, 0:2] - origin,
        heading=vals[s_mask, 2],
        size=vals[s_mask, 5:7],
        object_type=np.asarray([STATIC_CATEGORIES[c] for c in cat[s_mask]], np.int8).reshape(-1),
    )
    mapdata = _translate_map(mapdata, origin).replace(static_objects=statics)

    # traffic lights on connectors
    tl = np.full((mapdata.num_lanes, t), TrafficLight.UNKNOWN, np.int8)
    if lights:
        l_frame = _lookup(
            nlog.frame_token[rows], tokens_to_int([x[0] for x in lights], file, "traffic_light_status.lidar_pc_token")
        )
        l_fid = np.asarray([x[1] for x in lights], np.int64)
        names = np.asarray([str(x[2]).lower() for x in lights])
        foreign = ~np.isin(names, [*LIGHT_STATUS, "unknown"])
        if foreign.any():
            raise DataFormatError(
                file,
                "traffic_light_status.status",
                f"unknown status '{names[foreign][0]}' (expected green, yellow, red or unknown)",
            )
        status = np.asarray([LIGHT_STATUS.get(n, TrafficLight.UNKNOWN) for n in names.tolist()], np.int8)
        conn_fid = np.where(city.map.is_connector[kept], city.lane_fid[kept], -1)
        lane = _lookup(conn_fid.astype(np.uint64), l_fid.astype(np.uint64))
        ok = (lane >= 0) & (l_frame >= 0) & (l_fid >= 0)
        tl[lane[ok], l_frame[ok]] = status[ok]

    # mission route
    text = nlog.scene_roadblocks[nlog.scene_of_frame[tag_row]] if nlog.scene_of_frame[tag_row] >= 0 else ""
    try:
        route_ids = np.asarray([int(x) for x in text.split()], np.int64)
    except ValueError as exc:
        raise DataFormatError(file, "scene.roadblock_ids", f"not space-separated integers: {text[:80]!r}") from exc
    rb = city.roadblock_fid[kept]
    on = np.flatnonzero(np.isin(rb, route_ids))
    rank = _lookup(route_ids.astype(np.uint64), rb[on].astype(np.uint64)) if len(route_ids) else on
    route = on[np.lexsort((on, rank))].astype(np.int64)

    token = token_hex(nlog.frame_token[tag_row])
    scene = Scene(
        scene_id=token,
        source=SOURCE,
        dt=DT,
        timestamps=(np.arange(t) - cur) * DT,
        tracks=tracks,
        map=mapdata,
        traffic_lights=tl,
        expert_index=0,
        route_lanes=route,
        world_from_scene=np.asarray([*origin, 0.0]),
        source_file=file,
        tags=(str(scenario_type),),
    )
    check_kinematics(scene, file, "lidar_box.vx / vy (ego_pose.vx / vy)", "lidar_box.yaw (ego_pose.q*)")
    return scene


#: nuplan-devkit's environment variable naming the maps folder.
MAPS_ROOT_ENV = "NUPLAN_MAPS_ROOT"


def default_maps_root(db_path: str | Path) -> Path:
    """nuPlan's maps folder for a database: ``$NUPLAN_MAPS_ROOT`` where it is set (nuplan-devkit's variable),
    else the ``maps`` folder of nuPlan's layout (``<dataset>/maps`` beside ``<dataset>/nuplan-v1.1/...``), the
    first one found walking up from the database. ``FileNotFoundError`` if there is none."""
    env = os.environ.get(MAPS_ROOT_ENV)
    if env:
        if not Path(env).is_dir():
            raise FileNotFoundError(f"{MAPS_ROOT_ENV}={env} is not a folder (nuPlan's dataset/maps)")
        return Path(env)
    here = Path(db_path).resolve().parent
    for folder in (here, *here.parents):
        if (folder / "maps").is_dir():
            return folder / "maps"
    raise FileNotFoundError(
        f"no 'maps' folder above '{db_path}': set {MAPS_ROOT_ENV} or pass maps_root (nuPlan's dataset/maps)"
    )


def load_nuplan(
    path: str | Path,
    maps_root: str | Path | None = None,
    scenario_filter: ScenarioFilter | None = None,
    map_radius: float = MAP_RADIUS,
) -> Iterator[Scene]:
    """Scenes of the scenarios of one log database, lazily, in time order (see the module docstring).

    Args:
        path: the ``.db``.
        maps_root: nuPlan's maps folder (``nuplan-maps-v1.0.json`` and ``<map>/<version>/map.gpkg``);
            default: :func:`default_maps_root`.
        scenario_filter: which tagged frames (default: all).
        map_radius: crop radius around the ego path, m.
    """
    nlog = read_log(path)
    rows, types = nlog.candidates(scenario_filter)
    if len(rows) == 0:
        return
    root = default_maps_root(path) if maps_root is None else Path(maps_root)
    try:
        map_file = find_map_file(root, nlog.map_name)
    except FileNotFoundError as exc:  # the log's failure: name it, not only the map it looked for
        raise DataFormatError(str(path), "log.map_version", f"its map is missing: {exc}") from exc
    city = read_nuplan_map(map_file, nlog.map_name)
    for row, kind in zip(rows.tolist(), types.tolist(), strict=True):
        yield build_scene(nlog, row, kind, city, map_radius)
