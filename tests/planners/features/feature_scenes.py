"""Hand-built scenes for the featurizer / contrastive tests (tiny arrays, known answers)."""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes import Sample, SampleWindow
from surround_aug.datatypes.builders import (
    map_from_centerlines,
    scene_from_tracks,
    straight_road,
    tracks_from_positions,
)
from surround_aug.datatypes.enums import TrafficLight
from surround_aug.windows import make_sample

DT = 0.1
T = 101
CURRENT = 20
WINDOW = SampleWindow()


def line(x0: float, x1: float, y: float = 0.0, n: int = 41) -> np.ndarray:
    xs = np.linspace(x0, x1, n)
    return np.stack([xs, np.full_like(xs, y)], -1)


def constant_velocity(x0: float, y0: float, vx: float, vy: float = 0.0) -> np.ndarray:
    """``(T, 2)`` positions at constant velocity; the pose at step ``CURRENT`` is ``(x0, y0)``."""
    t = (np.arange(T) - CURRENT) * DT
    return np.stack([x0 + vx * t, y0 + vy * t], -1)


def sample_from(positions: list[np.ndarray], map_data, route=(0,), valid=None, lights=None, **kw) -> Sample:
    tracks = tracks_from_positions(np.stack(positions), DT, valid=valid, **kw)
    extra = {} if lights is None else {"traffic_lights": lights}
    scene = scene_from_tracks(tracks, map_data, DT, route_lanes=np.asarray(route, np.int64), **extra)
    return make_sample(scene, CURRENT, WINDOW)


def highway_sample(ego_speed: float = 10.0, lead_gap: float = 16.0) -> Sample:
    """Two-lane straight road; ego on lane 0 at (0, 0); a slower leader on lane 0; two agents on lane 1."""
    return sample_from(
        [
            constant_velocity(0.0, 0.0, ego_speed),
            constant_velocity(lead_gap, 0.0, 8.0),
            constant_velocity(-15.0, 3.5, 12.0),
            constant_velocity(-40.0, 3.5, 10.0),
        ],
        straight_road(2),
    )


def t_junction_map(extra_dead_end: bool = False):
    """Lane 0 along +x to (0, 0); connector 1 straight to (30, 0) then lane 3 to (150, 0); connector 2 a left
    quarter circle (radius 10) to (10, 10) then lane 4 up to (10, 130). Optional connector 5: 20 m dead end."""
    theta = np.linspace(-np.pi / 2, 0.0, 21)
    arc = np.stack([10 * np.cos(theta), 10 + 10 * np.sin(theta)], -1)  # (0, 0) -> (10, 10), heading 0 -> pi/2
    up = np.stack([np.full(41, 10.0), np.linspace(10, 130, 41)], -1)
    centers = [line(-60, 0), line(0, 30, n=11), arc, line(30, 150), up]
    succ = [(0, 1), (0, 2), (1, 3), (2, 4)]
    conn = [False, True, True, False, False]
    if extra_dead_end:
        theta2 = np.linspace(np.pi / 2, 0.0, 21)
        right = np.stack([20 * np.cos(theta2), -20 + 20 * np.sin(theta2)], -1)[:8]  # a short right turn
        centers.append(right)
        succ.append((0, 5))
        conn.append(True)
    limits = [13.9, np.nan, np.nan, 13.9, 13.9] + [np.nan] * extra_dead_end
    return map_from_centerlines(centers, successors=succ, is_connector=conn, speed_limit=limits)


def red_light_sample(ego_speed: float = 0.0) -> Sample:
    """Ego waiting at (-5, 0) before connectors 1 and 2 of the T-junction; connector 1 (straight) is RED."""
    m = t_junction_map()
    lights = np.full((m.num_lanes, T), TrafficLight.UNKNOWN, np.int8)
    lights[1] = TrafficLight.RED
    ego = constant_velocity(-5.0, 0.0, ego_speed)
    return sample_from([ego], m, route=(0, 1, 3), lights=lights, heading=np.zeros((1, T)))
