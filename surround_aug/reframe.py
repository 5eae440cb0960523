"""Reframing a :class:`~surround_aug.datatypes.Sample`: by field kind, registered once.

Every field of the sample's dataclasses declares a :class:`Kind`: points are
rotated and translated, directions only rotated, headings shifted and wrapped,
invariants passed through as the same object, nested dataclasses walked, and
the sample's own pose (``scene_from_sample``) composed. One kernel per kind;
ragged polylines keep all their points in one array, so each map layer is one
vectorized op. :func:`recenter_on` makes a chosen vehicle the ego (the paper's
``T_i``), :func:`to_scene_frame` undoes the frame change.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from enum import Enum

import numpy as np

from surround_aug.datatypes.map import MapData, Polylines, StaticObjects
from surround_aug.datatypes.sample import Sample
from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.errors import SceneValidationError
from surround_aug.geometry.se2 import compose, invert
from surround_aug.route import match_route

TWO_PI = 2.0 * np.pi


class Kind(str, Enum):
    """How a field changes under a rigid frame change."""

    POINT = "point"  # (..., 2) m: rotated and translated
    DIRECTION = "direction"  # (..., 2) velocities, vectors: rotated
    HEADING = "heading"  # (...) rad: shifted by the angle, wrapped to [-pi, pi)
    INVARIANT = "invariant"  # passed through as the same object
    NESTED = "nested"  # a registered dataclass, reframed field by field
    FRAME = "frame"  # (3,) pose of this frame in the scene frame: composed


#: Kind of every field of every dataclass a Sample contains. A field missing here is an error.
FIELD_KINDS: dict[type, dict[str, Kind]] = {
    AgentTracks: {
        "position": Kind.POINT,
        "heading": Kind.HEADING,
        "velocity": Kind.DIRECTION,
        "size": Kind.INVARIANT,
        "valid": Kind.INVARIANT,
        "agent_type": Kind.INVARIANT,
        "track_id": Kind.INVARIANT,
    },
    Polylines: {"points": Kind.POINT, "offsets": Kind.INVARIANT},
    StaticObjects: {
        "position": Kind.POINT,
        "heading": Kind.HEADING,
        "size": Kind.INVARIANT,
        "object_type": Kind.INVARIANT,
    },
    MapData: {
        "lane_ids": Kind.INVARIANT,
        "centerlines": Kind.NESTED,
        "left_boundaries": Kind.NESTED,
        "right_boundaries": Kind.NESTED,
        "successors": Kind.INVARIANT,
        "left_neighbors": Kind.INVARIANT,
        "right_neighbors": Kind.INVARIANT,
        "is_connector": Kind.INVARIANT,
        "speed_limit": Kind.INVARIANT,
        "crosswalks": Kind.NESTED,
        "stop_lines": Kind.POINT,
        "stop_line_lane": Kind.INVARIANT,
        "drivable_areas": Kind.NESTED,
        "static_objects": Kind.NESTED,
    },
    Sample: {
        "tracks": Kind.NESTED,
        "map": Kind.NESTED,
        "traffic_lights": Kind.INVARIANT,
        "route_lanes": Kind.INVARIANT,
        "dt": Kind.INVARIANT,
        "window": Kind.INVARIANT,
        "provenance": Kind.INVARIANT,
        "scene_from_sample": Kind.FRAME,
        "expert_row": Kind.INVARIANT,
        "source": Kind.INVARIANT,
        "tags": Kind.INVARIANT,
    },
}


class _Motion:
    """A ``new_from_old`` transform prepared for the kernels (rotation and shift as complex numbers)."""

    __slots__ = ("transform", "theta", "rot", "shift")

    def __init__(self, new_from_old: np.ndarray) -> None:
        tx, ty, theta = (float(v) for v in new_from_old)
        self.transform = np.asarray([tx, ty, theta])
        self.theta = theta
        self.rot = complex(np.cos(theta), np.sin(theta))
        self.shift = complex(tx, ty)


def _as_complex(xy: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """A contiguous float copy target ``(..., 2)`` and the input viewed as complex ``(..., 1)``."""
    xy = np.asarray(xy)
    if xy.dtype not in (np.float64, np.float32):
        xy = xy.astype(np.float64)
    xy = np.ascontiguousarray(xy)
    ctype = np.complex128 if xy.dtype == np.float64 else np.complex64
    return np.empty_like(xy), xy.view(ctype)


def points_kernel(points: np.ndarray, motion: _Motion) -> np.ndarray:
    """Points ``(..., 2)`` m -> ``R p + t`` (a new array)."""
    out, z = _as_complex(points)
    if out.size:
        w = out.view(z.dtype)
        np.multiply(z, motion.rot, out=w)
        w += motion.shift
    return out


def directions_kernel(vectors: np.ndarray, motion: _Motion) -> np.ndarray:
    """Directions ``(..., 2)`` (m/s, vectors) -> ``R v`` (a new array)."""
    out, z = _as_complex(vectors)
    if out.size:
        np.multiply(z, motion.rot, out=out.view(z.dtype))
    return out


def headings_kernel(headings: np.ndarray, motion: _Motion) -> np.ndarray:
    """Headings ``(...)`` rad -> ``heading + theta`` wrapped to ``[-pi, pi)`` (a new array)."""
    out = np.add(headings, motion.theta, dtype=np.result_type(np.asarray(headings).dtype, np.float32))
    out -= TWO_PI * np.rint(out * (1.0 / TWO_PI))
    np.subtract(out, TWO_PI, out=out, where=out >= np.pi)
    return out


KERNELS: dict[Kind, Callable[[np.ndarray, _Motion], np.ndarray]] = {
    Kind.POINT: points_kernel,
    Kind.DIRECTION: directions_kernel,
    Kind.HEADING: headings_kernel,
}


#: Cached properties that no rigid transform changes (lane topology), carried over to the reframed copy.
FRAME_INVARIANT_CACHES = {MapData: ("lane_index", "roadblocks", "centerline_arc")}


def _rebuild(obj, changes: dict):
    """A copy of the frozen dataclass ``obj`` with ``changes``; of its cached properties only the frame-invariant
    ones (:data:`FRAME_INVARIANT_CACHES`, computed from fields no transform changes) are carried over. They are
    computed on ``obj`` first when it lacks them, so a scene map reframed for every sample (or every closed-loop
    step) derives its topology once instead of once per copy."""
    new = object.__new__(type(obj))
    d = obj.__dict__
    state = {f: d[f] for f in FIELD_KINDS[type(obj)]}
    state.update(changes)
    for name in FRAME_INVARIANT_CACHES.get(type(obj), ()):
        state[name] = getattr(obj, name)  # computed once on the source, shared by every copy reframed from it
    new.__dict__.update(state)
    return new


def _registered_fields(cls: type) -> dict[str, Kind]:
    kinds = FIELD_KINDS.get(cls)
    if kinds is None:
        raise TypeError(f"reframe: {cls.__name__} has no registered field kinds (add it to FIELD_KINDS)")
    return kinds


def _reframe_obj(obj, motion: _Motion):
    changes = {}
    for name, kind in _registered_fields(type(obj)).items():
        if kind is Kind.INVARIANT:
            continue
        value = getattr(obj, name)
        if kind is Kind.NESTED:
            changes[name] = _reframe_obj(value, motion)
        elif kind is Kind.FRAME:
            changes[name] = compose(value, invert(motion.transform))
        else:
            changes[name] = KERNELS[kind](value, motion)
    return _rebuild(obj, changes)


def reframe(sample: Sample, new_from_old: np.ndarray) -> Sample:
    """Apply the rigid transform ``new_from_old`` ``(3,)`` (m, m, rad) to every spatial field of ``sample``.

    Pure: returns a new Sample whose ``scene_from_sample`` is composed with the
    inverse transform, so the frame travels with the data. Rows are unchanged.
    The map's cached drivable-area geometry is not carried over (it is rebuilt on use).
    """
    return _reframe_obj(sample, _Motion(np.asarray(new_from_old, float)))


def _swap_rows(tracks: AgentTracks, source: AgentTracks, row: int) -> AgentTracks:
    """``tracks`` with rows 0 and ``row`` swapped: shared arrays with ``source`` copied, fresh ones swapped in place."""
    changes = {}
    for name in FIELD_KINDS[AgentTracks]:
        arr = getattr(tracks, name)
        if arr is getattr(source, name):
            arr = changes[name] = arr.copy()
        first = arr[0].copy()
        arr[0] = arr[row]
        arr[row] = first
    return _rebuild(tracks, changes)


def recenter_on(sample: Sample, row: int, *, probability: float | None = None) -> Sample:
    """Make agent ``row`` the ego: its pose at the current step becomes the origin with heading 0.

    Rows 0 and ``row`` swap, ``expert_row`` follows the expert. When ``row != 0``
    the route is rebuilt by :func:`~surround_aug.route.match_route` on the new
    ego's logged (valid) window path, since its mission is unknown; with
    ``row == 0`` the route is kept. Provenance gets the new ``ego_track_id``,
    ``augmented`` (ego is not the expert) and ``probability`` when given.
    """
    tracks = sample.tracks
    sid = sample.provenance.scene_id
    if not 0 <= row < tracks.num_agents:
        raise SceneValidationError(sid, "tracks", f"row {row} is not one of the sample's {tracks.num_agents} agents")
    cur = sample.current
    if not tracks.valid[row, cur]:
        raise SceneValidationError(sid, "tracks.valid", f"agent row {row} is not observed at the current step {cur}")
    pose = np.asarray([tracks.position[row, cur, 0], tracks.position[row, cur, 1], tracks.heading[row, cur]])
    out = reframe(sample, invert(pose))
    expert_row = sample.expert_row
    if row != 0:
        valid = tracks.valid[row]
        route = match_route(sample.map, tracks.position[row][valid], tracks.heading[row][valid])
        new_tracks = _swap_rows(out.tracks, tracks, row)
        expert_row = row if expert_row == 0 else (0 if expert_row == row else expert_row)
    else:
        route = sample.route_lanes
        new_tracks = out.tracks
    ego_id = str(tracks.track_id[row])
    prov = sample.provenance
    prov = dataclasses.replace(
        prov,
        ego_track_id=ego_id,
        augmented=ego_id != prov.expert_track_id,
        probability=prov.probability if probability is None else float(probability),
    )
    return _rebuild(out, {"tracks": new_tracks, "route_lanes": route, "expert_row": expert_row, "provenance": prov})


def to_scene_frame(sample: Sample) -> Sample:
    """The sample expressed back in its scene's frame (``scene_from_sample`` becomes zeros); rows unchanged."""
    return reframe(sample, sample.scene_from_sample)
