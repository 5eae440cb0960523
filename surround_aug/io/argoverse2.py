"""Argoverse 2 motion forecasting (parquet + map JSON) -> :class:`~surround_aug.datatypes.Scene`.

A scenario is ``scenario_<id>.parquet`` with ``log_map_archive_<id>.json`` in the
same folder (the official layout: one folder per scenario). ``pyarrow`` comes with
the optional ``av2`` extra and is imported only when a file is read.

Mapping (also in docs/data.md, "Loading data"):

- The AV (``track_id == "AV"``) is the expert (``expert_index``).
- Frame: the city frame translated so the AV starts at the origin;
  ``world_from_scene = (x0, y0, 0)`` is the AV's step-0 position in the city frame.
- Steps: ``timestep`` 0..T-1 at 10 Hz (``dt = 0.1`` s; timestamps ``k * 0.1`` s).
- A row is a valid observation (the ``observed`` column only marks the history half).
- Object types (:data:`OBJECT_TYPES`), with sizes (length x width, m) since AV2 has none:
  vehicle and ``static`` (mostly parked vehicles, they still have tracks) -> VEHICLE 4.5 x 2.0,
  bus -> VEHICLE 12.0 x 2.5, motorcyclist -> VEHICLE 2.0 x 0.8, cyclist and riderless_bicycle
  -> BICYCLE 2.0 x 0.7, pedestrian -> PEDESTRIAN 0.5 x 0.5, ``background``/``unknown`` (small
  unclassified movers) -> PEDESTRIAN 1.0 x 1.0, so that they are obstacles but never
  candidate demonstrations. Another type is an error.
- Lane segments (all lane types) -> lanes: centerline and both boundaries as given;
  ``successors`` and ``predecessors`` -> ``successors``; ``left/right_neighbor_id`` ->
  neighbours when the neighbour drives the same way (centerline directions within 90 deg).
  References to lane segments outside the map archive (its crop) are not lanes of this map
  and are left out of the graph, counted and logged (INFO). ``is_intersection`` -> ``is_connector``. Speed limits are
  NaN (not in AV2), traffic lights UNKNOWN.
- ``drivable_areas`` -> ``map.drivable_areas`` (closing point dropped);
  ``pedestrian_crossings`` -> crosswalks: outline ``edge1`` then reversed ``edge2``.
"""

from __future__ import annotations

import json
import logging
import re
from pathlib import Path

import numpy as np

from surround_aug.datatypes import AgentTracks, AgentType, MapData, Polylines, Scene, TrafficLight
from surround_aug.errors import DataFormatError
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.io.kinematics import check_kinematics

log = logging.getLogger(__name__)

SOURCE = "argoverse2"
DT = 0.1
EGO_TRACK_ID = "AV"
#: AV2 object type -> (agent type, length m, width m).
OBJECT_TYPES: dict[str, tuple[AgentType, float, float]] = {
    "vehicle": (AgentType.VEHICLE, 4.5, 2.0),
    "static": (AgentType.VEHICLE, 4.5, 2.0),
    "bus": (AgentType.VEHICLE, 12.0, 2.5),
    "motorcyclist": (AgentType.VEHICLE, 2.0, 0.8),
    "cyclist": (AgentType.BICYCLE, 2.0, 0.7),
    "riderless_bicycle": (AgentType.BICYCLE, 2.0, 0.7),
    "pedestrian": (AgentType.PEDESTRIAN, 0.5, 0.5),
    "background": (AgentType.PEDESTRIAN, 1.0, 1.0),
    "unknown": (AgentType.PEDESTRIAN, 1.0, 1.0),
}
_COLUMNS = (
    "track_id",
    "object_type",
    "timestep",
    "position_x",
    "position_y",
    "heading",
    "velocity_x",
    "velocity_y",
    "scenario_id",
)
_SCENARIO = re.compile(r"^scenario_(.+)\.parquet$")
#: The name of an AV2 scenario file (``scenario_<id>.parquet``).
SCENARIO_NAME = _SCENARIO


def _pyarrow_parquet():
    try:
        import pyarrow.parquet as pq
    except ImportError as exc:  # pragma: no cover - depends on the environment
        raise ImportError("reading Argoverse 2 scenarios needs pyarrow: pip install 'surround-aug[av2]'") from exc
    return pq


def scenario_files(path: str | Path) -> tuple[Path, Path]:
    """``(scenario parquet, map json)`` of a scenario given by its folder or its parquet file."""
    path = Path(path)
    if path.is_dir():
        found = sorted(p for p in path.iterdir() if _SCENARIO.match(p.name))
        if len(found) != 1:
            raise DataFormatError(str(path), "scenario_*.parquet", f"expected one scenario file, found {len(found)}")
        path = found[0]
    m = _SCENARIO.match(path.name)
    if not m:
        raise DataFormatError(str(path), "file name", "expected 'scenario_<id>.parquet'")
    map_file = path.with_name(f"log_map_archive_{m.group(1)}.json")
    if not map_file.is_file():
        raise DataFormatError(str(path), map_file.name, "the scenario's map file is missing from its folder")
    return path, map_file


def is_argoverse2(path: str | Path) -> bool:
    """Whether ``path`` is an AV2 ``scenario_<id>.parquet`` with its map JSON beside it."""
    path = Path(path)
    m = _SCENARIO.match(path.name)
    return bool(m) and path.is_file() and path.with_name(f"log_map_archive_{m.group(1)}.json").is_file()


def is_argoverse2_map(path: str | Path) -> bool:
    """Whether ``path`` is a ``log_map_archive_<id>.json`` that belongs to a scenario parquet beside it."""
    path = Path(path)
    m = re.match(r"^log_map_archive_(.+)\.json$", path.name)
    return bool(m) and path.with_name(f"scenario_{m.group(1)}.parquet").is_file()


def load_argoverse2(path: str | Path) -> Scene:
    """Read one AV2 scenario (its folder or its ``scenario_<id>.parquet``) as a :class:`Scene`."""
    parquet, map_file = scenario_files(path)
    pq = _pyarrow_parquet()
    file = str(parquet)
    try:
        table = pq.read_table(parquet)
    except Exception as exc:  # pyarrow raises ArrowInvalid/OSError subclasses
        raise DataFormatError(file, "parquet", f"unreadable ({type(exc).__name__}: {exc})") from exc
    missing = [c for c in _COLUMNS if c not in table.column_names]
    if missing:
        raise DataFormatError(file, f"column {missing[0]}", f"missing (columns found: {table.column_names})")
    cols = {c: table.column(c).to_numpy(zero_copy_only=False) for c in _COLUMNS}
    try:
        with open(map_file, encoding="utf-8") as fh:
            raw_map = json.load(fh)
    except (OSError, ValueError) as exc:
        raise DataFormatError(str(map_file), "json", f"unreadable ({type(exc).__name__}: {exc})") from exc
    return scene_from_columns(cols, raw_map, file, str(map_file))


def scene_from_columns(cols: dict[str, np.ndarray], raw_map: dict, file: str, map_file: str) -> Scene:
    """Build the scene from the parquet columns (one row per track and step) and the parsed map JSON."""
    scenario_ids = np.unique(cols["scenario_id"].astype(str))
    if len(scenario_ids) != 1:
        raise DataFormatError(file, "column scenario_id", f"expected one scenario, found {len(scenario_ids)}")
    numeric = {}
    for c in ("timestep", "position_x", "position_y", "heading", "velocity_x", "velocity_y"):
        v = np.asarray(cols[c], float)
        if not np.isfinite(v).all():
            row = int(np.flatnonzero(~np.isfinite(v))[0])
            raise DataFormatError(file, f"column {c}", f"non-finite value in row {row}")
        numeric[c] = v
    step = numeric["timestep"].astype(np.int64)
    if (step < 0).any() or (step != numeric["timestep"]).any():
        raise DataFormatError(file, "column timestep", "must be non-negative integers")
    track_ids, agent = np.unique(cols["track_id"].astype(str), return_inverse=True)
    if EGO_TRACK_ID not in track_ids:
        raise DataFormatError(file, "column track_id", f"no '{EGO_TRACK_ID}' track (the ego)")
    types = cols["object_type"].astype(str)
    unknown = sorted(set(types.tolist()) - OBJECT_TYPES.keys())
    if unknown:
        raise DataFormatError(
            file, "column object_type", f"unsupported types {unknown} (supported: {sorted(OBJECT_TYPES)})"
        )
    a, t = len(track_ids), int(step.max()) + 1
    flat = agent * t + step
    if len(np.unique(flat)) != len(flat):
        raise DataFormatError(file, "column timestep", "a track has two rows at the same step")
    first_row = np.zeros(a, np.int64)
    first_row[agent[::-1]] = np.arange(len(agent))[::-1]  # a row of each track
    track_type = types[first_row]
    mixed = np.flatnonzero(track_type[agent] != types)
    if len(mixed):
        raise DataFormatError(file, "column object_type", f"track '{track_ids[agent[mixed[0]]]}' changes type")
    info = np.asarray([OBJECT_TYPES[k][0] for k in track_type], np.int8)
    dims = np.asarray([OBJECT_TYPES[k][1:] for k in track_type], float).reshape(a, 2)

    ego = int(np.flatnonzero(track_ids == EGO_TRACK_ID)[0])
    ego_rows = np.flatnonzero(agent == ego)
    origin_row = ego_rows[np.argmin(step[ego_rows])]
    origin = np.array([numeric["position_x"][origin_row], numeric["position_y"][origin_row]])

    position = np.zeros((a, t, 2))
    velocity = np.zeros((a, t, 2))
    heading = np.zeros((a, t))
    valid = np.zeros((a, t), bool)
    position[agent, step] = np.stack([numeric["position_x"], numeric["position_y"]], -1) - origin
    velocity[agent, step] = np.stack([numeric["velocity_x"], numeric["velocity_y"]], -1)
    heading[agent, step] = wrap_angle(numeric["heading"])
    valid[agent, step] = True
    tracks = AgentTracks(
        position=position,
        heading=heading,
        velocity=velocity,
        size=np.broadcast_to(dims[:, None, :], (a, t, 2)).copy(),
        valid=valid,
        agent_type=info,
        track_id=track_ids.astype(str),
    )
    map_data = map_from_json(raw_map, map_file, origin)
    scene = Scene(
        scene_id=str(scenario_ids[0]),
        source=SOURCE,
        dt=DT,
        timestamps=np.arange(t) * DT,
        tracks=tracks,
        map=map_data,
        traffic_lights=np.full((map_data.num_lanes, t), TrafficLight.UNKNOWN, np.int8),
        expert_index=ego,
        world_from_scene=np.array([origin[0], origin[1], 0.0]),
        source_file=file,
    )
    check_kinematics(scene, file, "velocity_x / velocity_y", "heading")
    return scene


def _xy(points, file: str, element: str, origin: np.ndarray) -> np.ndarray:
    """``(N, 2)`` from a list of ``{x, y, z}`` dicts, minus ``origin``."""
    try:
        out = np.asarray([(p["x"], p["y"]) for p in points], float).reshape(-1, 2)
    except (KeyError, TypeError, ValueError) as exc:
        msg = f"expected a list of {{x, y, z}} points ({type(exc).__name__}: {exc})"
        raise DataFormatError(file, element, msg) from exc
    if len(out) < 2:
        raise DataFormatError(file, element, f"{len(out)} point(s); at least 2 are needed")
    return out - origin


def _same_direction(a: np.ndarray, b: np.ndarray) -> bool:
    return float(np.dot(a[-1] - a[0], b[-1] - b[0])) > 0.0


def map_from_json(raw: dict, file: str, origin: np.ndarray) -> MapData:
    """:class:`MapData` from an AV2 ``log_map_archive`` JSON document, translated by ``-origin``."""
    try:
        segments = raw["lane_segments"]
    except (KeyError, TypeError) as exc:
        raise DataFormatError(file, "lane_segments", "missing") from exc
    ids = list(segments)
    index = {str(k): i for i, k in enumerate(ids)}
    centers, lefts, rights, connector = [], [], [], []
    for k in ids:
        seg = segments[k]
        where = f"lane_segments/{k}"
        try:
            centers.append(_xy(seg["centerline"], file, f"{where}/centerline", origin))
            lefts.append(_xy(seg["left_lane_boundary"], file, f"{where}/left_lane_boundary", origin))
            rights.append(_xy(seg["right_lane_boundary"], file, f"{where}/right_lane_boundary", origin))
        except KeyError as exc:
            raise DataFormatError(file, f"{where}/{exc.args[0]}", "missing") from exc
        connector.append(bool(seg.get("is_intersection", False)))
    succ, left_n, right_n = [], [], []
    outside = 0  # references to lane segments beyond this local map archive: counted and logged
    for i, k in enumerate(ids):
        seg = segments[k]
        nexts, prevs = [str(s) for s in seg.get("successors") or ()], [str(p) for p in seg.get("predecessors") or ()]
        succ += [(i, index[s]) for s in nexts if s in index]
        succ += [(index[p], i) for p in prevs if p in index]
        outside += sum(s not in index for s in nexts + prevs)
        for key, out in (("left_neighbor_id", left_n), ("right_neighbor_id", right_n)):
            ref = seg.get(key)
            outside += ref is not None and str(ref) not in index
            j = index.get(str(ref))
            if j is not None and _same_direction(centers[i], centers[j]):
                out.append((i, j))

    if outside:
        log.info("'%s': %d lane reference(s) to segments outside the map archive left out", file, outside)

    def edges(pairs):
        return np.unique(np.asarray(pairs, np.int64).reshape(-1, 2), axis=0)

    areas = []
    for k, area in (raw.get("drivable_areas") or {}).items():
        pts = _xy(area.get("area_boundary", []), file, f"drivable_areas/{k}/area_boundary", origin)
        if len(pts) > 2 and np.allclose(pts[0], pts[-1]):
            pts = pts[:-1]
        areas.append(pts)
    crossings = []
    for k, cw in (raw.get("pedestrian_crossings") or {}).items():
        e1 = _xy(cw.get("edge1", []), file, f"pedestrian_crossings/{k}/edge1", origin)
        e2 = _xy(cw.get("edge2", []), file, f"pedestrian_crossings/{k}/edge2", origin)
        crossings.append(np.concatenate([e1, e2[::-1]]))
    n = len(ids)
    return MapData(
        lane_ids=np.asarray([str(k) for k in ids], dtype=str),
        centerlines=Polylines.from_list(centers),
        left_boundaries=Polylines.from_list(lefts),
        right_boundaries=Polylines.from_list(rights),
        successors=edges(succ),
        left_neighbors=edges(left_n),
        right_neighbors=edges(right_n),
        is_connector=np.asarray(connector, bool).reshape(n),
        speed_limit=np.full(n, np.nan),
        crosswalks=Polylines.from_list(crossings),
        drivable_areas=Polylines.from_list(areas),
    )
