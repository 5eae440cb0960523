"""Scene validation errors name the scene and the field; malformed raw files name the file and the element."""

from __future__ import annotations

import gzip
import re

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from surround_aug.datatypes import MapData, Polylines, Scene, TrafficLight
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.errors import DataFormatError, SceneValidationError

T = 6


def good_scene(**changes) -> Scene:
    xs = np.arange(T) * 1.0
    pos = np.stack([np.stack([xs, np.zeros(T)], -1), np.stack([xs, np.full(T, 3.5)], -1)])
    scene = scene_from_tracks(tracks_from_positions(pos, 0.1), straight_road(2), 0.1, scene_id="val-1")
    return scene.replace(**changes) if changes else scene


def expect(field: str, wording: str):
    return pytest.raises(SceneValidationError, match=rf"scene 'val-1', field '{re.escape(field)}': .*{wording}")


def test_good_scene_builds():
    assert good_scene().num_agents == 2


@pytest.mark.parametrize(
    "name, shape",
    [
        ("heading", (2, T + 1)),
        ("velocity", (2, T, 3)),
        ("size", (1, T, 2)),
        ("valid", (2, T - 1)),
        ("agent_type", (3,)),
        ("track_id", (1,)),
    ],
)
def test_track_shape_mismatch(name, shape):
    base = good_scene()
    bad = np.zeros(shape, getattr(base.tracks, name).dtype)
    with expect(f"tracks.{name}", r"shape mismatch: expected .* got " + re.escape(str(shape))):
        base.replace(tracks=base.tracks.replace(**{name: bad}))


def test_timestamps_and_lights_shape():
    base = good_scene()
    with expect("timestamps", "shape mismatch"):
        base.replace(timestamps=np.arange(T + 1) * 0.1)
    with expect("traffic_lights", r"shape mismatch: expected \(L=2, T=6\)"):
        base.replace(traffic_lights=np.full((3, T), TrafficLight.UNKNOWN, np.int8))


@pytest.mark.parametrize("name", ["position", "heading", "velocity", "size"])
def test_non_finite_where_valid(name):
    base = good_scene()
    arr = getattr(base.tracks, name).copy()
    arr[1, 3] = np.nan
    with expect(f"tracks.{name}", r"non-finite value where valid \(agent 1, track '1', step 3\)"):
        base.replace(tracks=base.tracks.replace(**{name: arr}))


def test_non_finite_where_invalid_is_fine():
    base = good_scene()
    pos, valid = base.tracks.position.copy(), base.tracks.valid.copy()
    pos[1, 3], valid[1, 3] = np.nan, False
    scene = base.replace(tracks=base.tracks.replace(position=pos, valid=valid))  # validates: must not raise
    assert np.isnan(scene.tracks.position[1, 3]).all() and not scene.tracks.valid[1, 3]


def test_headings_in_degrees():
    base = good_scene()
    heading = base.tracks.heading.copy()
    heading[0, 2] = 90.0
    with expect("tracks.heading", r"beyond 2\*pi: headings must be radians, not degrees"):
        base.replace(tracks=base.tracks.replace(heading=heading))


@pytest.mark.parametrize("padding", [np.nan, 0.0, -5.0, 1e4])
def test_checks_ignore_invalid_entries_and_still_catch_valid_ones(padding):
    """Whatever the invalid entries hold (NaN, zero or negative sizes, huge headings), a valid heading in degrees
    and a valid zero size are still caught, and a scene with only its invalid entries odd builds."""
    base = good_scene()
    valid = base.tracks.valid.copy()
    valid[1, 4:] = False
    heading, size = base.tracks.heading.copy(), base.tracks.size.copy()
    heading[1, 4:], size[1, 4:] = padding, padding
    tracks = base.tracks.replace(valid=valid, heading=heading, size=size)
    assert base.replace(tracks=tracks).num_agents == 2  # builds
    degrees = heading.copy()
    degrees[0, 2] = 90.0
    with expect("tracks.heading", r"beyond 2\*pi"):
        base.replace(tracks=tracks.replace(heading=degrees))
    flat = size.copy()
    flat[0, 1] = 0.0
    with expect("tracks.size", "must be positive where valid"):
        base.replace(tracks=tracks.replace(size=flat))


@settings(deadline=None)
@given(st.floats(0.01, 1.0), st.sampled_from([1e3, 1e6]))
def test_dt_disagreeing_with_timestamps(dt, unit):
    # timestamps in ms or us while dt is in s
    base = good_scene()
    with expect("dt", r"disagrees with the timestamps .* check the units"):
        base.replace(dt=dt, timestamps=np.arange(T) * dt * unit)


def test_non_positive_dt():
    with expect("dt", "must be a positive number of seconds"):
        good_scene(dt=0.0)


def test_polyline_with_one_point():
    base = good_scene()
    cls = base.map.centerlines
    pts = np.concatenate([cls[0][:1], cls[1]])  # lane 0 keeps one point
    short = Polylines(points=pts, offsets=np.array([0, 1, len(pts)]))
    with expect("map.centerlines", r"polyline 0 has 1 point\(s\); at least 2 are needed"):
        good_scene(map=base.map.replace(centerlines=short))
    with expect("map.crosswalks", r"polyline 0 has 1 point"):
        good_scene(map=base.map.replace(crosswalks=Polylines.from_list([np.zeros((1, 2))])))


@pytest.mark.parametrize("name", ["successors", "left_neighbors", "right_neighbors"])
def test_edges_to_missing_lanes(name):
    m: MapData = good_scene().map
    with expect(f"map.{name}", r"edge \(0, 5\) refers to a lane that does not exist \(L=2\)"):
        good_scene(map=m.replace(**{name: np.array([[0, 1], [0, 5]])}))
    with expect(f"map.{name}", "refers to a lane that does not exist"):
        good_scene(map=m.replace(**{name: np.array([[-1, 0]])}))


def test_route_lanes_to_missing_lanes():
    with expect("route_lanes", "refers to a lane that does not exist"):
        good_scene(route_lanes=np.array([0, 2]))


def test_expert_index_out_of_range():
    with expect("expert_index", "is not a row of the 2 agents"):
        good_scene(expert_index=2)


def test_speed_limit_in_kmh():
    m = good_scene().map
    with expect("map.speed_limit", r"m/s within \(0, 70\]"):
        good_scene(map=m.replace(speed_limit=np.array([100.0, np.nan])))


def test_error_names_the_file():
    with pytest.raises(SceneValidationError, match=r"^file 'a/b\.xml', scene 'val-1', field 'expert_index'"):
        good_scene(expert_index=5, source_file="a/b.xml")


# --- malformed raw files -----------------------------------------------------------------------------------------

_XML = (
    '<commonRoad benchmarkID="B" timeStepSize="0.1"><dynamicObstacle id="7"><type>car</type><shape><rectangle>'
    "<length>4</length><width>2</width></rectangle></shape><initialState>{pos}<orientation><exact>0</exact>"
    "</orientation><time><exact>0</exact></time><velocity><exact>{v}</exact></velocity></initialState>"
    "</dynamicObstacle></commonRoad>"
)
_POS = "<position><point><x>1.0</x><y>2.0</y></point></position>"


def _load(path):
    from surround_aug.io.commonroad import load_commonroad

    return load_commonroad(path)


def test_malformed_xml_reference_file_loads(tmp_path):
    path = tmp_path / "ok.xml"
    path.write_text(_XML.format(pos=_POS, v="3"))
    assert _load(path).tracks.position[0, 0].tolist() == [1.0, 2.0]


def test_truncated_gzip(tmp_path):
    path = tmp_path / "t.xml.gz"
    data = gzip.compress(_XML.format(pos=_POS, v="3").encode())
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataFormatError, match=r"file '.*t\.xml\.gz', element 'gzip': cannot decompress"):
        _load(path)


def test_truncated_xml(tmp_path):
    path = tmp_path / "t.xml"
    path.write_text(_XML.format(pos=_POS, v="3")[:150])
    with pytest.raises(DataFormatError, match=r"file '.*t\.xml', element 'xml': malformed XML"):
        _load(path)


def test_missing_x(tmp_path):
    path = tmp_path / "m.xml"
    path.write_text(_XML.format(pos="<position><point><y>2.0</y></point></position>", v="3"))
    with pytest.raises(
        DataFormatError,
        match=r"m\.xml', element 'dynamicObstacle 7/state\[0\]/position/point/x': "
        "missing",
    ):
        _load(path)


def test_non_numeric_value(tmp_path):
    path = tmp_path / "n.xml"
    path.write_text(_XML.format(pos=_POS, v="fast"))
    with pytest.raises(
        DataFormatError,
        match=r"n\.xml', element 'dynamicObstacle 7/state\[0\]/velocity/exact': "
        "'fast' is not a number",
    ):
        _load(path)
