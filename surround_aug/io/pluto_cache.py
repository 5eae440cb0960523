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

Writing lives in the planner (:mod:`planners.features.pluto_cache_writer`: ``sample_to_feature``, ``write_entry``,
``PlutoFeatureTransform``), as it needs the planner's reference lines: the same keys, dtypes and shapes as PLUTO's
table, numpy-1-loadable (global names ``numpy._core`` rewritten to ``numpy.core``; protocol 4). Map
polygons, static objects and the cost map follow PLUTO's rules; reference lines come from
``planners.features.reference_lines`` (imported when writing). ``causal`` holds the labels PLUTO's contrastive
negatives read, by the rules the project's own contrastive augmenter applies (``planners.features.
pluto_cache_writer.causal_labels``): ``interaction_label`` from the closest overlapping pair of future boxes,
every agent on the ego path ahead as leading (arc length as ``leading_distance``), ``free_path_points`` along the
ego path where a leading agent may be inserted, ``is_waiting_for_red_light_without_lead``, and
``ego_care_red_light_mask`` marking red on-route polygons. The ego keeps its own size (PLUTO always writes the
Pacifica's).
"""

from __future__ import annotations

import gzip
import hashlib
import logging
import os
import pickle
import zlib
from pathlib import Path

import numpy as np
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
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.io.kinematics import check_kinematics
from surround_aug.io.scenario_filter import ScenarioFilter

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

SIDES = np.array([0, 1, 2], np.int8)  # polygon sides: centre, left, right


# ---- pickle I/O ---------------------------------------------------------------------------------------------------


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


def log_of(path: str | Path) -> str:
    """The log a source file holds scenes of: the ``<log>`` folder of a cache entry ``<log>/<type>/<token>/
    feature.gz`` (every entry's file has the same name), else the file's name (a nuPlan ``.db`` is one log)."""
    path = Path(path)
    return _entry_names(path)[0] if path.name == FEATURE_FILE and len(path.parts) >= 4 else path.name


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
