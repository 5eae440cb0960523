"""Small constructors for hand-built scenes (tests, examples, the procedural generator)."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from surround_aug.datatypes.enums import AgentType, TrafficLight
from surround_aug.datatypes.map import MapData, Polylines
from surround_aug.datatypes.scene import Scene
from surround_aug.datatypes.tracks import AgentTracks


def lane_from_centerline(centerline: np.ndarray, width: float = 3.5) -> tuple[np.ndarray, np.ndarray]:
    """Left and right boundaries ``(N, 2)`` at ``width / 2`` either side of a centerline ``(N, 2)``."""
    d = np.gradient(np.asarray(centerline, float), axis=0)
    n = np.stack([-d[:, 1], d[:, 0]], -1) / np.maximum(np.linalg.norm(d, axis=-1, keepdims=True), 1e-9)
    return centerline + n * width / 2.0, centerline - n * width / 2.0


def map_from_centerlines(
    centerlines: Sequence[np.ndarray],
    *,
    width: float = 3.5,
    successors: Sequence[tuple[int, int]] = (),
    left_neighbors: Sequence[tuple[int, int]] = (),
    right_neighbors: Sequence[tuple[int, int]] = (),
    speed_limit: float | Sequence[float] = np.nan,
    is_connector: Sequence[bool] | None = None,
    lane_ids: Sequence[str] | None = None,
    **extra,
) -> MapData:
    """A :class:`MapData` whose lanes have constant ``width`` (m) around the given centerlines."""
    bounds = [lane_from_centerline(np.asarray(c, float), width) for c in centerlines]
    n = len(centerlines)

    def edges(pairs):
        return np.asarray(pairs, np.int64).reshape(-1, 2)

    return MapData(
        lane_ids=np.asarray(lane_ids if lane_ids is not None else [str(i) for i in range(n)]),
        centerlines=Polylines.from_list([np.asarray(c, float) for c in centerlines]),
        left_boundaries=Polylines.from_list([b[0] for b in bounds]),
        right_boundaries=Polylines.from_list([b[1] for b in bounds]),
        successors=edges(successors),
        left_neighbors=edges(left_neighbors),
        right_neighbors=edges(right_neighbors),
        is_connector=np.zeros(n, bool) if is_connector is None else np.asarray(is_connector, bool),
        speed_limit=np.broadcast_to(np.asarray(speed_limit, float), (n,)).copy(),
        **extra,
    )


def straight_road(num_lanes: int = 2, length: float = 400.0, width: float = 3.5, x0: float = -100.0) -> MapData:
    """Parallel lanes along +x, lane 0 at y=0, lane k at y = k * width (to the left)."""
    xs = np.linspace(x0, x0 + length, 41)
    centers = [np.stack([xs, np.full_like(xs, k * width)], -1) for k in range(num_lanes)]
    left = [(k, k + 1) for k in range(num_lanes - 1)]
    right = [(k + 1, k) for k in range(num_lanes - 1)]
    return map_from_centerlines(centers, width=width, left_neighbors=left, right_neighbors=right)


def tracks_from_positions(
    positions: np.ndarray,
    dt: float,
    *,
    valid: np.ndarray | None = None,
    size: tuple[float, float] = (4.8, 2.0),
    agent_type: Sequence[int] | None = None,
    heading: np.ndarray | None = None,
) -> AgentTracks:
    """Tracks ``(A, T)`` from positions ``(A, T, 2)``: velocity by finite differences,
    heading from the direction of motion (held when still) unless given."""
    positions = np.asarray(positions, float)
    a, t = positions.shape[:2]
    velocity = np.gradient(positions, dt, axis=1) if t > 1 else np.zeros_like(positions)
    if heading is None:
        heading = np.arctan2(velocity[..., 1], velocity[..., 0])
        moving = np.linalg.norm(velocity, axis=-1) > 0.05
        # hold the last moving heading (0 before the first move): index of the last moving step so far
        last = np.maximum.accumulate(np.where(moving, np.arange(t)[None], -1), axis=1)
        heading = np.where(last >= 0, np.take_along_axis(heading, np.maximum(last, 0), axis=1), 0.0)
    return AgentTracks(
        position=positions,
        heading=np.asarray(heading, float),
        velocity=velocity,
        size=np.broadcast_to(np.asarray(size, float), (a, t, 2)).copy(),
        valid=np.ones((a, t), bool) if valid is None else np.asarray(valid, bool),
        agent_type=np.asarray(agent_type if agent_type is not None else [AgentType.VEHICLE] * a, np.int8),
        track_id=np.asarray([str(i) for i in range(a)]),
    )


def scene_from_tracks(
    tracks: AgentTracks, map_data: MapData, dt: float = 0.1, expert_index: int = 0, scene_id: str = "test", **kw
) -> Scene:
    """A :class:`Scene` with all traffic lights UNKNOWN and timestamps ``k * dt``."""
    t = tracks.num_steps
    lights = np.full((map_data.num_lanes, t), TrafficLight.UNKNOWN, np.int8)
    return Scene(
        scene_id=scene_id,
        source=kw.pop("source", "handmade"),
        dt=dt,
        timestamps=np.arange(t) * dt,
        tracks=tracks,
        map=map_data,
        traffic_lights=kw.pop("traffic_lights", lights),
        expert_index=expert_index,
        **kw,
    )
