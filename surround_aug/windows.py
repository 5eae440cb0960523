"""Samples cut from scenes: the steps that give a valid window, the expert of a window, and the crop itself.

A sample's route is the scene's when the ego is the recorded expert, else it is map-matched from the ego's logged
path (:func:`surround_aug.route.match_route`), so this lives beside the route matching, not among the containers.
"""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes.enums import AgentType
from surround_aug.datatypes.sample import Provenance, Sample, SampleWindow
from surround_aug.datatypes.scene import Scene
from surround_aug.route import match_route

__all__ = ["designate_expert", "fully_observed", "make_sample", "sample_steps", "windows_observed"]


def fully_observed(valid: np.ndarray, start: int, stop: int) -> np.ndarray:
    """``(A,)`` bool: valid at every step of ``[start, stop)``."""
    return valid[:, start:stop].all(axis=1)


def designate_expert(scene: Scene, current_step: int, window: SampleWindow) -> int:
    """The expert row of a sample window, or -1 if there is none.

    Rule: the scene's recorded expert if it has one and it is observed over the
    whole window. Otherwise (CommonRoad NGSIM, where the logging vehicle was
    removed) the vehicle observed over the whole window that is nearest the
    scene origin at the current step: the scenes are centred on where the
    removed ego started, so this is the vehicle closest to the logging
    vehicle's viewpoint.
    """
    start, stop = current_step - window.current, current_step + window.future_steps + 1
    if start < 0 or stop > scene.num_steps:
        return -1
    observed = fully_observed(scene.tracks.valid, start, stop)
    if scene.expert_index >= 0:
        return scene.expert_index if observed[scene.expert_index] else -1
    candidates = observed & (scene.tracks.agent_type == AgentType.VEHICLE)
    if not candidates.any():
        return -1
    dist = np.linalg.norm(scene.tracks.position[:, current_step], axis=-1)
    return int(np.argmin(np.where(candidates, dist, np.inf)))


def windows_observed(valid: np.ndarray, starts: np.ndarray, length: int) -> np.ndarray:
    """``(A, K)`` bool: agent valid at every step of ``[starts[k], starts[k] + length)``, from ``valid (A, T)``.

    One cumulative sum over the steps; every window must lie inside ``[0, T)``.
    """
    counts = np.zeros((valid.shape[0], valid.shape[1] + 1), np.int64)
    np.cumsum(valid, axis=1, out=counts[:, 1:])
    return (counts[:, starts + length] - counts[:, starts]) == length


def sample_steps(scene: Scene, window: SampleWindow) -> np.ndarray:
    """Current steps ``(K,)`` int64 of the scene that give a valid sample: the window fits and
    :func:`designate_expert` finds an expert (vectorized over steps and agents)."""
    first = window.current
    last = scene.num_steps - window.future_steps - 1
    steps = np.arange(first, last + 1, window.stride, dtype=np.int64)
    if len(steps) == 0:
        return steps
    observed = windows_observed(scene.tracks.valid, steps - window.current, window.num_steps)
    if scene.expert_index >= 0:
        ok = observed[scene.expert_index]
    else:
        ok = (observed & (scene.tracks.agent_type == AgentType.VEHICLE)[:, None]).any(axis=0)
    return steps[ok]


def make_sample(scene: Scene, current_step: int, window: SampleWindow, ego: int | None = None) -> Sample:
    """Crop ``scene`` to the window around ``current_step``, with ``ego`` (default: the expert) in row 0.

    Agents never observed inside the window are dropped. The route is the
    scene's recorded route when the ego is the recorded expert, otherwise it is
    map-matched from the ego's logged path (:func:`surround_aug.route.match_route`).
    """
    expert = designate_expert(scene, current_step, window)
    if expert < 0:
        raise ValueError(f"scene '{scene.scene_id}': no expert is observed over the window around step {current_step}")
    ego = expert if ego is None else ego
    start, stop = current_step - window.current, current_step + window.future_steps + 1
    present = scene.tracks.valid[:, start:stop].any(axis=1)
    present[ego] = True
    others = np.flatnonzero(present)
    others = others[others != ego]
    order = np.concatenate([[ego], others])
    tracks = scene.tracks.take(order, slice(start, stop))
    expert_row = int(np.flatnonzero(order == expert)[0]) if expert in order else -1
    if ego == scene.expert_index and len(scene.route_lanes):
        route = scene.route_lanes
    else:
        route = match_route(scene.map, tracks.position[0], tracks.heading[0])
    return Sample(
        tracks=tracks,
        map=scene.map,
        traffic_lights=scene.traffic_lights[:, start:stop],
        route_lanes=route,
        dt=scene.dt,
        window=window,
        provenance=Provenance(
            scene_id=scene.scene_id,
            current_step=int(current_step),
            expert_track_id=str(scene.tracks.track_id[expert]),
            ego_track_id=str(scene.tracks.track_id[ego]),
            augmented=ego != expert,
        ),
        expert_row=expert_row,
        source=scene.source,
        tags=scene.tags,
    )
