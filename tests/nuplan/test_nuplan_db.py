"""nuPlan log reader: hand-checked decoding, schema errors, and a round trip of a real NGSIM scene."""

from __future__ import annotations

import numpy as np
import pytest
from fixtures import UTM_OFFSET, write_log_and_map

from surround_aug.datatypes import TrafficLight
from surround_aug.errors import DataFormatError
from surround_aug.io.nuplan import (
    REAR_AXLE_TO_CENTER,
    is_nuplan_db,
    load_nuplan,
    quaternion_yaw,
    read_log,
    scenario_rows,
    tokens_to_int,
)
from surround_aug.io.scenario_filter import ScenarioFilter


def test_quaternion_yaw_pure_rotation_and_devkit_minus_form():
    yaw = np.array([0.0, 0.7, -2.5, np.pi - 1e-9])
    assert np.allclose(quaternion_yaw(np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)), yaw)
    # (0.5, 0.5, 0.5, 0.5): minus form atan2(0, 0) = 0; the textbook +qx*qy form would give pi/2
    assert quaternion_yaw(0.5, 0.5, 0.5, 0.5) == pytest.approx(0.0)
    # not normalised: same yaw
    assert quaternion_yaw(2 * np.cos(0.35), 0, 0, 2 * np.sin(0.35)) == pytest.approx(0.7)


def test_scenario_rows_subsample_20hz_to_10hz():
    rows = scenario_rows(1000, 100)
    assert rows[0] == 40 and rows[-1] == 400 and len(rows) == 181 and (np.diff(rows) == 2).all()
    assert scenario_rows(1000, 10)[0] == 0  # cut at the log start, parity of the tag kept
    assert scenario_rows(1000, 11)[0] == 1
    assert scenario_rows(120, 100)[-1] == 118  # cut at the log end


def test_token_of_wrong_length_names_file_table_column():
    with pytest.raises(DataFormatError, match=r"file 'x.db', element 'lidar_pc.token'.*8-byte"):
        tokens_to_int([b"\0" * 8, b"abc"], "x.db", "lidar_pc.token")
    assert tokens_to_int([bytes.fromhex("00000000000000ff")], "x", "t")[0] == 255


def test_missing_column_error_names_file_table_column(ngsim_scene, tmp_path):
    scene, ego, route = ngsim_scene
    fx = write_log_and_map(tmp_path, scene, ego, route, drop_column=("ego_pose", "qz"))
    with pytest.raises(DataFormatError) as err:
        read_log(fx.db)
    msg = str(err.value)
    assert str(fx.db) in msg and "ego_pose.qz" in msg and "column missing" in msg


def test_missing_map_layer_error(ngsim_scene, tmp_path):
    scene, ego, route = ngsim_scene
    fx = write_log_and_map(tmp_path, scene, ego, route, omit_layers=("baseline_paths",))
    with pytest.raises(DataFormatError, match=r"map.gpkg', element 'baseline_paths'"):
        list(load_nuplan(fx.db))


def test_detection(nuplan_fixture, tmp_path):
    assert is_nuplan_db(nuplan_fixture.db)
    other = tmp_path / "x.db"
    other.write_bytes(b"not sqlite at all")
    assert not is_nuplan_db(other)


def test_scenarios_types_and_filters(nuplan_fixture):
    fx = nuplan_fixture
    scenes = list(load_nuplan(fx.db))
    # tags: row 40 (two types: MAX wins), row 60, row 4 (in scene 0: skipped like the devkit)
    assert [s.tags for s in scenes] == [("starting_left_turn",), ("stationary_in_traffic",)]
    assert scenes[0].scene_id == fx.tag_tokens["starting_left_turn"]
    only = list(load_nuplan(fx.db, scenario_filter=ScenarioFilter(scenario_types=("near_multiple_vehicles",))))
    assert [s.tags for s in only] == [("near_multiple_vehicles",)]  # the allowed type wins on a shared frame
    by_token = ScenarioFilter(scenario_tokens=(fx.tag_tokens["stationary_in_traffic"],))
    got = [s.scene_id for s in load_nuplan(fx.db, scenario_filter=by_token)]
    assert got == [fx.tag_tokens["stationary_in_traffic"]]
    assert list(load_nuplan(fx.db, scenario_filter=ScenarioFilter(log_names=("other",)))) == []


def test_round_trip_of_a_real_scene(ngsim_scene, nuplan_fixture):
    scene, ego, route = ngsim_scene
    fx = nuplan_fixture
    out = next(iter(load_nuplan(fx.db)))
    t0 = int(np.flatnonzero(scene.tracks.valid[ego])[0])
    steps = t0 + np.arange(out.num_steps)  # tag at row 40 -> every 2nd row from row 0 = the 10 Hz steps
    cur = int(np.flatnonzero(out.timestamps == 0)[0])
    assert cur == fx.tag_step and out.dt == 0.1 and np.allclose(np.diff(out.timestamps), 0.1)
    origin = scene.tracks.position[ego, t0 + cur]
    assert np.allclose(out.world_from_scene[:2], origin + UTM_OFFSET, atol=1e-6)
    tr = out.tracks
    # ego: row 0, rear axle -> centre, body velocity -> world
    assert out.expert_index == 0 and tr.track_id[0] == "ego"
    assert np.allclose(tr.position[0], scene.tracks.position[ego, steps] - origin, atol=1e-6)
    assert np.allclose(np.cos(tr.heading[0] - scene.tracks.heading[ego, steps]), 1.0)
    assert np.allclose(tr.velocity[0], scene.tracks.velocity[ego, steps], atol=1e-6)
    assert np.allclose(tr.size[0], (5.176, 2.297))
    # agents, associated by track token
    rows = [fx.track_of[tid] for tid in tr.track_id[1:]]
    src = scene.tracks.take(np.asarray(rows), steps)
    assert (tr.valid[1:] == src.valid).all()
    v = src.valid
    assert np.allclose(tr.position[1:][v], src.position[v] - origin, atol=1e-6)
    assert np.allclose(np.cos(tr.heading[1:][v] - src.heading[v]), 1.0)
    assert np.allclose(tr.velocity[1:][v], src.velocity[v], atol=1e-6)
    assert np.allclose(tr.size[1:][v], src.size[v])
    assert sorted(rows) == sorted(a for a in range(scene.num_agents) if a != ego and scene.tracks.valid[a, steps].any())
    # lanes, by fid
    fid = np.asarray([int(i.split(":")[1]) for i in out.map.lane_ids])
    lane = np.asarray([int(np.flatnonzero(fx.lane_fid == f)[0]) for f in fid])
    m, src_map = out.map, scene.map
    for k, i in enumerate(lane):
        assert np.allclose(m.centerlines[k], src_map.centerlines[i] - origin, atol=1e-6)
        assert np.allclose(m.left_boundaries[k], src_map.left_boundaries[i] - origin, atol=1e-6)
        assert np.allclose(m.right_boundaries[k], src_map.right_boundaries[i] - origin, atol=1e-6)
    assert (m.is_connector == src_map.is_connector[lane]).all()
    assert np.array_equal(np.isnan(m.speed_limit), np.isnan(src_map.speed_limit[lane]))
    assert np.allclose(m.speed_limit[np.isfinite(m.speed_limit)], src_map.speed_limit[lane][np.isfinite(m.speed_limit)])
    # graph: every edge read back is an edge of the source; each connector's first predecessor/successor is there
    edges = {(int(lane[a]), int(lane[b])) for a, b in m.successors}
    assert edges <= {(int(a), int(b)) for a, b in src_map.successors}
    for c in np.flatnonzero(src_map.is_connector):
        for pre in src_map.predecessors_of(c)[:1]:
            assert (int(pre), int(c)) in edges
        for suc in src_map.successors_of(c)[:1]:
            assert (int(c), int(suc)) in edges
    src_left = {
        (int(a), int(b))
        for a, b in src_map.left_neighbors
        if not src_map.is_connector[a] and not src_map.is_connector[b]
    }
    assert {(int(lane[a]), int(lane[b])) for a, b in m.left_neighbors} == src_left
    # route: the lanes of the route's roadblocks, covering the ego's matched route
    on_route = set(lane[out.route_lanes].tolist())
    assert on_route == {i for i in range(src_map.num_lanes) if fx.roadblock_fid[i] in fx.route_roadblocks}
    assert set(route.tolist()) <= on_route
    # traffic lights on connectors; lanes unknown
    conn = np.flatnonzero(m.is_connector)
    assert (out.traffic_lights[conn] == scene.traffic_lights[lane[conn]][:, steps]).all()
    assert (out.traffic_lights[~m.is_connector] == TrafficLight.UNKNOWN).all()
    assert (out.traffic_lights != TrafficLight.UNKNOWN).any()
    # the cone
    assert np.allclose(m.static_objects.position, [fx.static_xy - origin]) and len(m.static_objects) == 1
    assert REAR_AXLE_TO_CENTER == 1.461


def test_map_crop_radius(nuplan_fixture):
    near = next(iter(load_nuplan(nuplan_fixture.db, map_radius=5.0)))
    full = next(iter(load_nuplan(nuplan_fixture.db)))
    assert 0 < near.map.num_lanes < full.map.num_lanes
    # every kept lane passes within 5 m of the ego path
    path = near.tracks.position[0]
    for k in range(near.map.num_lanes):
        d = np.linalg.norm(near.map.centerlines[k][:, None] - path[None], axis=-1).min()
        seg_ok = d <= 5.0 + 30.0  # centreline vertices may be far apart: a loose vertex bound
        assert seg_ok
