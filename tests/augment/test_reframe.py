"""Reframing: field-kind registry, identity round trips, recentring invariants."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
from augment_scenes import WINDOW, pluto_sized_sample, road_scene
from hypothesis import given, settings
from hypothesis import strategies as st

from surround_aug.datatypes import MapData, Polylines, Sample, StaticObjects
from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.errors import SceneValidationError
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.reframe import FIELD_KINDS, Kind, recenter_on, reframe, to_scene_frame
from surround_aug.route import match_route
from surround_aug.windows import make_sample

SAMPLE = pluto_sized_sample(3)
ROAD = make_sample(road_scene(1), 20, WINDOW)
ANGLES = st.floats(-np.pi, np.pi, allow_nan=False)
COORDS = st.floats(-500.0, 500.0, allow_nan=False)


def walk(obj, prefix=""):
    """Yield ``(path, kind, value)`` for every registered leaf of ``obj``."""
    for name, kind in FIELD_KINDS[type(obj)].items():
        value = getattr(obj, name)
        if kind is Kind.NESTED:
            yield from walk(value, f"{prefix}{name}.")
        else:
            yield f"{prefix}{name}", kind, value


def assert_same(a: Sample, b: Sample, atol: float = 1e-7) -> None:
    for (path, kind, x), (_, _, y) in zip(walk(a), walk(b), strict=True):
        if kind is Kind.HEADING:
            np.testing.assert_allclose(wrap_angle(np.asarray(x) - y), 0.0, atol=atol, err_msg=path)
        elif kind in (Kind.POINT, Kind.DIRECTION, Kind.FRAME):
            np.testing.assert_allclose(x, y, atol=atol * 100, err_msg=path)
        elif isinstance(x, np.ndarray):
            np.testing.assert_array_equal(x, y, err_msg=path)
        else:
            assert x == y, path


def test_every_array_field_has_a_registered_kind():
    """Walk the dataclasses of a Sample: every field (array or nested dataclass) must have a kind."""
    missing = []
    for cls in (Sample, AgentTracks, MapData, StaticObjects, Polylines):
        kinds = FIELD_KINDS.get(cls, {})
        for f in dataclasses.fields(cls):
            if f.name not in kinds:
                missing.append(f"{cls.__name__}.{f.name}")
        stale = set(kinds) - {f.name for f in dataclasses.fields(cls)}
        assert not stale, f"{cls.__name__}: registered but not a field: {stale}"
    assert not missing, f"fields with no registered reframe kind: {missing}"
    # nested kinds point at registered dataclasses
    for name, kind, value in walk(SAMPLE):
        assert kind is not Kind.NESTED, name
        if isinstance(value, np.ndarray) and kind is not Kind.INVARIANT:
            assert value.dtype.kind == "f", name


@settings(max_examples=40, deadline=None)
@given(COORDS, COORDS, ANGLES)
def test_reframe_then_inverse_is_identity(tx, ty, theta):
    moved = reframe(SAMPLE, np.asarray([tx, ty, theta]))
    back = to_scene_frame(moved)
    assert_same(back, SAMPLE)
    np.testing.assert_allclose(back.scene_from_sample, 0.0, atol=1e-9)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 48), COORDS, COORDS, ANGLES)
def test_recenter_puts_new_ego_at_origin_and_keeps_geometry(row, tx, ty, theta):
    sample = reframe(SAMPLE, np.asarray([tx, ty, theta]))  # start from an arbitrary frame
    out = recenter_on(sample, row)
    cur = sample.current
    np.testing.assert_allclose(out.tracks.position[0, cur], 0.0, atol=1e-8)
    assert abs(out.tracks.heading[0, cur]) < 1e-9
    # rows 0 and `row` swapped; the other rows keep their place
    order = np.arange(49)
    order[0], order[row] = row, 0
    np.testing.assert_array_equal(out.tracks.track_id, sample.tracks.track_id[order])
    np.testing.assert_array_equal(out.tracks.valid, sample.tracks.valid[order])
    # pairwise distances and relative headings are invariant
    p0, p1 = sample.tracks.position[order][:, cur], out.tracks.position[:, cur]
    d0 = np.linalg.norm(p0[:, None] - p0[None], axis=-1)
    d1 = np.linalg.norm(p1[:, None] - p1[None], axis=-1)
    np.testing.assert_allclose(d1, d0, atol=1e-8)
    h0, h1 = sample.tracks.heading[order], out.tracks.heading
    np.testing.assert_allclose(wrap_angle(wrap_angle(h1[:, None] - h1[None]) - (h0[:, None] - h0[None])), 0, atol=1e-9)
    np.testing.assert_allclose(
        np.linalg.norm(out.tracks.velocity, axis=-1), np.linalg.norm(sample.tracks.velocity[order], axis=-1), atol=1e-9
    )
    # back to the scene frame: the same points, rows swapped
    scene = to_scene_frame(out)
    np.testing.assert_allclose(scene.tracks.position, SAMPLE.tracks.position[order], atol=1e-7)
    np.testing.assert_allclose(scene.map.centerlines.points, SAMPLE.map.centerlines.points, atol=1e-7)


def test_reframe_hand_computed_quarter_turn():
    """Transform (1, 2, pi/2): p -> (-y + 1, x + 2); velocity (vx, vy) -> (-vy, vx); heading + pi/2."""
    out = reframe(SAMPLE, np.asarray([1.0, 2.0, np.pi / 2]))
    p = SAMPLE.tracks.position
    np.testing.assert_allclose(out.tracks.position, np.stack([-p[..., 1] + 1, p[..., 0] + 2], -1), atol=1e-9)
    v = SAMPLE.tracks.velocity
    np.testing.assert_allclose(out.tracks.velocity, np.stack([-v[..., 1], v[..., 0]], -1), atol=1e-9)
    np.testing.assert_allclose(out.tracks.heading, wrap_angle(SAMPLE.tracks.heading + np.pi / 2), atol=1e-9)
    s = SAMPLE.map.stop_lines
    np.testing.assert_allclose(out.map.stop_lines, np.stack([-s[..., 1] + 1, s[..., 0] + 2], -1), atol=1e-9)
    o = SAMPLE.map.static_objects
    np.testing.assert_allclose(out.map.static_objects.position[:, 0], -o.position[:, 1] + 1, atol=1e-9)
    np.testing.assert_allclose(out.scene_from_sample, [-2.0, 1.0, -np.pi / 2], atol=1e-12)
    assert np.all((out.tracks.heading >= -np.pi) & (out.tracks.heading < np.pi))


def test_reframe_is_pure_and_passes_invariants_through():
    before = {path: np.copy(v) for path, _, v in walk(SAMPLE) if isinstance(v, np.ndarray)}
    out = recenter_on(SAMPLE, 5)
    for path, _, v in walk(SAMPLE):
        if isinstance(v, np.ndarray):
            np.testing.assert_array_equal(v, before[path], err_msg=path)
    moved = reframe(SAMPLE, np.asarray([1.0, 0.0, 0.3]))
    assert moved.map.lane_ids is SAMPLE.map.lane_ids
    assert moved.map.centerlines.offsets is SAMPLE.map.centerlines.offsets
    assert moved.traffic_lights is SAMPLE.traffic_lights
    assert out.tracks.size is not SAMPLE.tracks.size  # swapped rows: a copy, never the input


def test_only_the_frame_invariant_map_caches_travel_with_a_reframe_computed_once_on_the_source():
    fresh = ROAD.replace(map=dataclasses.replace(ROAD.map))  # a map without any cached property
    assert "roadblocks" not in fresh.map.__dict__
    first = reframe(fresh, np.asarray([1.0, 1.0, 0.1])).map
    # computed once on the source, so every later copy of it shares the same arrays
    blocks, index = fresh.map.__dict__["roadblocks"], fresh.map.__dict__["lane_index"]
    assert first.__dict__["roadblocks"] is blocks and first.__dict__["lane_index"] is index
    fresh.map.drivable_mask(np.zeros((1, 2)))  # the drivable geometry is cached too, in the old frame
    moved = reframe(fresh, np.asarray([3.0, -2.0, 0.7]))
    assert moved.map.__dict__["roadblocks"] is blocks and moved.map.__dict__["lane_index"] is index
    assert "_drivable_geometry" not in moved.map.__dict__  # frame-dependent: rebuilt on use
    rebuilt = dataclasses.replace(moved.map)  # computed from scratch on the moved map
    np.testing.assert_array_equal(rebuilt.roadblocks, blocks)
    assert rebuilt.lane_index == index


def test_recenter_on_road_scene_roles_route_and_provenance():
    sample = ROAD  # expert row 0, the lane changer is row 2
    out = recenter_on(sample, 2, probability=0.25)
    assert out.expert_row == 2
    assert out.provenance.ego_track_id == sample.tracks.track_id[2]
    assert out.provenance.expert_track_id == sample.provenance.expert_track_id
    assert out.provenance.augmented and out.provenance.probability == 0.25
    expected = match_route(sample.map, sample.tracks.position[2], sample.tracks.heading[2])
    np.testing.assert_array_equal(out.route_lanes, expected)
    back = recenter_on(out, 2)  # the expert again
    assert back.expert_row == 0 and not back.provenance.augmented
    np.testing.assert_allclose(back.tracks.position, recenter_on(sample, 0).tracks.position, atol=1e-9)
    same = recenter_on(sample, 0)
    assert same.expert_row == 0 and same.route_lanes is sample.route_lanes and not same.provenance.augmented
    third = recenter_on(sample, 1)
    assert third.expert_row == 1


def test_recenter_rejects_unobserved_or_missing_rows():
    late = ROAD.tracks.num_agents - 2  # appears in the second half of the scene
    valid = ROAD.tracks.valid.copy()
    valid[late, ROAD.current] = False
    sample = ROAD.replace(tracks=ROAD.tracks.replace(valid=valid))
    with pytest.raises(SceneValidationError, match="not observed at the current step"):
        recenter_on(sample, late)
    with pytest.raises(SceneValidationError, match="row 99"):
        recenter_on(ROAD, 99)


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 48), st.floats(0.5, 30.0))
def test_nearest_lanes_prefilter_matches_brute_force(row, max_distance):
    """route.nearest_lanes(max_distance=...) skips far segments: same answer as filtering the full search."""
    from surround_aug.route import nearest_lanes

    pts, hd = SAMPLE.tracks.position[row], SAMPLE.tracks.heading[row]
    lane, dist = nearest_lanes(SAMPLE.map, pts, hd)
    fast_lane, fast_dist = nearest_lanes(SAMPLE.map, pts, hd, max_distance=max_distance)
    near = dist <= max_distance
    np.testing.assert_array_equal(fast_lane, np.where(near, lane, -1))
    np.testing.assert_allclose(fast_dist[near], dist[near])
    assert np.isinf(fast_dist[~near]).all()
