"""Bad input across the loaders: NaN, missing fields, empty scenes, wrong units, corrupt or truncated files give
an error naming the file and the element/field, or a counted skip."""

from __future__ import annotations

import gzip
import json
import logging
import pickle
import sqlite3

import numpy as np
import pytest
from cr_xml import obstacle, scenario, state
from test_argoverse2 import SID, write_scenario
from test_scene_cache import rich_scene

from surround_aug.datasets import SceneSampleDataset
from surround_aug.datatypes import SampleWindow
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.errors import DataFormatError, SceneValidationError
from surround_aug.io.argoverse2 import load_argoverse2
from surround_aug.io.commonroad import load_commonroad
from surround_aug.io.nuplan import read_log
from surround_aug.io.pluto_cache import read_entry, read_gz_pickle
from surround_aug.io.scene_cache import read_scene, write_scene

AV_ROWS = [("AV", "vehicle", t, 100.0 + 2 * t, 50.0, 0.0, 20.0, 0.0) for t in range(5)]


# ---- Argoverse 2 ----------------------------------------------------------------------------------------------


def test_av2_nan_position_names_file_column_and_row(tmp_path):
    rows = list(AV_ROWS)
    rows[3] = ("AV", "vehicle", 3, float("nan"), 50.0, 0.0, 20.0, 0.0)
    write_scenario(tmp_path, rows=rows)
    with pytest.raises(DataFormatError) as err:
        load_argoverse2(tmp_path)
    assert str(err.value) == (
        f"file '{tmp_path / f'scenario_{SID}.parquet'}', element 'column position_x': non-finite value in row 3"
    )


def test_av2_missing_column_and_empty_table(tmp_path):
    pa = pytest.importorskip("pyarrow")
    import pyarrow.parquet as pq

    write_scenario(tmp_path)
    parquet = tmp_path / f"scenario_{SID}.parquet"
    pq.write_table(pq.read_table(parquet).drop_columns(["heading"]), parquet)
    with pytest.raises(DataFormatError, match=r"scenario_abc-123.parquet', element 'column heading': missing"):
        load_argoverse2(tmp_path)
    write_scenario(tmp_path)
    pq.write_table(pq.read_table(parquet).schema.empty_table(), parquet)
    del pa
    with pytest.raises(DataFormatError, match="element 'column scenario_id': expected one scenario, found 0"):
        load_argoverse2(tmp_path)


def test_av2_truncated_parquet_and_corrupt_map_json(tmp_path):
    write_scenario(tmp_path)
    parquet = tmp_path / f"scenario_{SID}.parquet"
    data = parquet.read_bytes()
    parquet.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataFormatError, match=r"scenario_abc-123.parquet', element 'parquet': unreadable"):
        load_argoverse2(tmp_path)
    write_scenario(tmp_path)
    map_file = tmp_path / f"log_map_archive_{SID}.json"
    map_file.write_text(map_file.read_text()[:40])
    with pytest.raises(DataFormatError, match=r"log_map_archive_abc-123.json', element 'json': unreadable"):
        load_argoverse2(tmp_path)
    map_file.write_text(json.dumps({"lane_segments": {"1": {"centerline": [{"x": 0, "y": 0}]}}}))
    with pytest.raises(DataFormatError, match=r"element 'lane_segments/1/centerline': 1 point\(s\)"):
        load_argoverse2(tmp_path)


def test_av2_references_outside_the_map_archive_are_counted_and_logged(tmp_path, caplog):
    write_scenario(tmp_path)  # lane 1 lists successors [2, 999]: 999 is not in the archive
    with caplog.at_level(logging.INFO, logger="surround_aug.io.argoverse2"):
        scene = load_argoverse2(tmp_path)
    np.testing.assert_array_equal(scene.map.successors, [[0, 1]])
    assert "1 lane reference(s) to segments outside the map archive left out" in caplog.text


# ---- CommonRoad -------------------------------------------------------------------------------------------------


def test_commonroad_nan_and_degrees(tmp_path):
    def write(states):
        path = tmp_path / "s.xml"
        path.write_text(scenario(obstacles=obstacle(7, "car", states)))
        return path

    nan = [state(0, 1.0, 0.0, 0.0, 5.0), state(1, "NaN", 0.0, 0.0, 5.0), state(2, 2.0, 0.0, 0.0, 5.0)]
    with pytest.raises((DataFormatError, SceneValidationError)) as err:
        load_commonroad(write(nan))
    msg = str(err.value)
    assert f"file '{tmp_path / 's.xml'}'" in msg and "position" in msg and ("finite" in msg or "NaN" in msg)


def _moving_car(tmp_path, heading=0.05, orient=None, dt="0.1", swap=False, name="u.xml"):
    """Car 7 at 10 m/s along ``heading`` for 30 steps of 0.1 s (1 m per step), recorded with ``orient``."""
    states = []
    for t in range(30):
        x, y = t * np.cos(heading), t * np.sin(heading)
        x, y = (y, x) if swap else (x, y)
        states.append(state(t, x, y, heading if orient is None else orient, 10.0))
    path = tmp_path / name
    path.write_text(scenario(obstacles=obstacle(7, "car", states), dt=dt))
    return path


def test_commonroad_consistent_units_pass(tmp_path):
    scene = load_commonroad(_moving_car(tmp_path))
    assert scene.tracks.valid.sum() == 30 and np.isclose(scene.tracks.heading[0, 0], 0.05)


@pytest.mark.parametrize(
    "kwargs, field, words",
    [
        ({"heading": 1.2, "orient": np.degrees(1.2)}, "7/initialState/orientation", "outside [-2 pi, 2 pi] rad"),
        ({"orient": np.degrees(0.05)}, "dynamicObstacle/state/orientation", "degrees instead of radians"),
        ({"swap": True}, "dynamicObstacle/state/orientation", "swapped axes"),
        ({"dt": "0.04"}, "commonRoad@timeStepSize", "median 25.00 m/s where the recorded speeds say 10.00"),
        ({"dt": "100"}, "commonRoad@timeStepSize", "median 0.01 m/s where the recorded speeds say 10.00"),
    ],
)
def test_commonroad_wrong_units_are_refused_naming_file_obstacle_and_field(tmp_path, kwargs, field, words):
    """Degrees (large ones by their raw range, small ones by the heading against the motion), swapped axes and a
    wrong timeStepSize (0.04 s or 100 s on 10 Hz data) are each refused: the message names the file, the field and
    obstacle 7."""
    path = _moving_car(tmp_path, **kwargs)
    with pytest.raises((DataFormatError, SceneValidationError)) as err:
        load_commonroad(path)
    msg = str(err.value)
    assert f"file '{path}'" in msg and field in msg and "7" in msg and words in msg, msg


def test_commonroad_without_obstacles_is_an_empty_scene_counted_as_having_no_sample(tmp_path):
    path = tmp_path / "empty.xml"
    path.write_text(scenario(obstacles=""))
    scene = load_commonroad(path)
    assert scene.num_agents == 0
    ds = SceneSampleDataset([scene], SampleWindow(11, 20))
    assert len(ds) == 0 and ds.scenes_without_samples == 1


# ---- scene cache --------------------------------------------------------------------------------------------------


def _rewrite_npz(src, dst, **changes):
    with np.load(src, allow_pickle=False) as npz:
        arrays = {k: npz[k] for k in npz.files}
    arrays.update(changes)
    with open(dst, "wb") as fh:
        np.savez(fh, **arrays)


def test_scene_cache_nan_where_valid_names_cache_file_scene_and_field(tmp_path):
    path = write_scene(rich_scene("s1"), tmp_path / "s1.scene.npz")
    with np.load(path) as npz:
        key = next(k for k in npz.files if k.endswith("position") and "track" in k)
        pos = npz[key].copy()
    pos[0, 3, 0] = np.nan
    _rewrite_npz(path, path, **{key: pos})
    with pytest.raises(SceneValidationError) as err:
        read_scene(path)
    msg = str(err.value)
    assert msg == (
        f"file '{path}', scene 's1', field 'tracks.position': non-finite value where valid "
        "(agent 0, track 'ego', step 3) (the scene was cached from '/x/y.xml.gz')"
    )


@pytest.mark.parametrize(
    "field, value, words",
    [
        ("agent_type", lambda a: np.full_like(a, 42), "code 42 (agent 0, track 'ego') is not an AgentType"),
        ("agent_type", lambda a: a.astype(np.float64), "expected integer AgentType codes, got dtype float64"),
        ("position", lambda a: a.astype(str), "expected real numbers, got dtype <U"),
    ],
)
def test_scene_cache_values_of_the_wrong_kind_name_file_scene_and_field(tmp_path, field, value, words):
    """An agent type outside the enum (42), a float agent type (it loaded as 0 vehicles) and strings where numbers
    belong (a numpy ufunc message under '__header__' before) are each refused naming the field."""
    path = write_scene(rich_scene("s3"), tmp_path / "s3.scene.npz")
    with np.load(path) as npz:
        key = next(k for k in npz.files if k.endswith(field) and "track" in k)
        array = npz[key].copy()
    _rewrite_npz(path, path, **{key: value(array)})
    with pytest.raises(SceneValidationError) as err:
        read_scene(path)
    assert f"file '{path}', scene 's3', field 'tracks.{field}': " in str(err.value) and words in str(err.value)


def test_scene_cache_degrees_heading_is_rejected(tmp_path):
    path = write_scene(rich_scene("s2"), tmp_path / "s2.scene.npz")
    with np.load(path) as npz:
        key = next(k for k in npz.files if k.endswith("heading") and "track" in k)
        heading = npz[key].copy()
    heading[0, :] = 90.0
    _rewrite_npz(path, path, **{key: heading})
    with pytest.raises(SceneValidationError, match=r"scene 's2', field 'tracks.heading'.*radians"):
        read_scene(path)


def test_empty_and_zero_step_scenes_are_counted():
    road = straight_road(1)
    empty = scene_from_tracks(
        tracks_from_positions(np.zeros((0, 40, 2)), 0.1), road, 0.1, expert_index=-1, scene_id="no-agents"
    )
    short = scene_from_tracks(tracks_from_positions(np.zeros((1, 5, 2)), 0.1), road, 0.1, scene_id="short")
    ds = SceneSampleDataset([empty, short], SampleWindow(11, 20))
    assert len(ds) == 0 and ds.scenes_without_samples == 2


# ---- nuPlan -------------------------------------------------------------------------------------------------------


def test_nuplan_corrupt_and_foreign_databases_name_the_file(tmp_path):
    bad = tmp_path / "corrupt.db"
    bad.write_bytes(b"SQLite format 3\0" + bytes(range(256)) * 16)
    with pytest.raises(DataFormatError, match=r"corrupt.db', element 'sqlite': unreadable log database"):
        read_log(bad)
    other = tmp_path / "other.db"
    con = sqlite3.connect(other)
    con.execute("CREATE TABLE lidar_pc (token BLOB)")
    con.commit()
    con.close()
    with pytest.raises(DataFormatError, match=r"other.db', element '\w+'.*missing"):
        read_log(other)


# ---- PLUTO feature cache ---------------------------------------------------------------------------------------


def test_pluto_truncated_and_corrupt_feature_files(tmp_path):
    entry = tmp_path / "log" / "type" / "tok" / "feature.gz"
    entry.parent.mkdir(parents=True)
    with gzip.open(entry, "wb") as fh:
        pickle.dump({"data": {"agent": {"position": np.zeros((1, 101, 2))}}}, fh, protocol=4)
    data = entry.read_bytes()
    entry.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataFormatError, match=r"feature.gz', element 'gzip/pickle': unreadable"):
        read_gz_pickle(entry)
    entry.write_bytes(data[:10] + b"\xff" * (len(data) - 10))  # gzip header intact, deflate stream corrupt
    with pytest.raises(DataFormatError, match=r"feature.gz', element 'gzip/pickle': unreadable"):
        read_gz_pickle(entry)
    entry.write_bytes(data)
    with pytest.raises(DataFormatError, match=r"feature.gz', element 'agent.heading': key missing"):
        read_entry(entry)
