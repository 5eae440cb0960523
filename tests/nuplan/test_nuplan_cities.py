"""The nuPlan readers on fixtures in nuPlan's real layout, in each of its four cities: all 12 log tables, the
city's map name, version and UTM zone (layers in UTM or in lon/lat, as 3P writers store them), every map layer the
reader reads (a missing required one is named), token lookups and scenario filters, and a closed-loop run."""

from __future__ import annotations

import sqlite3

import numpy as np
import pytest
from fixtures import (
    CITIES,
    LAS_VEGAS,
    anchor_lane,
    ego_start,
    extra_areas,
    extra_crosswalk,
    extra_stop_polygon,
    write_log_and_map,
)

from planners.metrics.functional import score_episode
from planners.rule_based.log_replay import LogReplayPolicy
from planners.sim import rollout
from surround_aug.errors import DataFormatError
from surround_aug.io.nuplan import load_nuplan
from surround_aug.io.nuplan_map import REQUIRED_LAYERS
from surround_aug.io.scenario_filter import ScenarioFilter

#: The 12 tables nuPlan's ORM defines (NUPLAN_SCHEMA.md §1.2).
TABLES = {
    "log", "ego_pose", "lidar", "lidar_pc", "lidar_box", "track", "category", "scene", "scenario_tag",
    "traffic_light_status", "camera", "image",
}  # fmt: skip


@pytest.fixture(scope="module")
def reference(ngsim_scene, nuplan_fixture):
    """The Las Vegas UTM fixture's scenes: every other city must give the same scenes in its own UTM frame."""
    return list(load_nuplan(nuplan_fixture.db))


@pytest.mark.parametrize("srs", [None, 4326], ids=["utm", "lonlat"])
@pytest.mark.parametrize("city", sorted(CITIES))
def test_every_city_reads_back_the_same_scenes(city, srs, ngsim_scene, reference, tmp_path) -> None:
    scene, ego, route = ngsim_scene
    where = CITIES[city]
    fx = write_log_and_map(tmp_path, scene, ego, route, srs=srs, city=where)
    with sqlite3.connect(fx.db) as con:
        tables = {row[0] for row in con.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
        images = con.execute(
            "SELECT COUNT(*) FROM image JOIN ego_pose ON image.ego_pose_token = ego_pose.token"
        ).fetchone()[0]
        epsg = {row[0] for row in con.execute("SELECT DISTINCT epsg FROM ego_pose")}
    assert tables == TABLES and images > 0 and epsg == {where.epsg}
    assert fx.gpkg.parent.parent.name == where.name and fx.gpkg.parent.name == where.version
    scenes = list(load_nuplan(fx.db))
    assert [s.scene_id for s in scenes] == [s.scene_id for s in reference]  # the same tokens
    shift = np.asarray(where.offset) - np.asarray(LAS_VEGAS.offset)
    for got, want in zip(scenes, reference, strict=True):
        np.testing.assert_allclose(got.world_from_scene[:2], want.world_from_scene[:2] + shift, atol=1e-6)
        assert list(got.map.lane_ids) == list(want.map.lane_ids)
        tolerance = 1e-3 if srs == 4326 else 1e-6  # mm after a round trip through lon/lat in the city's zone
        assert np.abs(got.map.centerlines.points - want.map.centerlines.points).max() < tolerance
        assert np.abs(got.map.left_boundaries.points - want.map.left_boundaries.points).max() < tolerance
        np.testing.assert_allclose(got.tracks.position, want.tracks.position, atol=1e-6)
        assert (got.traffic_lights == want.traffic_lights).all()
        np.testing.assert_array_equal(got.route_lanes, want.route_lanes)
    # token lookups and filters: by token, by type, by log name
    token = fx.tag_tokens["stationary_in_traffic"]
    (one,) = load_nuplan(fx.db, scenario_filter=ScenarioFilter(scenario_tokens=(token,)))
    assert one.scene_id == token and one.tags == ("stationary_in_traffic",)
    typed = load_nuplan(fx.db, scenario_filter=ScenarioFilter(scenario_types=("starting_left_turn",)))
    assert [s.scene_id for s in typed] == [fx.tag_tokens["starting_left_turn"]]
    assert list(load_nuplan(fx.db, scenario_filter=ScenarioFilter(log_names=(fx.db.stem,)))) != []


@pytest.mark.parametrize("layer", sorted(REQUIRED_LAYERS))
def test_a_missing_required_layer_is_named(layer, ngsim_scene, tmp_path) -> None:
    scene, ego, route = ngsim_scene
    fx = write_log_and_map(tmp_path, scene, ego, route, omit_layers=(layer,), city=CITIES["boston"])
    with pytest.raises(DataFormatError, match=f"map.gpkg', element '{layer}'"):
        list(load_nuplan(fx.db))


#: The 16 layers of a nuPlan map (NUPLAN_SCHEMA.md §2.3).
LAYERS = {
    "lanes_polygons", "lane_connectors", "gen_lane_connectors_scaled_width_polygons", "baseline_paths", "boundaries",
    "lane_groups_polygons", "lane_group_connectors", "intersections", "stop_polygons", "crosswalks", "walkways",
    "carpark_areas", "road_segments", "generic_drivable_areas", "traffic_lights", "dubins_nodes",
}  # fmt: skip
EXTRA_DRIVABLE = ("road_segments", "generic_drivable_areas", "carpark_areas")


def test_every_layer_of_a_full_map_is_read(ngsim_scene, tmp_path) -> None:
    """A map with all 16 layers (Pittsburgh, lon/lat): the crosswalk and the stop polygon reach the map where they
    were written (the stop line on its lane), each drivable layer's square is drivable and only through that layer,
    a walkway is not drivable."""
    scene, ego, route = ngsim_scene
    city = CITIES["pittsburgh"]
    near = ego_start(scene, ego)
    fx = write_log_and_map(tmp_path / "full", scene, ego, route, srs=4326, city=city, all_layers=True)
    with sqlite3.connect(fx.gpkg) as con:
        assert {row[0] for row in con.execute("SELECT table_name FROM gpkg_contents")} == LAYERS
    full = next(iter(load_nuplan(fx.db)))
    shift = np.asarray(city.offset) - full.world_from_scene[:2]  # the written scene frame -> the read one

    def near_all(got: np.ndarray, want: np.ndarray) -> bool:  # every written corner is a vertex read back (mm)
        return bool((np.linalg.norm(got[:, None] - want[None], axis=-1).min(0) < 1e-3).all())

    (crosswalk,) = [full.map.crosswalks[k] for k in range(len(full.map.crosswalks))]
    assert near_all(crosswalk, extra_crosswalk(scene, near) + shift)
    stop = extra_stop_polygon(scene, near) + shift
    # the reader keeps a stop polygon as its segment across the lane: its midpoint is the polygon's centre
    hits = [
        k
        for k in range(len(full.map.stop_lines))
        if np.linalg.norm(full.map.stop_lines[k].mean(0) - stop.mean(0)) < 0.5
    ]
    assert len(hits) == 1
    lane = full.map.stop_line_lane[hits[0]]
    assert full.map.lane_ids[lane].endswith(f":{int(fx.lane_fid[anchor_lane(scene, near)])}")
    squares = {name: c + shift for name, c in extra_areas(scene, near).items()}
    for name in EXTRA_DRIVABLE:
        assert full.map.drivable_mask(squares[name][None])[0], name
    assert not full.map.drivable_mask(squares["walkways"][None])[0]  # walkways are not drivable
    bare_fx = write_log_and_map(
        tmp_path / "bare", scene, ego, route, srs=4326, city=city, all_layers=True, omit_layers=EXTRA_DRIVABLE
    )
    bare = next(iter(load_nuplan(bare_fx.db)))
    for name in EXTRA_DRIVABLE:
        assert not bare.map.drivable_mask(squares[name][None])[0], name


def test_a_closed_loop_run_in_singapore(ngsim_scene, tmp_path) -> None:
    """Log replay of a scenario read from a Singapore (UTM zone 48) fixture drives as logged: CLS-NR near 1."""
    scene, ego, route = ngsim_scene
    fx = write_log_and_map(tmp_path, scene, ego, route, srs=4326, city=CITIES["singapore"])
    scenarios = list(load_nuplan(fx.db))
    (episode,) = rollout(LogReplayPolicy(), scenarios[:1], horizon_s=5.0)
    scores = score_episode(episode)
    assert scores["no_ego_at_fault_collisions"] == 1.0 and scores["drivable_area_compliance"] == 1.0
    assert scores["score"] > 0.9
