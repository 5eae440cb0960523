"""Argoverse 2 reader on a hand-built scenario (parquet written here) with known answers."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from surround_aug.datatypes import AgentType, TrafficLight
from surround_aug.errors import DataFormatError
from surround_aug.io.argoverse2 import is_argoverse2, is_argoverse2_map, load_argoverse2

SID = "abc-123"


def _pt(x, y):
    return {"x": x, "y": y, "z": 1.0}


def write_scenario(folder, rows=None, raw_map=None):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    if rows is None:
        rows = []
        for t in range(5):  # AV along +x from (100, 50); a pedestrian from t=2; a static car
            rows.append(("AV", "vehicle", t, 100.0 + 2 * t, 50.0, 0.0, 20.0, 0.0))
            rows.append(("static-1", "static", t, 110.0, 53.5, 3.0, 0.0, 0.0))
        for t in range(2, 5):
            rows.append(("p7", "pedestrian", t, 105.0, 45.0 + t, np.pi / 2, 0.0, 1.0))
    names = ("track_id", "object_type", "timestep", "position_x", "position_y", "heading", "velocity_x", "velocity_y")
    cols = {n: [r[i] for r in rows] for i, n in enumerate(names)}
    cols["scenario_id"] = [SID] * len(rows)
    cols["observed"] = [True] * len(rows)
    pq.write_table(pa.table(cols), folder / f"scenario_{SID}.parquet")
    if raw_map is None:
        raw_map = {
            "lane_segments": {
                "1": {
                    "centerline": [_pt(90, 50), _pt(120, 50)],
                    "left_lane_boundary": [_pt(90, 52), _pt(120, 52)],
                    "right_lane_boundary": [_pt(90, 48), _pt(105, 48), _pt(120, 48)],
                    "is_intersection": False,
                    "successors": [2, 999],
                    "predecessors": [],
                    "left_neighbor_id": 3,
                    "right_neighbor_id": None,
                },
                "2": {
                    "centerline": [_pt(120, 50), _pt(140, 55)],
                    "left_lane_boundary": [_pt(120, 52), _pt(140, 57)],
                    "right_lane_boundary": [_pt(120, 48), _pt(140, 53)],
                    "is_intersection": True,
                    "successors": [],
                    "predecessors": [1],
                    "left_neighbor_id": None,
                    "right_neighbor_id": None,
                },
                "3": {
                    "centerline": [_pt(120, 54), _pt(90, 54)],
                    "left_lane_boundary": [_pt(120, 52), _pt(90, 52)],
                    "right_lane_boundary": [_pt(120, 56), _pt(90, 56)],
                    "is_intersection": False,
                    "successors": [],
                    "predecessors": [],
                    "left_neighbor_id": 1,
                    "right_neighbor_id": None,
                },
            },
            "drivable_areas": {"5": {"area_boundary": [_pt(80, 40), _pt(150, 40), _pt(150, 60), _pt(80, 40)]}},
            "pedestrian_crossings": {
                "6": {"edge1": [_pt(104, 40), _pt(104, 60)], "edge2": [_pt(106, 40), _pt(106, 60)]}
            },
        }
    (folder / f"log_map_archive_{SID}.json").write_text(json.dumps(raw_map))
    return folder


def test_scenario(tmp_path):
    folder = write_scenario(tmp_path)
    scene = load_argoverse2(folder)
    assert scene.scene_id == SID and scene.source == "argoverse2" and scene.dt == 0.1
    tr = scene.tracks
    assert tr.track_id.tolist() == ["AV", "p7", "static-1"]  # sorted ids
    assert scene.expert_index == 0
    assert tr.agent_type.tolist() == [AgentType.VEHICLE, AgentType.PEDESTRIAN, AgentType.VEHICLE]
    np.testing.assert_allclose(scene.world_from_scene, [100.0, 50.0, 0.0])  # the AV starts at the origin
    np.testing.assert_allclose(tr.position[0, :, 0], 2.0 * np.arange(5))
    np.testing.assert_allclose(tr.position[1, 2], [5.0, -3.0])
    assert tr.valid[1].tolist() == [False, False, True, True, True]
    np.testing.assert_allclose(tr.size[1, 2], [0.5, 0.5])
    np.testing.assert_allclose(tr.size[2, 0], [4.5, 2.0])
    np.testing.assert_allclose(tr.velocity[1, 3], [0.0, 1.0])
    m = scene.map
    assert m.lane_ids.tolist() == ["1", "2", "3"]
    np.testing.assert_allclose(m.centerlines[0], [[-10, 0], [20, 0]])
    assert m.successors.tolist() == [[0, 1]]  # 999 lies outside the map crop
    assert m.left_neighbors.tolist() == []  # lane 3 drives the other way
    assert m.is_connector.tolist() == [False, True, False]
    assert np.isnan(m.speed_limit).all()
    np.testing.assert_allclose(m.crosswalks[0], [[4, -10], [4, 10], [6, 10], [6, -10]])
    np.testing.assert_allclose(m.drivable_areas[0], [[-20, -10], [50, -10], [50, 10]])  # closing point dropped
    assert (scene.traffic_lights == TrafficLight.UNKNOWN).all() and scene.traffic_lights.shape == (3, 5)
    parquet = folder / f"scenario_{SID}.parquet"
    assert load_argoverse2(parquet).num_agents == 3
    assert is_argoverse2(parquet) and is_argoverse2_map(folder / f"log_map_archive_{SID}.json")


def test_missing_map_and_unknown_type(tmp_path):
    write_scenario(tmp_path)
    (tmp_path / f"log_map_archive_{SID}.json").unlink()
    with pytest.raises(DataFormatError, match="map file is missing"):
        load_argoverse2(tmp_path)
    write_scenario(
        tmp_path, rows=[("AV", "vehicle", 0, 0.0, 0.0, 0.0, 0.0, 0.0), ("x", "spaceship", 0, 0.0, 0.0, 0.0, 0.0, 0.0)]
    )
    with pytest.raises(DataFormatError, match=r"element 'column object_type': unsupported types \['spaceship'\]"):
        load_argoverse2(tmp_path)


def test_no_ego(tmp_path):
    write_scenario(tmp_path, rows=[("x", "vehicle", 0, 0.0, 0.0, 0.0, 0.0, 0.0)])
    with pytest.raises(DataFormatError, match="no 'AV' track"):
        load_argoverse2(tmp_path)


def test_pyarrow_missing_says_what_to_install(tmp_path, monkeypatch):
    write_scenario(tmp_path)
    monkeypatch.setitem(sys.modules, "pyarrow.parquet", None)
    with pytest.raises(ImportError, match=r"pip install 'surround-aug\[av2\]'"):
        load_argoverse2(tmp_path)
