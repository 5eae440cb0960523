"""PLUTO feature cache <-> :class:`~surround_aug.datatypes.Sample`, both ways, without nuPlan or PLUTO code.

Layout (``NUPLAN_SCHEMA.md`` §4, PLUTO ``b9964b6``): ``<cache>/<log>/<type>/<token>/feature.gz`` holds
``gzip(pickle({"data": ...}))`` of numpy objects only, already normalised to the ego frame (origin = the
ego's rear axle at the current step, x along its heading); ``trajectory.gz`` beside it holds
``{"data": float32 (8, 3)}``, the ego's rear-axle (x, y, heading) at 1..8 s.

Reading (:func:`feature_to_sample`, :class:`PlutoCacheDataset`): the Sample is in that ego frame and its
``scene_from_sample`` is the global (UTM) rear-axle pose ``(origin, angle)``, so the frame travels with it.
Row 0 is the ego, moved from the rear axle to the box centre (+1.461 m along its heading); headings are
wrapped; shapes (width, length) become sizes (length, width); the ego's category 0 becomes VEHICLE. Map
polygons become lanes (type 0), connectors (1) and crosswalks (2): each polyline is the 20 segment starts
plus the last end; lane ids are ``"<road block id>:<polygon>"``; successors are rebuilt geometrically (end
within 0.5 m of a start, heading within 60°), left/right neighbours from shared boundaries in one road
block. ``polygon_on_route`` gives ``route_lanes``; ``polygon_tl_status`` is the current step's light
(other steps UNKNOWN); speed limits without ``has_speed_limit`` are NaN. Reference lines and ``causal``
are not read: the featurizer rebuilds them.

Writing (:func:`sample_to_feature`, :func:`write_entry`): the same keys, dtypes and shapes as PLUTO's
table, numpy-1-loadable (global names ``numpy._core`` rewritten to ``numpy.core``; protocol 4). Map
polygons, static objects and the cost map follow PLUTO's rules; reference lines come from
``planners.features.reference_lines`` (imported when writing). ``causal`` is a simplified version: the
leading agent is the nearest one ahead within 1.5 m laterally, ``interaction_label`` is 0 (none),
``free_path_points`` is empty, ``ego_care_red_light_mask`` marks red on-route polygons. The ego keeps its
own size (PLUTO always writes the Pacifica's).
"""

from __future__ import annotations

import gzip
import hashlib
import io
import logging
import os
import pickle
import zlib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
import shapely
from torch.utils.data import Dataset

from surround_aug.datatypes import (
    AgentTracks,
    AgentType,
    MapData,
    PolygonType,
    Polylines,
    Provenance,
    Sample,
    SampleWindow,
    Scene,
    StaticObjects,
    TrafficLight,
)
from surround_aug.errors import DataFormatError
from surround_aug.geometry.boxes import box_corners
from surround_aug.geometry.se2 import compose, wrap_angle
from surround_aug.io.kinematics import check_kinematics
from surround_aug.io.scenario_filter import ScenarioFilter
from surround_aug.reframe import recenter_on, reframe

log = logging.getLogger(__name__)

SOURCE = "pluto_cache"
FEATURE_FILE = "feature.gz"
TRAJECTORY_FILE = "trajectory.gz"
#: Pacifica rear axle -> box centre (m).
REAR_AXLE_TO_CENTER = 1.461
DT = 0.1
WINDOW = SampleWindow(21, 80)
#: Map polygons: points per polyline (segment starts), half side of the valid square (m).
POLYGON_POINTS = 20
MAP_RADIUS = 120.0
MAX_AGENTS = 48
#: Cost map: pixels per side, m per pixel.
COST_MAP_SIZE = 600
COST_MAP_RESOLUTION = 0.2
#: Geometric lane graph from polygons: end-to-start gap (m), heading difference (rad), boundary gap (m).
SUCCESSOR_GAP = 0.5
SUCCESSOR_HEADING = np.radians(60.0)
NEIGHBOR_GAP = 0.5
#: Leading agent: lateral half width of the corridor ahead (m).
LEADING_CORRIDOR = 1.5

_SIDES = np.array([0, 1, 2], np.int8)


# ---- pickle I/O ---------------------------------------------------------------------------------------------------


class _Numpy1Pickler(pickle._Pickler):
    """Writes ``numpy._core.*`` globals as ``numpy.core.*`` so numpy 1.x can load the file."""

    def save_global(self, obj, name=None):
        name = name or getattr(obj, "__qualname__", None) or obj.__name__
        module = pickle.whichmodule(obj, name)
        if module.startswith("numpy._core"):
            self.save(module.replace("numpy._core", "numpy.core", 1))
            self.save(name)
            self.write(pickle.STACK_GLOBAL)
            self.memoize(obj)
            return
        super().save_global(obj, name)


def dumps_numpy1(obj: Any) -> bytes:
    """Protocol-4 pickle of ``obj`` with numpy-1 module names."""
    buf = io.BytesIO()
    _Numpy1Pickler(buf, protocol=4).dump(obj)
    return buf.getvalue()


#: The only globals a PLUTO cache may name: what pickling numpy arrays, dtypes and scalars emits (numpy 1 and 2
#: module names; protocol 2 writes bytes through ``_codecs.encode``, protocol 5 arrays through ``_frombuffer``) and
#: builtin containers. Exact (module, name) pairs: a module prefix such as ``numpy.`` would admit gadgets like
#: ``numpy.lib._npyio_impl`` + ``os.system`` (a dotted name reaches ``os`` through the module) or
#: ``numpy.testing._private.utils`` + ``runstring`` (``exec``).
SAFE_GLOBALS = frozenset(
    {("builtins", name) for name in ("dict", "list", "tuple", "bool", "float", "int", "complex", "set")}
    | {("_codecs", "encode"), ("numpy", "ndarray"), ("numpy", "dtype")}
    | {
        (f"numpy.{core}.{module}", name)
        for core in ("core", "_core")
        for module, name in (("multiarray", "_reconstruct"), ("multiarray", "scalar"), ("numeric", "_frombuffer"))
    }
)


class _NumpyUnpickler(pickle.Unpickler):
    """Only the :data:`SAFE_GLOBALS` (the cache holds numpy arrays in builtin containers); numpy-1 names mapped to 2."""

    def __init__(self, fh, file: str) -> None:
        super().__init__(fh)
        self.file = file

    def find_class(self, module, name):
        if (module, name) not in SAFE_GLOBALS:
            raise DataFormatError(
                self.file, "pickle", f"refusing global {module}.{name}: a PLUTO cache holds numpy arrays only"
            )
        if module.startswith("numpy.core.") and int(np.__version__.split(".")[0]) >= 2:
            module = "numpy._core" + module[len("numpy.core") :]
        return super().find_class(module, name)


def read_gz_pickle(path: str | Path) -> dict:
    """``pickle.load(gzip)`` of a cache file, numpy objects only; the ``data`` dict."""
    file = str(path)
    try:
        with gzip.open(path, "rb") as fh:
            obj = _NumpyUnpickler(fh, file).load()
    except (OSError, EOFError, zlib.error, pickle.UnpicklingError) as exc:
        raise DataFormatError(file, "gzip/pickle", f"unreadable: {exc}") from exc
    if not isinstance(obj, dict) or "data" not in obj:
        raise DataFormatError(file, "data", "expected a pickled dict {'data': ...}")
    return obj["data"]


def _write_gz(path: Path, obj: dict) -> None:
    with gzip.open(path, "wb", compresslevel=1) as fh:
        fh.write(dumps_numpy1(obj))


# ---- reading --------------------------------------------------------------------------------------------------


def _get(data: dict, key: str, file: str) -> np.ndarray:
    node = data
    for part in key.split("."):
        if not isinstance(node, dict) or part not in node:
            raise DataFormatError(file, key, "key missing from the PLUTO feature")
        node = node[part]
    return node


def _closed_polylines(pos: np.ndarray, vec: np.ndarray) -> np.ndarray:
    """``(..., P + 1, 2)`` points from segment starts ``(..., P, 2)`` and vectors."""
    return np.concatenate([pos, pos[..., -1:, :] + vec[..., -1:, :]], -2)


def _lane_graph(center: np.ndarray, left: np.ndarray, right: np.ndarray, block: np.ndarray):
    """Successor, left- and right-neighbour pairs of lanes ``(N, K, 2)`` (geometric, see the module docstring)."""
    end, start = center[:, -1], center[:, 0]
    h_end = np.arctan2(*(center[:, -1] - center[:, -2])[:, ::-1].T)
    h_start = np.arctan2(*(center[:, 1] - center[:, 0])[:, ::-1].T)
    gap = np.linalg.norm(end[:, None] - start[None], axis=-1)
    turn = np.abs(wrap_angle(h_start[None] - h_end[:, None]))
    succ = (gap < SUCCESSOR_GAP) & (turn < SUCCESSOR_HEADING)
    np.fill_diagonal(succ, False)
    shared = np.linalg.norm(left[:, None] - right[None], axis=-1).mean(-1) < NEIGHBOR_GAP  # i's left = j's right
    shared &= block[:, None] == block[None]
    np.fill_diagonal(shared, False)
    li, lj = np.nonzero(shared)

    def pairs(a, b):
        return np.stack([a, b], 1).astype(np.int64).reshape(-1, 2)

    return pairs(*np.nonzero(succ)), pairs(li, lj), pairs(lj, li)


def feature_to_sample(data: dict, token: str = "", scenario_type: str = "", file: str = "") -> Sample:
    """A PLUTO ``data`` dict (§4.2 keys) -> :class:`Sample` in the cache's ego frame (see the module docstring)."""
    g = lambda k: _get(data, k, file)  # noqa: E731
    pos, head, vel = (
        np.asarray(g("agent.position"), float),
        np.asarray(g("agent.heading"), float),
        np.asarray(g("agent.velocity"), float),
    )
    shape, valid = np.asarray(g("agent.shape"), float), np.asarray(g("agent.valid_mask"), bool)
    cat = np.asarray(g("agent.category")).astype(np.int8)
    a, t = valid.shape
    if pos.shape != (a, t, 2) or t != WINDOW.num_steps:
        raise DataFormatError(file, "agent.position", f"expected (A, {WINDOW.num_steps}, 2), got {pos.shape}")
    head = np.where(valid, wrap_angle(head), 0.0)
    pos = pos.copy()
    pos[0] += REAR_AXLE_TO_CENTER * np.stack([np.cos(head[0]), np.sin(head[0])], -1) * valid[0][:, None]
    size = shape[..., ::-1].copy()
    cat[cat == AgentType.EGO] = AgentType.VEHICLE
    tracks = AgentTracks(
        position=pos,
        heading=head,
        velocity=vel,
        size=size,
        valid=valid,
        agent_type=cat,
        track_id=np.asarray(["ego"] + [f"agent{i}" for i in range(1, a)]),
    )
    # map
    ppos, pvec = np.asarray(g("map.point_position"), float), np.asarray(g("map.point_vector"), float)
    ptype = np.asarray(g("map.polygon_type")).astype(np.int64)
    pts = _closed_polylines(ppos, pvec)  # (M, 3, P + 1, 2)
    lanes = np.flatnonzero(ptype != PolygonType.CROSSWALK)
    walks = np.flatnonzero(ptype == PolygonType.CROSSWALK)
    block = np.asarray(g("map.polygon_road_block_id")).astype(np.int64)
    speed = np.asarray(g("map.polygon_speed_limit"), float)
    has_speed = np.asarray(g("map.polygon_has_speed_limit"), bool)
    center, left, right = pts[lanes, 0], pts[lanes, 1], pts[lanes, 2]
    succ, left_nb, right_nb = _lane_graph(center, left, right, block[lanes])
    limit = np.where(has_speed[lanes] & (speed[lanes] > 0), speed[lanes], np.nan)
    statics = StaticObjects(
        position=np.asarray(g("static_objects.position"), float).reshape(-1, 2),
        heading=np.asarray(g("static_objects.heading"), float).reshape(-1),
        size=np.asarray(g("static_objects.shape"), float).reshape(-1, 2)[:, ::-1].copy(),
        object_type=np.asarray(g("static_objects.category")).astype(np.int8).reshape(-1),
    )
    k = pts.shape[2]
    mapdata = MapData(
        lane_ids=np.asarray([f"{b}:{m}" for b, m in zip(block[lanes].tolist(), lanes.tolist(), strict=True)]),
        centerlines=Polylines(center.reshape(-1, 2), np.arange(len(lanes) + 1, dtype=np.int64) * k),
        left_boundaries=Polylines(left.reshape(-1, 2), np.arange(len(lanes) + 1, dtype=np.int64) * k),
        right_boundaries=Polylines(right.reshape(-1, 2), np.arange(len(lanes) + 1, dtype=np.int64) * k),
        successors=succ,
        left_neighbors=left_nb,
        right_neighbors=right_nb,
        is_connector=ptype[lanes] == PolygonType.LANE_CONNECTOR,
        speed_limit=limit,
        crosswalks=Polylines(
            np.concatenate([pts[walks, 1], pts[walks, 2, ::-1]], 1).reshape(-1, 2),
            np.arange(len(walks) + 1, dtype=np.int64) * 2 * k,
        ),
        static_objects=statics,
    )
    lights = np.full((len(lanes), t), TrafficLight.UNKNOWN, np.int8)
    lights[:, WINDOW.current] = np.asarray(g("map.polygon_tl_status")).astype(np.int8)[lanes]
    route = np.flatnonzero(np.asarray(g("map.polygon_on_route"), bool)[lanes]).astype(np.int64)
    origin, angle = np.asarray(g("origin"), float), float(g("angle"))
    sid = token or "pluto"
    tracks.validate(sid, file or None)
    mapdata.validate(sid, file or None)
    return Sample(
        tracks=tracks,
        map=mapdata,
        traffic_lights=lights,
        route_lanes=route,
        dt=DT,
        window=WINDOW,
        provenance=Provenance(scene_id=sid, current_step=WINDOW.current, expert_track_id="ego", ego_track_id="ego"),
        scene_from_sample=np.asarray([origin[0], origin[1], angle]),
        expert_row=0,
        source=SOURCE,
        tags=(scenario_type,) if scenario_type else (),
    )


def _entry_names(path: Path) -> tuple[str, str, str]:
    """``(log, type, token)`` of ``<log>/<type>/<token>/feature.gz``."""
    return path.parent.parent.parent.name, path.parent.parent.name, path.parent.name


def read_entry(path: str | Path) -> Sample:
    """The Sample of one ``feature.gz``."""
    path = Path(path)
    _, kind, token = _entry_names(path)
    return feature_to_sample(read_gz_pickle(path), token, kind, str(path))


def is_pluto_feature(path: str | Path) -> bool:
    return Path(path).name == FEATURE_FILE


def is_pluto_trajectory(path: str | Path) -> bool:
    return Path(path).name == TRAJECTORY_FILE and (Path(path).parent / FEATURE_FILE).is_file()


def sample_to_scene(sample: Sample, file: str = "") -> Scene:
    """The one-window :class:`Scene` of a cache sample (for ``inspect`` and the file loaders); its frame is the
    sample's, ``world_from_scene`` its global pose."""
    t = sample.tracks.num_steps
    return Scene(
        scene_id=sample.provenance.scene_id,
        source=SOURCE,
        dt=sample.dt,
        timestamps=(np.arange(t) - sample.current) * sample.dt,
        tracks=sample.tracks,
        map=sample.map,
        traffic_lights=sample.traffic_lights,
        expert_index=0,
        route_lanes=sample.route_lanes,
        world_from_scene=sample.scene_from_sample.copy(),
        source_file=file,
        tags=sample.tags,
    )


def load_pluto_scene(path: str | Path) -> Scene:
    """The one-window scene of a ``feature.gz`` (see :func:`sample_to_scene`), its units checked
    (:func:`~surround_aug.io.kinematics.check_kinematics`)."""
    scene = sample_to_scene(read_entry(path), str(path))
    check_kinematics(scene, str(path), "agent.velocity", "agent.heading")
    return scene


class PlutoCacheDataset(Dataset):
    """Map-style dataset of the Samples of a PLUTO cache (one per ``feature.gz``), read lazily.

    Entries are found as PLUTO does without the DB: folders holding both ``feature.gz`` and
    ``trajectory.gz``; a ``feature.gz`` without its ``trajectory.gz`` is skipped, counted in
    :attr:`skipped` and logged. ``scenario_filter`` selects by type (folder), token and log name.
    """

    def __init__(self, root: str | os.PathLike, scenario_filter: ScenarioFilter | None = None) -> None:
        self.root = Path(root)
        if not self.root.is_dir():
            raise FileNotFoundError(f"PLUTO cache '{self.root}' is not a folder")
        f = scenario_filter or ScenarioFilter()
        paths, self.skipped = [], 0
        for p in sorted(self.root.rglob(FEATURE_FILE)):
            if not (p.parent / TRAJECTORY_FILE).is_file():
                self.skipped += 1
                continue
            log_name, kind, token = _entry_names(p)
            if not f.accepts_log(log_name):
                continue
            if f.scenario_types is not None and kind not in f.scenario_types:
                continue
            if f.scenario_tokens is not None and token not in f.scenario_tokens:
                continue
            paths.append(p)
        if self.skipped:
            log.warning("%s: skipped %d feature.gz without a trajectory.gz", self.root, self.skipped)
        self.paths = paths

    def __len__(self) -> int:
        return len(self.paths)

    def __getitem__(self, index: int) -> Sample:
        return read_entry(self.paths[int(index)])

    def scene_id_of(self, index: int) -> str:
        return self.paths[int(index)].parent.name

    def fingerprint(self) -> str:
        """Hash of the entries (relative path, mtime, size), 16 hex digits."""
        h = hashlib.sha256(b"pluto_cache")
        for p in self.paths:
            st = p.stat()
            h.update(f"{p.relative_to(self.root)}|{st.st_mtime_ns}|{st.st_size}".encode())
        return h.hexdigest()[:16]


# ---- writing --------------------------------------------------------------------------------------------------


def resample_polylines(pl: Polylines, num_points: int) -> np.ndarray:
    """``(N, num_points, 2)`` evenly spaced by arc length along each polyline (vectorized over all points)."""
    n = len(pl)
    if n == 0:
        return np.zeros((0, num_points, 2))
    pts, off = pl.points, pl.offsets
    seg = np.linalg.norm(np.diff(pts, axis=0), axis=-1)
    seg[off[1:-1] - 1] = 0.0  # no segment between polylines
    arc = np.concatenate([[0.0], np.cumsum(seg)])
    start, stop = arc[off[:-1]], arc[off[1:] - 1]
    target = start[:, None] + (stop - start)[:, None] * np.linspace(0.0, 1.0, num_points)[None]
    idx = np.searchsorted(arc, target, side="right")
    idx = np.clip(idx, off[:-1, None] + 1, off[1:, None] - 1)
    a0, a1 = arc[idx - 1], arc[idx]
    w = np.where(a1 > a0, (target - a0) / np.where(a1 > a0, a1 - a0, 1.0), 0.0)[..., None]
    return pts[idx - 1] * (1.0 - w) + pts[idx] * w


def _road_block_ids(lane_ids: np.ndarray) -> np.ndarray:
    """int32 road block of each lane: the prefix of ``"<block>:<lane>"`` ids, a numeric id itself, else 0."""
    out = []
    for lid in lane_ids.tolist():
        head = str(lid).split(":")[0]
        out.append(int(head) if head.lstrip("-").isdigit() else 0)
    return np.asarray(out, np.int64).clip(-(2**31), 2**31 - 1).astype(np.int32)


def _crosswalk_edges(outlines: Polylines, num_points: int) -> np.ndarray:
    """``(C, 3, num_points, 2)``: midline and the two long edges of each outline's minimum rotated rectangle."""
    c = len(outlines)
    if c == 0:
        return np.zeros((0, 3, num_points, 2))
    rect = shapely.minimum_rotated_rectangle(shapely.polygons([np.asarray(o) for o in outlines]))
    corners = shapely.get_coordinates(shapely.get_exterior_ring(rect)).reshape(c, 5, 2)[:, :4]
    long01 = (
        np.linalg.norm(corners[:, 1] - corners[:, 0], axis=-1) >= np.linalg.norm(corners[:, 2] - corners[:, 1], axis=-1)
    )[:, None, None]
    a = np.where(long01, corners[:, [0, 1]], corners[:, [1, 2]])
    b = np.where(long01, corners[:, [3, 2]], corners[:, [0, 3]])
    s = np.linspace(0.0, 1.0, num_points)[None, :, None]
    edge = lambda e: e[:, :1] * (1 - s) + e[:, 1:] * s  # noqa: E731
    return np.stack([edge(0.5 * (a + b)), edge(a), edge(b)], 1)


def _polygon_features(sample: Sample) -> dict[str, np.ndarray]:
    """PLUTO's ``map`` group for a sample in the rear-axle ego frame."""
    m, cur = sample.map, sample.current
    k = POLYGON_POINTS + 1
    lane_pts = np.stack([resample_polylines(pl, k) for pl in (m.centerlines, m.left_boundaries, m.right_boundaries)], 1)
    walk_pts = _crosswalk_edges(m.crosswalks, k)
    pts = np.concatenate([lane_pts.reshape(-1, 3, k, 2), walk_pts])
    n_l, n_c = m.num_lanes, len(walk_pts)
    ptype = np.concatenate(
        [np.where(m.is_connector, PolygonType.LANE_CONNECTOR, PolygonType.LANE), np.full(n_c, PolygonType.CROSSWALK)]
    ).astype(np.int8)
    on_route = np.concatenate([np.isin(np.arange(n_l), sample.route_lanes), np.zeros(n_c, bool)])
    tl = np.concatenate([sample.traffic_lights[:, cur], np.full(n_c, TrafficLight.UNKNOWN)]).astype(np.int8)
    limit = np.concatenate([m.speed_limit, np.full(n_c, np.nan)])
    block = np.concatenate([_road_block_ids(m.lane_ids), np.zeros(n_c, np.int32)]).astype(np.int32)
    pos, vec = pts[:, :, :-1], np.diff(pts, axis=2)
    orient = np.arctan2(vec[..., 1], vec[..., 0])
    valid = (np.abs(pos[:, 0]) < MAP_RADIUS).all(-1)
    keep = valid.any(-1)
    mid = POLYGON_POINTS // 2
    out = {
        "point_position": pos,
        "point_vector": vec,
        "point_orientation": orient,
        "point_side": np.tile(_SIDES, (len(pts), 1)),
        "polygon_center": np.concatenate([pos[:, 0, mid], orient[:, 0, mid, None]], -1),
        "polygon_position": pos[:, 0, 0],
        "polygon_orientation": orient[:, 0, 0],
        "polygon_type": ptype,
        "polygon_on_route": on_route,
        "polygon_tl_status": tl,
        "polygon_speed_limit": np.where(np.isfinite(limit), limit, 0.0),
        "polygon_has_speed_limit": np.isfinite(limit),
        "polygon_road_block_id": block,
        "valid_mask": valid,
    }
    return {key: np.ascontiguousarray(v[keep]) for key, v in out.items()}


def _cost_map(m: MapData) -> np.ndarray:
    """``(600, 600, 1)`` float16 signed distance (m, + inside) to the drivable-area edge; row = 300 - y / 0.2."""
    from scipy.ndimage import distance_transform_edt

    half = COST_MAP_SIZE // 2
    ij = np.arange(COST_MAP_SIZE)
    x = (ij - half) * COST_MAP_RESOLUTION
    y = (half - ij) * COST_MAP_RESOLUTION
    xx, yy = np.meshgrid(x, y)
    inside = (
        m.drivable_mask(np.stack([xx, yy], -1))
        if m.num_lanes or len(m.drivable_areas)
        else np.zeros((COST_MAP_SIZE, COST_MAP_SIZE), bool)
    )
    sdf = (distance_transform_edt(inside) - distance_transform_edt(~inside)) * COST_MAP_RESOLUTION
    return sdf.astype(np.float16)[..., None]


def sample_to_feature(sample: Sample, max_agents: int = MAX_AGENTS) -> tuple[dict, np.ndarray]:
    """A Sample (any frame; row 0 = ego) -> ``(PLUTO data dict, trajectory (8, 3) float32)`` (module docstring).

    Raises ``ValueError`` naming the scene when no reference line can be built (PLUTO asserts on load).
    """
    from planners.features.ragged import project_on_lines
    from planners.features.reference_lines import build_reference_lines
    from planners.features.types import PlutoFeatureConfig
    from surround_aug.ego_state import ego_current_state

    cur, fut = sample.current, sample.window.future_steps
    centred = recenter_on(sample, 0)  # ego box centre at the origin
    rear = np.array([-REAR_AXLE_TO_CENTER, 0.0, 0.0])
    world = compose(centred.scene_from_sample, rear)
    s = reframe(centred, np.array([REAR_AXLE_TO_CENTER, 0.0, 0.0]))
    tr = s.tracks
    # agents: ego + the nearest present now
    present = np.flatnonzero(tr.valid[1:, cur]) + 1
    dist = np.linalg.norm(tr.position[present, cur] - tr.position[0, cur], axis=-1)
    order = np.concatenate([[0], present[np.argsort(dist, kind="stable")[:max_agents]]]).astype(np.int64)
    valid = tr.valid[order]
    pos = tr.position[order].copy()
    head = tr.heading[order].copy()
    pos[0] -= REAR_AXLE_TO_CENTER * np.stack([np.cos(head[0]), np.sin(head[0])], -1)
    v3 = valid[..., None]
    pos, head = np.where(v3, pos, 0.0), np.where(valid, head, 0.0)
    vel = np.where(v3, tr.velocity[order], 0.0)
    shape = np.where(v3, tr.size[order][..., ::-1], 0.0)
    cat = tr.agent_type[order].astype(np.int8)
    cat[cat == AgentType.EGO] = AgentType.VEHICLE
    cat[0] = AgentType.EGO
    ok_t = valid[:, cur + 1 :]
    target = np.concatenate(
        [pos[:, cur + 1 :] - pos[:, cur : cur + 1], (head[:, cur + 1 :] - head[:, cur : cur + 1])[..., None]], -1
    )
    target = np.where(ok_t[..., None], target, 0.0)
    state = ego_current_state(tr, 0, cur, s.dt)
    state[0:3] = 0.0
    # map, static objects
    polys = _polygon_features(s)
    objs = s.map.static_objects
    centre = np.array([REAR_AXLE_TO_CENTER, 0.0])
    near = np.linalg.norm(objs.position - centre, axis=-1) <= MAP_RADIUS
    if near.any():
        corners = box_corners(objs.position[near], objs.heading[near], objs.size[near, 0], objs.size[near, 1])
        probe = np.concatenate([corners, objs.position[near, None]], 1)
        near[np.flatnonzero(near)] = s.map.drivable_mask(probe).any(-1)
    # reference lines and the ego's GT projection on them
    cfg = PlutoFeatureConfig()
    lines = build_reference_lines(s.map, s.route_lanes, cfg)
    if len(lines) == 0 or not lines.valid.any():
        raise ValueError(f"scene '{sample.provenance.scene_id}': no reference line for the ego, PLUTO would reject it")
    lvec = np.zeros_like(lines.position)
    lvec[:, :-1] = np.diff(lines.position, axis=1)
    lvec = np.where(lines.valid[..., None], lvec, 0.0)
    lorient = np.where(lines.valid, np.arctan2(lvec[..., 1], lvec[..., 0]), 0.0)
    gt_steps = cur + np.arange(1, 9) * int(round(1.0 / s.dt))
    gt_steps = np.minimum(gt_steps, tr.num_steps - 1)
    arc, lateral = project_on_lines(pos[0, gt_steps], lines.position, lines.valid)
    projection = np.where(np.isfinite(np.stack([arc, lateral], -1)), np.stack([arc, lateral], -1), 0.0)
    # simplified causal labels
    ahead = (pos[1:, cur, 0] > 0) & (np.abs(pos[1:, cur, 1]) < LEADING_CORRIDOR) & valid[1:, cur]
    leading = np.zeros(len(order), bool)
    lead_dist = np.zeros(len(order))
    if ahead.any():
        j = 1 + int(np.argmin(np.where(ahead, pos[1:, cur, 0], np.inf)))
        leading[j], lead_dist[j] = True, float(np.linalg.norm(pos[j, cur]))
    red_route = polys["polygon_on_route"] & (polys["polygon_tl_status"] == TrafficLight.RED)
    data = {
        "current_state": state.astype(np.float64),
        "origin": np.asarray(world[:2], np.float64),
        "angle": np.float64(world[2]),
        "agent": {
            "position": pos,
            "heading": head,
            "velocity": vel,
            "shape": shape,
            "category": cat,
            "valid_mask": valid.copy(),
            "target": target,
        },
        "static_objects": {
            "position": objs.position[near].astype(np.float64).reshape(-1, 2),
            "heading": objs.heading[near].astype(np.float64).reshape(-1),
            "shape": objs.size[near][:, ::-1].astype(np.float64).reshape(-1, 2),
            "category": objs.object_type[near].astype(np.float64).reshape(-1),
            "valid_mask": np.ones(int(near.sum()), bool),
        },
        "map": polys,
        "reference_line": {
            "position": lines.position.astype(np.float64),
            "vector": lvec,
            "orientation": lorient,
            "valid_mask": lines.valid.copy(),
            "future_projection": projection,
        },
        "causal": {
            "leading_agent_mask": leading,
            "leading_distance": lead_dist,
            "interaction_label": np.zeros(len(order)),
            "ego_care_red_light_mask": red_route,
            "fixed_ego_future_valid_mask": valid[0, cur + 1 : cur + 1 + fut].copy(),
            "free_path_points": np.zeros(0),
            "is_waiting_for_red_light_without_lead": False,
        },
        "cost_maps": _cost_map(s.map),
    }
    traj = np.concatenate([pos[0, gt_steps], head[0, gt_steps, None]], -1).astype(np.float32)
    return data, traj


def write_entry(root: str | Path, log_name: str, scenario_type: str, token: str, sample: Sample) -> Path:
    """Write ``<root>/<log>/<type>/<token>/{feature,trajectory}.gz`` for ``sample``; returns the entry folder."""
    if any(ch.isdigit() for ch in scenario_type):
        raise ValueError(f"scenario type '{scenario_type}' has a digit: PLUTO's type filter would not find it")
    data, traj = sample_to_feature(sample)
    folder = Path(root) / log_name / scenario_type / token
    folder.mkdir(parents=True, exist_ok=True)
    _write_gz(folder / FEATURE_FILE, {"data": data})
    _write_gz(folder / TRAJECTORY_FILE, {"data": traj})
    return folder


def write_samples(root: str | Path, samples: Sequence[Sample], log_name: str, scenario_type: str) -> list[Path]:
    """Write many samples as entries of one log and type; tokens are 16 hex digits of a hash of the provenance."""
    out = []
    for s in samples:
        p = s.provenance
        key = f"{p.scene_id}|{p.current_step}|{p.ego_track_id}".encode()
        out.append(write_entry(root, log_name, scenario_type, hashlib.blake2b(key, digest_size=8).hexdigest(), s))
    return out
