"""PLUTO's red-light cut of the ego's training target (spec §1.3): the GT future stops where the ego enters a lane
that is RED at the current step.

A recorded driver who waits at a red light and goes when it turns green drives, in the sample's own frame of
time, into a lane whose light is red *now*. PLUTO invalidates the ego's future from that step on, so the
planner learns to stop at the light it sees, not to anticipate the log's phase change. Lanes the ego already
occupies at the current step are exempt (it is already past the stop line).
"""

from __future__ import annotations

import numpy as np
import shapely

from planners.features.cost_map import lane_outlines, ring_polygons
from surround_aug.datatypes.enums import TrafficLight
from surround_aug.datatypes.sample import Sample


def red_light_entry(sample: Sample) -> int | None:
    """Index into the future steps (``0`` = the step after the current one) of the first valid future ego
    centre inside a lane that is RED at the current step and does not hold the ego now; None when it never enters
    one. Lanes are those of the route when the sample has one, else every lane. Frame: the sample's own."""
    cur = sample.current
    red = np.flatnonzero(sample.traffic_lights[:, cur] == TrafficLight.RED)
    if len(sample.route_lanes):
        red = np.intersect1d(red, sample.route_lanes)
    if len(red) == 0:
        return None
    polygons = ring_polygons(*lane_outlines(sample.map, red))
    tracks = sample.tracks
    now = tracks.position[0, cur]
    polygons = polygons[~shapely.intersects_xy(polygons, now[0], now[1])]
    if len(polygons) == 0:
        return None
    future = tracks.position[0, cur + 1 :]
    valid = tracks.valid[0, cur + 1 :]
    inside = shapely.intersects_xy(polygons[None, :], future[:, 0:1], future[:, 1:2]).any(-1) & valid
    hits = np.flatnonzero(inside)
    return int(hits[0]) if len(hits) else None
