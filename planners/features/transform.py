"""Rigid SE(2) re-framing of :class:`~planners.features.types.PlutoFeatures` (PLUTO's ``normalize`` after a state
perturbation): every position, vector and heading re-expressed in a new ego frame, nothing re-cropped or re-built.

The CIL positive is the anchor's features seen from the perturbed ego pose (``planners.pluto.contrastive``):
PLUTO perturbs the ego's current state and transforms the already built features; it does not featurize the scene
again. Quantities that do not depend on the frame stay as they are: relative headings (``cos``/``sin`` of heading
differences), sizes, types, validity, and the ego future's (arc, lateral) projection on each reference line (line
and future move together).
"""

from __future__ import annotations

import dataclasses

import numpy as np

from planners.features.types import PlutoFeatures
from surround_aug.geometry.se2 import wrap_angle

_F32 = np.float32


def _rotate(vectors: np.ndarray, cos: float, sin: float) -> np.ndarray:
    """``(..., 2)`` vectors rotated by the angle whose cosine / sine are given."""
    x, y = vectors[..., 0], vectors[..., 1]
    return np.stack([cos * x - sin * y, sin * x + cos * y], -1).astype(_F32)


def reframe_features(features: PlutoFeatures, pose: np.ndarray, map_radius: float | None = None) -> PlutoFeatures:
    """``features`` re-expressed in the frame whose origin and x-axis are ``pose = (x, y, yaw)`` (m, m, rad) in the
    features' current ego frame: a point ``p`` becomes ``R(-yaw) (p - (x, y))``, a vector ``R(-yaw) v``, a heading
    ``wrap(h - yaw)``.

    Padding stays zero: a point, vector or heading whose validity flag is False keeps its stored value of 0.
    ``map_radius``: when given, a map point stays valid only while it is strictly inside the square of that half
    side around the new origin (the featurizer's rule); otherwise ``map_valid`` is kept. The cost map is NOT
    touched (resample it with :func:`planners.features.cost_map.resample_sdf`). ``ego_state`` keeps its motion
    entries; its pose entries stay 0 (the ego is the new origin only when ``pose`` is its pose).
    """
    pose = np.asarray(pose, np.float64)
    if pose.shape != (3,) or not np.isfinite(pose).all():
        raise ValueError(f"pose must be a finite (3,) (x, y, yaw), got {pose!r}")
    c, s = float(np.cos(-pose[2])), float(np.sin(-pose[2]))
    origin = pose[:2]

    def point(p: np.ndarray) -> np.ndarray:
        return _rotate(p - origin, c, s)

    def heading(h: np.ndarray) -> np.ndarray:
        return wrap_angle(h - pose[2]).astype(_F32)

    f = features
    history = f.agent_history.copy()
    history[..., 0:2] = _rotate(history[..., 0:2], c, s)
    history[..., 2:4] = _rotate(history[..., 2:4], c, s)
    agent_target = f.agent_target.copy()
    agent_target[..., 0:2] = _rotate(agent_target[..., 0:2], c, s)
    agent_target[..., 4:6] = _rotate(agent_target[..., 4:6], c, s)
    ego_target = np.concatenate(
        [point(f.ego_target[:, 0:2]), _rotate(f.ego_target[:, 2:4], c, s), _rotate(f.ego_target[:, 4:6], c, s)], -1
    )
    ego_target = np.where(f.ego_target_valid[:, None], ego_target, 0.0).astype(_F32)

    map_position = point(f.map_point_position)
    map_valid = f.map_valid
    if map_radius is not None:
        centreline = map_position[:, 0]
        map_valid = map_valid & (np.abs(centreline) < map_radius).all(-1)
    centre = f.map_polygon_center
    map_center = np.concatenate([point(centre[:, :2]), heading(centre[:, 2:])], -1)
    ref_valid = f.reference_valid[..., None]
    return dataclasses.replace(
        f,
        agent_history=history,
        agent_position=point(f.agent_position),
        agent_heading=heading(f.agent_heading),
        agent_velocity=_rotate(f.agent_velocity, c, s),
        agent_target=agent_target,
        ego_target=ego_target,
        map_point_position=map_position,
        map_point_vector=_rotate(f.map_point_vector, c, s),
        map_point_orientation=heading(f.map_point_orientation),
        map_polygon_center=map_center,
        map_polygon_position=point(f.map_polygon_position),
        map_polygon_orientation=heading(f.map_polygon_orientation),
        map_valid=map_valid,
        static_position=point(f.static_position),
        static_heading=heading(f.static_heading),
        reference_position=np.where(ref_valid, point(f.reference_position), 0.0).astype(_F32),
        reference_vector=np.where(ref_valid, _rotate(f.reference_vector, c, s), 0.0).astype(_F32),
        reference_orientation=np.where(f.reference_valid, heading(f.reference_orientation), 0.0).astype(_F32),
    )


def select_agents(features: PlutoFeatures, keep: np.ndarray) -> PlutoFeatures:
    """``features`` with only the agents where ``keep`` ``(N,)`` bool is True (their order kept)."""
    keep = np.asarray(keep, bool)
    if keep.shape != (features.num_agents,):
        raise ValueError(f"keep must be ({features.num_agents},) bool, got shape {keep.shape}")
    names = [field.name for field in dataclasses.fields(PlutoFeatures) if field.name.startswith("agent_")]
    return dataclasses.replace(features, **{name: getattr(features, name)[keep] for name in names})
