"""CommonRoad XML (2020a) -> :class:`~surround_aug.datatypes.Scene` (source ``commonroad``).

A direct ``xml.etree.ElementTree`` reader (no ``commonroad-io``: its 2026 API
differs from the 2020a one and it pins ``protobuf==3.20.2``). Plain ``.xml``
and gzip-compressed files are both read; gzip is detected from the magic
bytes, not the suffix.

Mapping (also in docs/data.md, "Loading data"):

- lanelets -> lanes: ``leftBound``/``rightBound`` are the boundaries, the centerline is
  their point-wise mean (equal point counts are required); ``predecessor``/``successor``
  -> ``successors``; ``adjacentLeft``/``adjacentRight`` with ``drivingDir="same"`` ->
  neighbours (opposite-direction adjacency is not a neighbour).
- ``stopLine`` -> a stop line of that lanelet: its two points, or (no points, as in
  NGSIM) the segment between the last left and last right boundary points.
- speed limits: traffic signs ``R2-1`` (US MUTCD speed limit) and ``274`` (German
  max speed), ``additionalValue`` in m/s (CommonRoad stores SI units); a lanelet
  takes the lowest limit among the signs it references, NaN if none.
- traffic lights: state at step ``t`` is the cycle element at
  ``(t - timeOffset) mod cycle length`` (durations in steps), as in commonroad-io.
  ``green``/``yellow``/``red`` map to GREEN/YELLOW/RED, ``redYellow`` to RED
  (still a stop), ``inactive`` and ``active=false`` lights to UNKNOWN. A lanelet
  referencing lights gets the most permissive known state among them; a lane
  connector (below) gets the state of the lights of its incoming lanelets whose
  ``direction`` covers its turn (``successorsLeft`` <- left/leftStraight/leftRight/all, ...).
  Lanes without a light are UNKNOWN.
- intersections: every lanelet listed in an ``incoming``'s ``successorsLeft``,
  ``successorsStraight`` or ``successorsRight`` is a lane connector (``is_connector``).
- dynamic obstacles -> agents: car/truck/bus/taxi/priorityVehicle/parkedVehicle/motorcycle
  -> VEHICLE, bicycle -> BICYCLE, pedestrian -> PEDESTRIAN; another type is an error.
  Velocity is the scalar speed along the orientation. ``intervalStart``/``intervalEnd``
  read as their midpoint. Rectangle ``length``/``width`` (circle: the diameter) is the size.
- static obstacles -> :class:`StaticObjects` of type GENERIC_OBJECT (rectangle or circle).
- The recorded ego is not in the files: ``expert_index = -1`` (see
  :func:`surround_aug.windows.designate_expert`).
"""

from __future__ import annotations

import gzip
import zlib
from pathlib import Path
from xml.etree import ElementTree as ET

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
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.io.kinematics import check_kinematics

SOURCE = "commonroad"

#: CommonRoad obstacle type -> agent type.
OBSTACLE_TYPES: dict[str, AgentType] = {
    "car": AgentType.VEHICLE,
    "truck": AgentType.VEHICLE,
    "bus": AgentType.VEHICLE,
    "taxi": AgentType.VEHICLE,
    "priorityVehicle": AgentType.VEHICLE,
    "parkedVehicle": AgentType.VEHICLE,
    "motorcycle": AgentType.VEHICLE,
    "bicycle": AgentType.BICYCLE,
    "pedestrian": AgentType.PEDESTRIAN,
}
#: Traffic-sign ids decoded as a speed limit (``additionalValue``, m/s).
SPEED_LIMIT_SIGNS = ("R2-1", "274")
#: Traffic-light colour -> state.
LIGHT_COLORS: dict[str, TrafficLight] = {
    "green": TrafficLight.GREEN,
    "yellow": TrafficLight.YELLOW,
    "red": TrafficLight.RED,
    "redYellow": TrafficLight.RED,
    "inactive": TrafficLight.UNKNOWN,
}
#: Traffic-light direction -> turns it controls (L, S, R).
LIGHT_DIRECTIONS: dict[str, frozenset[str]] = {
    "right": frozenset("R"),
    "straight": frozenset("S"),
    "left": frozenset("L"),
    "leftStraight": frozenset("LS"),
    "straightRight": frozenset("SR"),
    "leftRight": frozenset("LR"),
    "all": frozenset("LSR"),
}
_TURNS = {"successorsLeft": "L", "successorsStraight": "S", "successorsRight": "R"}
_GZIP_MAGIC = b"\x1f\x8b"


def is_commonroad(path: str | Path) -> bool:
    """Whether ``path`` is a CommonRoad XML file (plain or gzip): looks for ``<commonRoad`` in its first 4 KiB."""
    path = Path(path)
    try:
        with open(path, "rb") as fh:
            head = fh.read(2)
        opener = gzip.open if head == _GZIP_MAGIC else open
        with opener(path, "rb") as fh:
            return b"<commonRoad" in fh.read(4096)
    except (OSError, EOFError, zlib.error):
        return False


def read_xml(path: str | Path) -> ET.Element:
    """Root element of a plain or gzip-compressed XML file; :class:`DataFormatError` if unreadable."""
    file = str(path)
    with open(path, "rb") as fh:
        compressed = fh.read(2) == _GZIP_MAGIC
    try:
        if compressed:
            with gzip.open(path, "rb") as fh:
                data = fh.read()
        else:
            data = Path(path).read_bytes()
    except (OSError, EOFError, zlib.error) as exc:
        raise DataFormatError(file, "gzip", f"cannot decompress ({type(exc).__name__}: {exc})") from exc
    try:
        return ET.fromstring(data)
    except ET.ParseError as exc:
        raise DataFormatError(file, "xml", f"malformed XML: {exc}") from exc


def load_commonroad(path: str | Path) -> Scene:
    """Read one CommonRoad 2020a scenario file (``.xml`` or ``.xml.gz``) as a :class:`Scene`."""
    return scene_from_xml(read_xml(path), str(path))


class _Reader:
    """Number parsing that names the file and the element on failure."""

    def __init__(self, file: str) -> None:
        self.file = file

    def fail(self, element: str, message: str):
        raise DataFormatError(self.file, element, message)

    def number(self, text: str | None, element: str) -> float:
        if text is None:
            self.fail(element, "missing")
        try:
            return float(text)
        except ValueError:
            self.fail(element, f"'{text.strip()}' is not a number")

    def numbers(self, texts: list[str | None], element: str) -> np.ndarray:
        """Floats ``(N,)`` from texts; ``element`` is formatted with ``{i}`` for the failing index."""
        if None not in texts:
            try:
                return np.asarray(texts, dtype=float)
            except ValueError:
                pass
        for i, t in enumerate(texts):  # name the first missing or non-numeric element
            self.number(t, element.format(i=i))
        raise AssertionError("unreachable: a text failed to convert but each converts")  # pragma: no cover

    def value(self, elem: ET.Element | None, element: str) -> float:
        """``<exact>`` or the midpoint of ``<intervalStart>``/``<intervalEnd>``."""
        if elem is None:
            self.fail(element, "missing")
        exact = elem.findtext("exact")
        if exact is not None:
            return self.number(exact, f"{element}/exact")
        lo, hi = elem.findtext("intervalStart"), elem.findtext("intervalEnd")
        if lo is None or hi is None:
            self.fail(element, "needs <exact> or <intervalStart>/<intervalEnd>")
        return 0.5 * (self.number(lo, f"{element}/intervalStart") + self.number(hi, f"{element}/intervalEnd"))

    def values(self, states: list[ET.Element], child: str, element: str) -> np.ndarray:
        """``(N,)`` values of ``child`` of each state: vectorized over ``<exact>``, per state otherwise."""
        texts = [s.findtext(f"{child}/exact") for s in states]
        if None not in texts:
            return self.numbers(texts, element + "/" + child + "/exact")
        return np.asarray([self.value(s.find(child), element.format(i=i) + "/" + child) for i, s in enumerate(states)])

    def points(self, parent: ET.Element, element: str) -> np.ndarray:
        """``(N, 2)`` from ``<point><x/><y/></point>`` children of ``parent``."""
        pts = parent.findall("point")
        x = self.numbers([p.findtext("x") for p in pts], f"{element}/point[{{i}}]/x")
        y = self.numbers([p.findtext("y") for p in pts], f"{element}/point[{{i}}]/y")
        return np.stack([x, y], -1).reshape(-1, 2)


def _index_refs(refs: list[tuple[int, str]], index: dict[str, int], reader: _Reader, what: str) -> np.ndarray:
    """``(E, 2)`` int64 pairs from ``(lane index, referenced lanelet id)``; unknown ids are an error."""
    pairs = []
    for i, ref in refs:
        if ref not in index:
            reader.fail(what, f"refers to lanelet {ref}, which is not in the file")
        pairs.append((i, index[ref]))
    return np.unique(np.asarray(pairs, np.int64).reshape(-1, 2), axis=0)


def _light_states(light: ET.Element, num_steps: int, reader: _Reader) -> np.ndarray:
    """``(T,)`` int8 states of one ``<trafficLight>`` over steps ``0..T-1``."""
    lid = light.get("id")
    where = f"trafficLight {lid}"
    if (light.findtext("active") or "true").strip().lower() == "false":
        return np.full(num_steps, TrafficLight.UNKNOWN, np.int8)
    cycle = light.find("cycle")
    if cycle is None:
        reader.fail(f"{where}/cycle", "missing")
    elements = cycle.findall("cycleElement")
    if not elements:
        reader.fail(f"{where}/cycle", "has no cycleElement")
    durations = reader.numbers([e.findtext("duration") for e in elements], f"{where}/cycleElement[{{i}}]/duration")
    colors = []
    for i, e in enumerate(elements):
        color = (e.findtext("color") or "").strip()
        if color not in LIGHT_COLORS:
            reader.fail(f"{where}/cycleElement[{i}]/color", f"unknown colour '{color}' (known: {sorted(LIGHT_COLORS)})")
        colors.append(LIGHT_COLORS[color])
    if (durations <= 0).any():
        reader.fail(f"{where}/cycle", "durations must be positive (time steps)")
    offset = reader.number(cycle.findtext("timeOffset") or "0", f"{where}/cycle/timeOffset")
    starts = np.concatenate([[0.0], np.cumsum(durations)])
    phase = np.mod(np.arange(num_steps) - offset, starts[-1])
    which = np.searchsorted(starts, phase, side="right") - 1
    return np.asarray(colors, np.int8)[which]


def _most_permissive(states: np.ndarray) -> np.ndarray:
    """``(K, T)`` -> ``(T,)``: lowest known code (GREEN < YELLOW < RED), UNKNOWN where none is known."""
    if len(states) == 0:
        return np.zeros(0, np.int8)
    return states.min(axis=0).astype(np.int8)  # UNKNOWN (3) is the largest code


def _parse_map(root: ET.Element, reader: _Reader) -> tuple[MapData, dict, list[tuple[int, list[str]]]]:
    lanelets = [e for e in root.findall("lanelet")]
    ids = [e.get("id") for e in lanelets]
    index = {k: i for i, k in enumerate(ids)}
    if len(index) != len(ids):
        reader.fail("lanelet", "duplicate lanelet ids")
    lefts, rights, centers = [], [], []
    succ, left_n, right_n = [], [], []
    sign_refs: list[list[str]] = []
    light_refs: list[tuple[int, list[str]]] = []
    stop_lines, stop_lane = [], []
    for i, lane in enumerate(lanelets):
        where = f"lanelet {ids[i]}"
        lb, rb = lane.find("leftBound"), lane.find("rightBound")
        if lb is None or rb is None:
            reader.fail(where, "needs <leftBound> and <rightBound>")
        left = reader.points(lb, f"{where}/leftBound")
        right = reader.points(rb, f"{where}/rightBound")
        if len(left) != len(right):
            reader.fail(
                where,
                f"leftBound has {len(left)} points and rightBound {len(right)}: the centerline "
                "(mean of the bounds) needs equal counts",
            )
        if len(left) < 2:
            reader.fail(where, f"bounds have {len(left)} point(s); at least 2 are needed")
        lefts.append(left)
        rights.append(right)
        centers.append(0.5 * (left + right))
        succ += [(i, e.get("ref")) for e in lane.findall("successor")]
        # a predecessor p of i is the edge p -> i: stored reversed, flipped below
        succ += [(-1 - i, e.get("ref")) for e in lane.findall("predecessor")]
        left_n += [(i, e.get("ref")) for e in lane.findall("adjacentLeft") if e.get("drivingDir", "same") == "same"]
        right_n += [(i, e.get("ref")) for e in lane.findall("adjacentRight") if e.get("drivingDir", "same") == "same"]
        sign_refs.append([e.get("ref") for e in lane.findall("trafficSignRef")])
        lights = [e.get("ref") for e in lane.findall("trafficLightRef")]
        if lights:
            light_refs.append((i, lights))
        for stop in lane.findall("stopLine"):
            pts = reader.points(stop, f"{where}/stopLine")
            if len(pts) == 0:
                pts = np.stack([left[-1], right[-1]])
            elif len(pts) != 2:
                reader.fail(f"{where}/stopLine", f"has {len(pts)} points; expected 0 or 2")
            stop_lines.append(pts)
            stop_lane.append(i)

    forward = [(i, r) for i, r in succ if i >= 0]
    backward = [(-1 - i, r) for i, r in succ if i < 0]
    succ_edges = _index_refs(forward, index, reader, "lanelet/successor")
    pred_edges = _index_refs(backward, index, reader, "lanelet/predecessor")[:, ::-1]
    successors = np.unique(np.concatenate([succ_edges, pred_edges]), axis=0)

    speed = _speed_limits(root, sign_refs, reader)
    connector, turns = _connectors(root, index, reader)
    n = len(lanelets)
    map_data = MapData(
        lane_ids=np.asarray(ids, dtype=str),
        centerlines=Polylines.from_list(centers),
        left_boundaries=Polylines.from_list(lefts),
        right_boundaries=Polylines.from_list(rights),
        successors=successors,
        left_neighbors=_index_refs(left_n, index, reader, "lanelet/adjacentLeft"),
        right_neighbors=_index_refs(right_n, index, reader, "lanelet/adjacentRight"),
        is_connector=connector if n else np.zeros(0, bool),
        speed_limit=speed,
        stop_lines=np.asarray(stop_lines, float).reshape(-1, 2, 2),
        stop_line_lane=np.asarray(stop_lane, np.int64),
        static_objects=_static_objects(root, reader),
    )
    return map_data, turns, light_refs


def _speed_limits(root: ET.Element, sign_refs: list[list[str]], reader: _Reader) -> np.ndarray:
    limits: dict[str, float] = {}
    for sign in root.findall("trafficSign"):
        for k, el in enumerate(sign.findall("trafficSignElement")):
            if (el.findtext("trafficSignID") or "").strip() in SPEED_LIMIT_SIGNS:
                where = f"trafficSign {sign.get('id')}/trafficSignElement[{k}]/additionalValue"
                value = reader.number(el.findtext("additionalValue"), where)
                limits[sign.get("id")] = min(value, limits.get(sign.get("id"), np.inf))
    out = np.full(len(sign_refs), np.nan)
    for i, refs in enumerate(sign_refs):
        values = [limits[r] for r in refs if r in limits]
        if values:
            out[i] = min(values)
    return out


def _connectors(root: ET.Element, index: dict[str, int], reader: _Reader):
    """``is_connector`` ``(L,)`` and, per connector, the incoming lanelets and the turn letter."""
    connector = np.zeros(len(index), bool)
    turns: dict[int, tuple[list[int], str]] = {}
    for inter in root.findall("intersection"):
        for inc in inter.findall("incoming"):
            where = f"intersection {inter.get('id')}/incoming {inc.get('id')}"
            incoming = [index.get(e.get("ref"), -1) for e in inc.findall("incomingLanelet")]
            if -1 in incoming:
                reader.fail(f"{where}/incomingLanelet", "refers to a lanelet that is not in the file")
            for tag, turn in _TURNS.items():
                for e in inc.findall(tag):
                    if e.get("ref") not in index:
                        reader.fail(f"{where}/{tag}", f"refers to lanelet {e.get('ref')}, which is not in the file")
                    c = index[e.get("ref")]
                    connector[c] = True
                    turns[c] = (incoming, turn)
    return connector, turns


def _static_objects(root: ET.Element, reader: _Reader) -> StaticObjects:
    rows = []
    for ob in root.findall("staticObstacle"):
        where = f"staticObstacle {ob.get('id')}"
        state = ob.find("initialState")
        if state is None:
            reader.fail(f"{where}/initialState", "missing")
        position = state.find("position")
        pos = reader.points(position, f"{where}/initialState/position") if position is not None else np.zeros((0, 2))
        if len(pos) != 1:
            reader.fail(f"{where}/initialState/position", "expected one <point>")
        heading = reader.value(state.find("orientation"), f"{where}/initialState/orientation")
        rows.append((pos[0], heading, _shape_size(ob, where, reader)))
    if not rows:
        return StaticObjects.empty()
    return StaticObjects(
        position=np.asarray([r[0] for r in rows], float),
        heading=wrap_angle(np.asarray([r[1] for r in rows], float)),
        size=np.asarray([r[2] for r in rows], float),
        object_type=np.full(len(rows), StaticObjectType.GENERIC_OBJECT, np.int8),
    )


def _shape_size(obstacle: ET.Element, where: str, reader: _Reader) -> tuple[float, float]:
    """(length, width) of an obstacle's ``<shape>``: rectangle, or a circle's diameter."""
    shape = obstacle.find("shape")
    rect = shape.find("rectangle") if shape is not None else None
    if rect is not None:
        return (
            reader.number(rect.findtext("length"), f"{where}/shape/rectangle/length"),
            reader.number(rect.findtext("width"), f"{where}/shape/rectangle/width"),
        )
    circle = shape.find("circle") if shape is not None else None
    if circle is not None:
        d = 2.0 * reader.number(circle.findtext("radius"), f"{where}/shape/circle/radius")
        return d, d
    reader.fail(f"{where}/shape", "needs a <rectangle> or <circle>")


def _column(init: ET.Element, traj: ET.Element | None, n: int, path: str) -> list[str | None] | None:
    """Texts of ``path`` under the initial state and each trajectory state, or None if some state lacks it.

    One ``iterfind`` over the whole trajectory, much faster than a ``findtext`` per state; on None the
    caller goes state by state, which names the state at fault.
    """
    rest = [e.text for e in traj.iterfind("state/" + path)] if traj is not None else []
    texts = [init.findtext(path)] + rest
    return texts if len(texts) == n else None


def _state_positions(states: list[ET.Element], traj, axis: str, label: str, reader: _Reader) -> np.ndarray:
    """``(N,)`` position coordinate ``axis`` of each state."""
    path = f"position/point/{axis}"
    texts = _column(states[0], traj, len(states), path) or [s.findtext(path) for s in states]
    return reader.numbers(texts, f"{label}/{path}")


def _state_values(states: list[ET.Element], traj, child: str, label: str, reader: _Reader) -> np.ndarray:
    """``(N,)`` value of ``child`` (``<exact>``, or an interval's midpoint) of each state."""
    texts = _column(states[0], traj, len(states), f"{child}/exact")
    if texts is not None and None not in texts:
        return reader.numbers(texts, f"{label}/{child}/exact")
    return reader.values(states, child, label)  # intervals, or a missing element to name


def _parse_obstacles(root: ET.Element, reader: _Reader):
    """Flat per-state arrays of all dynamic obstacles, plus per-obstacle ids, types and sizes."""
    ids, types, sizes = [], [], []
    cols = {k: [] for k in ("agent", "time", "x", "y", "heading", "speed")}
    for a, ob in enumerate(root.findall("dynamicObstacle")):
        oid = ob.get("id")
        where = f"dynamicObstacle {oid}"
        kind = (ob.findtext("type") or "").strip()
        if kind not in OBSTACLE_TYPES:
            reader.fail(f"{where}/type", f"unsupported obstacle type '{kind}' (supported: {sorted(OBSTACLE_TYPES)})")
        init = ob.find("initialState")
        if init is None:
            reader.fail(f"{where}/initialState", "missing")
        traj = ob.find("trajectory")
        states = [init] + (traj.findall("state") if traj is not None else [])
        label = f"{where}/state[{{i}}]"

        x = _state_positions(states, traj, "x", label, reader)
        y = _state_positions(states, traj, "y", label, reader)
        t = _state_values(states, traj, "time", label, reader)
        if (t != np.round(t)).any() or (t < 0).any():
            bad = int(np.flatnonzero((t != np.round(t)) | (t < 0))[0])
            state = f"{where}/initialState" if bad == 0 else f"{where}/trajectory/state[{bad - 1}]"
            reader.fail(f"{state}/time", f"{t[bad]} is not a non-negative integer step")
        if len(np.unique(t)) != len(t):
            reader.fail(f"{where}/trajectory", "two states share a time step")
        cols["agent"].append(np.full(len(states), a))
        cols["time"].append(t.astype(np.int64))
        cols["x"].append(x)
        cols["y"].append(y)
        orientation = _state_values(states, traj, "orientation", label, reader)
        outside = np.flatnonzero(np.abs(orientation) > 2.0 * np.pi + 1e-6)
        if len(outside):  # checked raw: wrapping first would hide degrees
            k = int(outside[0])
            state = f"{where}/initialState" if k == 0 else f"{where}/trajectory/state[{k - 1}]"
            reader.fail(
                f"{state}/orientation",
                f"{orientation[k]:g} is outside [-2 pi, 2 pi] rad (CommonRoad angles are radians; degrees?)",
            )
        cols["heading"].append(orientation)
        cols["speed"].append(_state_values(states, traj, "velocity", label, reader))
        ids.append(oid)
        types.append(OBSTACLE_TYPES[kind])
        sizes.append(_shape_size(ob, where, reader))
    flat = {k: (np.concatenate(v) if v else np.zeros(0)) for k, v in cols.items()}
    return ids, types, sizes, flat


def scene_from_xml(root: ET.Element, file: str = "<xml>") -> Scene:
    """Build a :class:`Scene` from a parsed ``<commonRoad>`` root element. ``file`` names errors."""
    reader = _Reader(file)
    if root.tag != "commonRoad":
        reader.fail(root.tag, "root element must be <commonRoad>")
    scene_id = root.get("benchmarkID")
    if not scene_id:
        reader.fail("commonRoad@benchmarkID", "missing")
    dt = reader.number(root.get("timeStepSize"), "commonRoad@timeStepSize")
    map_data, turns, light_refs = _parse_map(root, reader)
    ids, types, sizes, flat = _parse_obstacles(root, reader)
    a = len(ids)
    agent, step = flat["agent"].astype(np.int64), flat["time"].astype(np.int64)
    num_steps = int(step.max()) + 1 if len(step) else 1
    position = np.zeros((a, num_steps, 2))
    heading = np.zeros((a, num_steps))
    speed = np.zeros((a, num_steps))
    valid = np.zeros((a, num_steps), bool)
    position[agent, step] = np.stack([flat["x"], flat["y"]], -1)
    heading[agent, step] = wrap_angle(flat["heading"])
    speed[agent, step] = flat["speed"]
    valid[agent, step] = True
    velocity = speed[..., None] * np.stack([np.cos(heading), np.sin(heading)], -1)
    size = np.broadcast_to(np.asarray(sizes, float).reshape(a, 1, 2), (a, num_steps, 2)).copy()
    tracks = AgentTracks(
        position=position,
        heading=heading,
        velocity=velocity,
        size=size,
        valid=valid,
        agent_type=np.asarray(types, np.int8),
        track_id=np.asarray(ids, dtype=str),
    )
    lights = _lane_lights(root, map_data.num_lanes, num_steps, light_refs, turns, reader)
    tags = root.find("scenarioTags")
    scene = Scene(
        scene_id=scene_id,
        source=SOURCE,
        dt=dt,
        timestamps=np.arange(num_steps) * dt,
        tracks=tracks,
        map=map_data,
        traffic_lights=lights,
        expert_index=-1,
        source_file=file,
        tags=tuple(child.tag for child in tags) if tags is not None else (),
    )
    check_kinematics(
        scene, file, "commonRoad@timeStepSize / dynamicObstacle/state/velocity", "dynamicObstacle/state/orientation"
    )
    return scene


def _lane_lights(root, num_lanes, num_steps, light_refs, turns, reader) -> np.ndarray:
    """``(L, T)`` int8 lane states from the traffic lights (see the module docstring)."""
    out = np.full((num_lanes, num_steps), TrafficLight.UNKNOWN, np.int8)
    lights = {}
    for light in root.findall("trafficLight"):
        direction = (light.findtext("direction") or "all").strip()
        if direction not in LIGHT_DIRECTIONS:
            reader.fail(f"trafficLight {light.get('id')}/direction", f"unknown direction '{direction}'")
        lights[light.get("id")] = (_light_states(light, num_steps, reader), LIGHT_DIRECTIONS[direction])
    lane_lights: dict[int, list[str]] = {}
    for lane, refs in light_refs:
        for r in refs:
            if r not in lights:
                reader.fail(
                    f"lanelet {root.findall('lanelet')[lane].get('id')}/trafficLightRef",
                    f"refers to traffic light {r}, which is not in the file",
                )
        lane_lights[lane] = refs
        out[lane] = _most_permissive(np.stack([lights[r][0] for r in refs]))
    for conn, (incoming, turn) in turns.items():
        refs = {r for lane in incoming for r in lane_lights.get(lane, ()) if turn in lights[r][1]}
        if refs:
            out[conn] = _most_permissive(np.stack([lights[r][0] for r in sorted(refs)]))
    return out
