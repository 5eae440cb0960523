"""GeoPackage map reader: UTM projection against PROJ's numbers, GPKG headers, EPSG:4326 maps, YAML filters."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from fixtures import gpkg_blob, write_log_and_map

from surround_aug.errors import DataFormatError
from surround_aug.io.nuplan import load_nuplan
from surround_aug.io.nuplan_map import gpkg_to_wkb, parse_utm_crs, utm_forward
from surround_aug.io.scenario_filter import ScenarioFilter

#: (epsg zone, lat, lon) -> (easting, northing) m, computed once with pyproj 3.7.2 (PROJ) EPSG:4326 -> EPSG:326NN.
PROJ_REFERENCE = [
    (11, 36.1147, -115.1728, 664450.9751, 3998216.3353),
    (11, 36.0, -117.0, 500000.0000, 3983948.4533),
    (11, 36.2, -114.5, 724770.5106, 4009028.9870),
    (19, 42.336, -71.05, 331116.5295, 4689118.2242),
    (19, 42.0, -72.9, 176984.8534, 4657138.3166),
    (48, 1.2994, 103.7876, 365114.5713, 143655.3553),
    (17, 40.4406, -79.9959, 585156.9623, 4477145.4200),
]


@pytest.mark.parametrize(("zone", "lat", "lon", "east", "north"), PROJ_REFERENCE)
def test_utm_forward_matches_proj(zone, lat, lon, east, north):
    e, n = utm_forward(np.array([lon]), np.array([lat]), zone)
    assert abs(e[0] - east) < 1e-3 and abs(n[0] - north) < 1e-3


def test_utm_central_meridian_and_symmetry():
    # on the central meridian: E = 500 km; N = k0 * meridian arc (45 deg: 4 984 944.378 m on WGS84)
    e, n = utm_forward(np.array([-117.0]), np.array([45.0]), 11)
    assert e[0] == pytest.approx(500000.0, abs=1e-6) and n[0] == pytest.approx(0.9996 * 4984944.378, abs=2e-3)
    e1, n1 = utm_forward(np.array([-117.0 + 1.3, -117.0 - 1.3]), np.array([30.0, 30.0]), 11)
    assert e1[0] - 5e5 == pytest.approx(5e5 - e1[1], abs=1e-6) and n1[0] == pytest.approx(n1[1], abs=1e-6)


def test_parse_crs():
    assert parse_utm_crs("EPSG:32611", "f") == (32611, 11, True)
    assert parse_utm_crs("epsg:32648", "f") == (32648, 48, True)
    assert parse_utm_crs("+proj=utm +zone=19 +datum=WGS84", "f") == (32619, 19, True)
    assert parse_utm_crs("+proj=utm +zone=33 +south", "f") == (32733, 33, False)
    with pytest.raises(DataFormatError, match="meta.projectedCoordSystem"):
        parse_utm_crs("epsg:4326", "f")


def test_gpkg_header_is_stripped():
    line = shapely.LineString([(0, 0), (1, 2), (3, 5)])
    blob = gpkg_blob(line, 32611)
    assert shapely.from_wkb(gpkg_to_wkb(blob, "f", "t")).equals(line)
    with pytest.raises(DataFormatError, match="element 't.geom'"):
        gpkg_to_wkb(b"XX" + blob[2:], "f", "t")


def test_lonlat_map_is_projected(ngsim_scene, nuplan_fixture, tmp_path):
    scene, ego, route = ngsim_scene
    fx = write_log_and_map(tmp_path, scene, ego, route, srs=4326)
    a = next(iter(load_nuplan(fx.db)))
    b = next(iter(load_nuplan(nuplan_fixture.db)))
    assert list(a.map.lane_ids) == list(b.map.lane_ids)
    assert np.abs(a.map.centerlines.points - b.map.centerlines.points).max() < 1e-3  # mm after the round trip
    assert np.abs(a.map.left_boundaries.points - b.map.left_boundaries.points).max() < 1e-3


def test_filter_yaml_formats(tmp_path):
    doc = tmp_path / "test14.yaml"
    doc.write_text(
        "_target_: nuplan.planning.scenario_builder.scenario_filter.ScenarioFilter\n"
        "scenario_types: [starting_left_turn, stationary_in_traffic]\n"
        "scenario_tokens:\n  - '0123456789abcdef'\n  - \"FEDCBA9876543210\"\n"
        "timestamp_threshold_s: 15\nremove_invalid_goals: true\n"
    )
    f = ScenarioFilter.from_yaml(doc)
    assert f.scenario_types == ("starting_left_turn", "stationary_in_traffic")
    assert f.scenario_tokens == ("0123456789abcdef", "fedcba9876543210")
    assert f.timestamp_threshold_s == 15.0 and "remove_invalid_goals" in f.ignored_keys
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenario_tokens: [1234567890123456]\n")  # unquoted: YAML reads an int
    with pytest.raises(DataFormatError, match=r"bad.yaml', element 'scenario_tokens\[0\]'.*quote"):
        ScenarioFilter.from_yaml(bad)
    bad.write_text("scenario_tokens: ['abc']\n")
    with pytest.raises(DataFormatError, match="16 hex digits"):
        ScenarioFilter.from_yaml(bad)


def test_filter_select_threshold_and_cap():
    ts = np.array([0, 5, 16, 20, 40, 1, 2]) * 1_000_000
    types = ["a", "a", "a", "a", "a", "b", "b"]
    toks = [f"{i:016x}" for i in range(7)]
    assert ScenarioFilter(timestamp_threshold_s=15).select(toks, types, ts).tolist() == [0, 5, 2, 4]
    assert ScenarioFilter(num_scenarios_per_type=1).select(toks, types, ts).tolist() == [0, 5]
    assert ScenarioFilter(scenario_types=("b",)).select(toks, types, ts).tolist() == [5, 6]
