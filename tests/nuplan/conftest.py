"""Fixtures of the nuPlan / PLUTO adapter tests: a real NGSIM scene written as a nuPlan log + map."""

from __future__ import annotations

import numpy as np
import pytest
from fixtures import write_log_and_map

from surround_aug.io.commonroad import load_commonroad
from surround_aug.route import match_route

NGSIM_SCENE = "commonroad_ngsim/lankershim/USA_Lanker-2_8_T-1.xml.gz"


@pytest.fixture(scope="session")
def ngsim_scene(shared_data):
    """A Lankershim scene (101 steps, 116 lanelets, 25 connectors, traffic lights) and its ego row."""
    scene = load_commonroad(shared_data / NGSIM_SCENE)
    ego = int(np.argmax(scene.tracks.valid.sum(1)))
    valid = scene.tracks.valid[ego]
    route = match_route(scene.map, scene.tracks.position[ego][valid], scene.tracks.heading[ego][valid])
    return scene, ego, route


@pytest.fixture(scope="session")
def nuplan_fixture(ngsim_scene, tmp_path_factory):
    scene, ego, route = ngsim_scene
    return write_log_and_map(tmp_path_factory.mktemp("nuplan"), scene, ego, route)
