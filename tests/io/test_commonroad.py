"""CommonRoad 2020a reader on a hand-written scenario with known answers."""

from __future__ import annotations

import gzip

import numpy as np
import pytest
from cr_xml import lanelet, obstacle, scenario, state

from surround_aug.datatypes import AgentType, TrafficLight
from surround_aug.errors import DataFormatError
from surround_aug.io.commonroad import is_commonroad, load_commonroad

G, Y, R, U = TrafficLight.GREEN, TrafficLight.YELLOW, TrafficLight.RED, TrafficLight.UNKNOWN


@pytest.fixture()
def scene(tmp_path):
    path = tmp_path / "TEST_1_T-1.xml"
    path.write_text(scenario())
    return load_commonroad(path)


def test_map(scene):
    m = scene.map
    assert m.lane_ids.tolist() == ["10", "11", "12", "13", "14"]
    np.testing.assert_allclose(m.centerlines[1], [[10, 0], [20, 0], [30, 0]])
    np.testing.assert_allclose(m.left_boundaries[0], [[0, 2], [10, 2]])
    # successor 10->11 is given twice (successor and predecessor): one edge
    assert m.successors.tolist() == [[0, 1], [1, 4]]
    assert m.left_neighbors.tolist() == [[0, 2]]  # opposite-direction 13 is not a neighbour
    assert m.right_neighbors.tolist() == [[2, 0]]
    assert m.is_connector.tolist() == [False, False, False, False, True]
    np.testing.assert_allclose(m.speed_limit, [13.4112, 11.176, np.nan, np.nan, np.nan])  # lowest sign wins
    np.testing.assert_allclose(m.stop_lines, [[[30, 2], [30, -2]]])  # no points: end of the lanelet
    assert m.stop_line_lane.tolist() == [1]


def test_traffic_lights(scene):
    # cycle green 3, yellow 1, red 2 steps, offset 1: phase (t - 1) mod 6
    expected = [R, G, G, G, Y, R, R, G]
    assert scene.traffic_lights.shape == (5, 8)
    assert scene.traffic_lights[1].tolist() == expected  # the lanelet referencing the light
    assert scene.traffic_lights[4].tolist() == expected  # its left-turn connector, light direction 'left'
    assert (scene.traffic_lights[[0, 2, 3]] == U).all()


def test_tracks(scene):
    tr = scene.tracks
    assert scene.scene_id == "TEST_1_T-1" and scene.source == "commonroad" and scene.expert_index == -1
    assert scene.dt == 0.1 and scene.num_steps == 8
    np.testing.assert_allclose(scene.timestamps, np.arange(8) * 0.1)
    assert tr.track_id.tolist() == ["100", "101", "102"]
    assert tr.agent_type.tolist() == [AgentType.VEHICLE, AgentType.PEDESTRIAN, AgentType.BICYCLE]
    assert tr.valid[0].all()
    assert tr.valid[1].tolist() == [False, False, True, True, True, False, False, False]
    assert tr.valid[2].tolist() == [True] * 3 + [False] * 5
    np.testing.assert_allclose(tr.position[0, :, 0], 2.0 * np.arange(8))
    np.testing.assert_allclose(tr.velocity[0], np.tile([20.0, 0.0], (8, 1)), atol=1e-12)
    np.testing.assert_allclose(tr.heading[1, 2:5], 1.55)  # interval midpoint
    np.testing.assert_allclose(tr.velocity[1, 3], [np.cos(1.55), np.sin(1.55)])  # speed 1 along the heading
    np.testing.assert_allclose(tr.size[2, 0], [1.8, 0.7])
    assert scene.tags == ("urban", "intersection")


def test_gzip_detected_from_content(tmp_path):
    plain = scenario().encode()
    gz = tmp_path / "a.xml.gz"
    gz.write_bytes(gzip.compress(plain))
    odd = tmp_path / "b.xml"  # gzip content behind a plain suffix
    odd.write_bytes(gzip.compress(plain))
    assert is_commonroad(gz) and is_commonroad(odd)
    assert load_commonroad(gz).num_agents == load_commonroad(odd).num_agents == 3
    other = tmp_path / "c.xml"
    other.write_text("<osm></osm>")
    assert not is_commonroad(other)


def test_unequal_bounds_are_an_error(tmp_path):
    bad = lanelet(10, [(0, 2), (5, 2), (10, 2)], [(0, -2), (10, -2)])
    path = tmp_path / "x.xml"
    path.write_text(scenario(lanelets=bad, obstacles=obstacle(1, "car", [state(0, 0, 0, 0, 1)])))
    with pytest.raises(
        DataFormatError,
        match=r"x\.xml', element 'lanelet 10': leftBound has 3 points and "
        r"rightBound 2",
    ):
        load_commonroad(path)


def test_unknown_type_and_dangling_ref(tmp_path):
    path = tmp_path / "x.xml"
    path.write_text(scenario(obstacles=obstacle(7, "train", [state(0, 0, 0, 0, 1)])))
    with pytest.raises(DataFormatError, match=r"element 'dynamicObstacle 7/type': unsupported obstacle type 'train'"):
        load_commonroad(path)
    lanes = lanelet(10, [(0, 2), (10, 2)], [(0, -2), (10, -2)], '<successor ref="99"/>')
    path.write_text(scenario(lanelets=lanes, obstacles=""))
    with pytest.raises(DataFormatError, match="refers to lanelet 99, which is not in the file"):
        load_commonroad(path)


def test_duplicate_time_step(tmp_path):
    path = tmp_path / "x.xml"
    path.write_text(scenario(obstacles=obstacle(7, "car", [state(0, 0, 0, 0, 1), state(0, 1, 0, 0, 1)])))
    with pytest.raises(DataFormatError, match="two states share a time step"):
        load_commonroad(path)
