"""Reference lines on hand-built maps (straight road, T-junction) and crosswalk conversion.

The route rule (the default ``ref_line_mode="route"``) has its own tests in ``test_reference_lines_route.py``; the
tests here that exercise the search itself (branching, dead ends, merging) use the former ``"successors"`` rule.
"""

from __future__ import annotations

import numpy as np
import shapely
from feature_scenes import constant_velocity, line, sample_from, t_junction_map
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.features import PlutoFeatureConfig, PlutoFeaturizer
from planners.features.map_polygons import crosswalk_edges, crosswalk_polygons
from planners.features.ragged import interpolate_at, resample_ragged
from planners.features.reference_lines import build_reference_lines
from surround_aug.datatypes import Polylines
from surround_aug.datatypes.builders import map_from_centerlines, straight_road

CONFIG = PlutoFeatureConfig()
SUCCESSORS = PlutoFeatureConfig(ref_line_mode="successors")


def spacing(points: np.ndarray) -> np.ndarray:
    return np.linalg.norm(np.diff(points, axis=0), axis=-1)


def test_straight_road_one_line_per_roadblock_lane():
    m = straight_road(2, length=400.0, x0=-100.0)
    lines = build_reference_lines(m, np.asarray([0]), CONFIG, np.asarray([20.0, 0.3]), 0.0)
    assert lines.lanes == ((0,), (1,))  # the ego's (on-route) lane, then its left neighbour
    np.testing.assert_allclose(lines.on_route, [1.0, 0.0])
    pts = lines.position[0][lines.valid[0]]
    assert len(pts) == 120
    np.testing.assert_allclose(pts[0], [20.0, 0.0], atol=1e-9)  # starts at the ego's projection
    np.testing.assert_allclose(spacing(pts), 1.0, atol=1e-9)
    np.testing.assert_allclose(pts[-1], [139.0, 0.0], atol=1e-9)
    assert lines.on_route[0] == 1.0


def test_line_stops_where_the_road_ends():
    m = map_from_centerlines([line(-100.0, 50.0)])
    lines = build_reference_lines(m, np.zeros(0, np.int64), CONFIG, np.asarray([0.0, 0.0]), 0.0)
    assert lines.valid[0].sum() == 51  # 0, 1, ..., 50 m
    assert lines.length[0] == 50.0
    assert not lines.valid[0, 51:].any() and (lines.position[0, 51:] == 0).all()


def test_t_junction_two_lines_route_first_short_dead_end_dropped():
    m = t_junction_map(extra_dead_end=True)
    route_rule = build_reference_lines(m, np.asarray([0, 2, 4]), CONFIG, np.asarray([-5.0, 0.0]), 0.0)
    assert route_rule.lanes == ((0, 2, 4),)  # the route rule follows the on-route left turn only
    lines = build_reference_lines(m, np.asarray([0, 2, 4]), SUCCESSORS, np.asarray([-5.0, 0.0]), 0.0)
    assert lines.lanes == ((0, 2, 4), (0, 1, 3))  # the on-route left turn first; the 11 m dead end dropped
    for r in range(2):
        pts = lines.position[r][lines.valid[r]]
        assert len(pts) == 120
        gaps = spacing(pts)
        assert (gaps <= 1.0 + 1e-9).all() and (gaps > 0.98).all()  # 1 m of arc; chords on the curve are shorter
    left = lines.position[0][lines.valid[0]]
    # 5 m to the junction, the quarter circle (5 pi m), then straight up x = 10
    np.testing.assert_allclose(left[-1], [10.0, 10.0 + 119.0 - 5.0 - 5.0 * np.pi], atol=0.05)
    np.testing.assert_allclose(lines.position[1][lines.valid[1]][-1], [114.0, 0.0], atol=1e-9)


def test_short_lines_are_kept_when_none_is_long():
    diverging = np.stack([np.linspace(0, 20, 3), np.linspace(0, 10, 3)], -1)
    m = map_from_centerlines([line(-10, 0, n=3), line(0, 30, n=4), diverging], successors=[(0, 1), (0, 2)])
    lines = build_reference_lines(m, np.zeros(0, np.int64), CONFIG, np.asarray([-5.0, 0.0]), 0.0)
    assert lines.lanes == ((0, 1), (0, 2))  # both short (35 m, 27.4 m), longer first
    np.testing.assert_allclose(lines.length, [35.0, 5.0 + np.hypot(20, 10)])
    np.testing.assert_array_equal(lines.valid.sum(-1), [36, 28])


def test_near_duplicates_merged_distinct_kept():
    base = [line(-50, 0), line(0, 200), line(0, 200, 0.3), line(0, 200, 3.0)]
    m = map_from_centerlines(base, successors=[(0, 1), (0, 2), (0, 3)])
    lines = build_reference_lines(m, np.asarray([0, 2]), SUCCESSORS, np.asarray([-5.0, 0.0]), 0.0)
    # lane 2 (0.3 m off) duplicates lane 1 at every common point -> merged; on-route lane 2 has priority
    assert lines.lanes == ((0, 2), (0, 3))


def test_no_line_when_no_compatible_lane_near():
    m = straight_road(1)
    far = build_reference_lines(m, np.zeros(0, np.int64), CONFIG, np.asarray([0.0, 30.0]), 0.0)
    opposite = build_reference_lines(m, np.zeros(0, np.int64), CONFIG, np.asarray([0.0, 0.0]), np.pi)
    assert len(far) == 0 and len(opposite) == 0


def test_featurizer_reference_lines_on_the_t_junction():
    s = sample_from([constant_velocity(-5.0, 0.0, 5.0)], t_junction_map(), route=(0, 1, 3))
    route_rule = PlutoFeaturizer()(s)
    assert route_rule.num_reference_lines == 1  # the route goes straight: the left turn gives no line
    f = PlutoFeaturizer(SUCCESSORS)(s)
    assert f.num_reference_lines == 2
    np.testing.assert_array_equal(route_rule.reference_position, f.reference_position[:1])
    np.testing.assert_allclose(f.reference_position[:, 0], [[0.0, 0.0], [0.0, 0.0]], atol=1e-5)
    # the straight, on-route line first; its orientation is 0 everywhere, its vectors 1 m long
    np.testing.assert_allclose(f.reference_orientation[0], 0.0, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(f.reference_vector[0], axis=-1), 1.0, atol=1e-5)
    assert f.reference_future_projection.shape == (2, 8, 2)
    # polygons: lanes 0, 3, 4 typed 0 and connectors 1, 2 typed 1; route flags
    np.testing.assert_array_equal(f.map_polygon_type, [0, 1, 1, 0, 0])
    np.testing.assert_array_equal(f.map_polygon_on_route, [True, True, False, True, False])
    one = PlutoFeaturizer(PlutoFeatureConfig(max_ref_lines=1, ref_line_mode="successors"))(s)
    assert one.num_reference_lines == 1
    np.testing.assert_array_equal(one.reference_position, f.reference_position[:1])


def test_crosswalk_rectangle_midline_and_edges():
    # an 8 m x 3 m crosswalk rotated by 90 deg (long axis along y), centred at (20, 5), given with an extra point
    outline = np.asarray([[18.5, 1.0], [21.5, 1.0], [21.5, 5.0], [21.5, 9.0], [18.5, 9.0]])
    m = map_from_centerlines([line(-100, 100)], crosswalks=Polylines.from_list([outline]))
    polys = crosswalk_polygons(m, 120.0, 21)
    assert polys.points.shape == (1, 3, 21, 2) and polys.polygon_type.tolist() == [2]
    center, left, right = polys.points[0]
    np.testing.assert_allclose(center[:, 0], 20.0, atol=1e-9)
    np.testing.assert_allclose(center[[0, -1], 1], [1.0, 9.0], atol=1e-9)  # direction with x >= 0: here +y
    np.testing.assert_allclose(left[:, 0], 18.5, atol=1e-9)  # left of +y is -x
    np.testing.assert_allclose(right[:, 0], 21.5, atol=1e-9)
    np.testing.assert_allclose(spacing(center), 0.4, atol=1e-9)
    f = PlutoFeaturizer()(sample_from([constant_velocity(0.0, 0.0, 5.0)], m))
    np.testing.assert_array_equal(f.map_polygon_type, [0, 2])
    np.testing.assert_array_equal(f.map_polygon_tl_status, [3, 3])
    np.testing.assert_array_equal(f.map_polygon_on_route, [True, False])
    np.testing.assert_array_equal(f.map_polygon_has_speed_limit, [False, False])


@settings(max_examples=30, deadline=None)
@given(st.floats(0.5, 20.0), st.floats(0.5, 20.0), st.floats(-np.pi, np.pi), st.floats(-50, 50), st.floats(-50, 50))
def test_crosswalk_edges_match_shapely_rectangle(length, width, theta, cx, cy):
    c, s = np.cos(theta), np.sin(theta)
    local = np.asarray([[1, 1], [-1, 1], [-1, -1], [1, -1]]) * [length / 2, width / 2]
    corners = local @ np.asarray([[c, -s], [s, c]]).T + [cx, cy]
    mid, left, right = crosswalk_edges(corners[None])[0]
    long = max(length, width)
    np.testing.assert_allclose(np.linalg.norm(mid[1] - mid[0]), long, rtol=1e-9)
    np.testing.assert_allclose(mid.mean(0), [cx, cy], atol=1e-9)
    assert (mid[1] - mid[0])[0] >= -1e-9
    d = mid[1] - mid[0]
    assert d[0] * (left[0] - mid[0])[1] - d[1] * (left[0] - mid[0])[0] > 0  # left is on the left
    area = shapely.Polygon(np.concatenate([left, right[::-1]])).area
    np.testing.assert_allclose(area, length * width, rtol=1e-9)


@settings(max_examples=30, deadline=None)
@given(st.lists(st.integers(2, 12), min_size=1, max_size=6), st.integers(0, 2**31 - 1))
def test_ragged_resampling_matches_per_polyline_interpolation(counts, seed):
    rng = np.random.default_rng(seed)
    polylines = [np.cumsum(rng.uniform(0.1, 3.0, (n, 2)), axis=0) for n in counts]
    pl = Polylines.from_list(polylines)
    got = resample_ragged(pl.points, pl.offsets, 9)
    for i, p in enumerate(polylines):
        s = np.concatenate([[0.0], np.cumsum(spacing(p))])
        t = np.linspace(0, s[-1], 9)
        expected = np.stack([np.interp(t, s, p[:, 0]), np.interp(t, s, p[:, 1])], -1)
        np.testing.assert_allclose(got[i], expected, atol=1e-9)
    # arcs beyond the ends are clamped
    ends = interpolate_at(pl.points, pl.offsets, np.full((len(counts), 1), 1e6))[:, 0]
    np.testing.assert_allclose(ends, [p[-1] for p in polylines], atol=1e-9)
