"""The route rule of the reference lines (``ref_line_mode="route"``, PLUTO's route manager) on hand-built maps.

Starting lanes are the ego's lanes plus the rest of their roadblock (same-direction neighbours within
``ref_neighbour_distance``); the search follows only on-route successors (route roadblocks and the connectors
between them), and every successor where the route is empty or ends. ``"successors"`` is the former rule.
"""

from __future__ import annotations

import numpy as np
import pytest
from feature_scenes import constant_velocity, line, sample_from, t_junction_map

from planners.features import PlutoFeatureConfig, PlutoFeaturizer
from planners.features.ragged import project_on_lines
from planners.features.reference_lines import build_reference_lines, route_masks
from surround_aug.datatypes.builders import map_from_centerlines, straight_road

ROUTE = PlutoFeatureConfig()
SUCCESSORS = PlutoFeatureConfig(ref_line_mode="successors")
NO_ROUTE = np.zeros(0, np.int64)
WIDTH = 3.5


def two_lane_fork():
    """A two-lane road (lanes 0 right, y = 0, and 1 left, y = 3.5, up to x = 0), straight connectors 2 and 3 into
    a two-lane road (5 at y = 0, 6 at y = 3.5, x = 20 .. 200), and an exit connector 4 from lane 0 down to lane 7
    (y = -10). Neighbours: 0-1 and 5-6; connectors have none."""
    exit_ramp = np.stack([np.linspace(0, 20, 11), -10 * np.sin(np.linspace(0, np.pi / 2, 11))], -1)
    centers = [
        line(-100, 0),
        line(-100, 0, WIDTH),
        line(0, 20, n=11),
        line(0, 20, WIDTH, n=11),
        exit_ramp,
        line(20, 200),
        line(20, 200, WIDTH),
        line(20, 200, -10.0),
    ]
    return map_from_centerlines(
        centers,
        successors=[(0, 2), (0, 4), (1, 3), (2, 5), (3, 6), (4, 7)],
        left_neighbors=[(0, 1), (5, 6)],
        right_neighbors=[(1, 0), (6, 5)],
        is_connector=[False, False, True, True, True, False, False, False],
    )


def test_two_lane_road_one_line_along_each_lane():
    m = straight_road(2, length=400.0, x0=-100.0)
    ego = np.asarray([20.0, 0.3])  # in the right lane (lane 0, y = 0), 0.3 m left of its centre
    lines = build_reference_lines(m, np.asarray([0]), ROUTE, ego, 0.0)
    assert lines.lanes == ((0,), (1,))  # the ego's lane (on the route) first, then the left neighbour
    np.testing.assert_allclose(lines.on_route, [1.0, 0.0])
    np.testing.assert_allclose(lines.length, 120.0)
    for r, y in enumerate([0.0, WIDTH]):
        pts = lines.position[r][lines.valid[r]]
        assert len(pts) == 120
        np.testing.assert_allclose(pts[:, 1], y, atol=1e-9)  # along its lane: lateral offset 0 and one lane width
        np.testing.assert_allclose(pts[0, 0], 20.0, atol=1e-9)  # both start at the ego's progress
    _, lateral = project_on_lines(ego[None], lines.position, lines.valid)
    np.testing.assert_allclose(lateral[:, 0], [0.3, 0.3 - WIDTH], atol=1e-9)


def test_two_lane_road_in_the_ego_frame():
    s = sample_from([constant_velocity(0.0, 0.0, 10.0)], straight_road(2), route=(0,))
    f = PlutoFeaturizer()(s)
    assert f.num_reference_lines == 2
    np.testing.assert_allclose(f.reference_position[:, 0], [[0.0, 0.0], [0.0, WIDTH]], atol=1e-5)
    np.testing.assert_allclose(f.reference_orientation, 0.0, atol=1e-6)
    # the ego's future stays in its lane: lateral 0 on the first line, minus one lane width on the second
    np.testing.assert_allclose(f.reference_future_projection[:, :, 1], [[0.0] * 8, [-WIDTH] * 8], atol=1e-4)


def test_successors_mode_keeps_the_former_single_line():
    m = straight_road(2, length=400.0, x0=-100.0)
    lines = build_reference_lines(m, np.asarray([0]), SUCCESSORS, np.asarray([20.0, 0.3]), 0.0)
    assert lines.lanes == ((0,),)
    s = sample_from([constant_velocity(0.0, 0.0, 10.0)], straight_road(2), route=(0,))
    assert PlutoFeaturizer(SUCCESSORS)(s).num_reference_lines == 1


def test_neighbour_distance_limits_the_roadblock_lanes():
    m = straight_road(4, length=400.0, x0=-100.0)  # lanes at y = 0, 3.5, 7, 10.5, one roadblock
    ego = np.asarray([0.0, 0.0])
    default = build_reference_lines(m, np.asarray([0]), ROUTE, ego, 0.0)
    assert sorted(default.lanes) == [(0,), (1,), (2,)]  # 8 m: up to the second lane over
    narrow = build_reference_lines(m, np.asarray([0]), PlutoFeatureConfig(ref_neighbour_distance=4.0), ego, 0.0)
    assert narrow.lanes == ((0,), (1,))
    none = build_reference_lines(m, np.asarray([0]), PlutoFeatureConfig(ref_neighbour_distance=0.0), ego, 0.0)
    assert none.lanes == ((0,),)


def test_roadblock_lanes_heading_away_or_ending_behind_start_no_line():
    # lane 1: a neighbour that ends 2 m behind the ego, continued by lane 2 (no neighbour of lane 0);
    # lane 3: a (mislabelled) neighbour driving the other way
    centers = [line(-100, 300), line(-100, 18, WIDTH), line(18, 300, WIDTH), line(300, -100, -WIDTH)]
    m = map_from_centerlines(
        centers, successors=[(1, 2)], left_neighbors=[(0, 1)], right_neighbors=[(1, 0), (0, 3), (3, 0)]
    )
    lines = build_reference_lines(m, np.asarray([0]), ROUTE, np.asarray([20.0, 0.0]), 0.0)
    assert lines.lanes == ((0,),)


def test_roadblocks_and_route_masks():
    m = two_lane_fork()
    label = m.roadblocks
    np.testing.assert_array_equal(label, [0, 0, 2, 3, 4, 5, 5, 7])
    on_route, route_end = route_masks(m, np.asarray([0, 2, 5]), label)
    # route roadblocks {0, 1}, {2}, {5, 6} and connector 3 between two of them; not the exit 4 nor lane 7
    np.testing.assert_array_equal(np.flatnonzero(on_route), [0, 1, 2, 3, 5, 6])
    np.testing.assert_array_equal(np.flatnonzero(route_end), [5, 6])


def test_fork_only_the_on_route_branch_gives_lines():
    m = two_lane_fork()
    ego = np.asarray([-5.0, 0.0])
    lines = build_reference_lines(m, np.asarray([0, 2, 5]), ROUTE, ego, 0.0)
    # the exit (0, 4, 7) leaves the route: no line; the left lane's line crosses on connector 3
    assert lines.lanes == ((0, 2, 5), (1, 3, 6))
    old = build_reference_lines(m, np.asarray([0, 2, 5]), SUCCESSORS, ego, 0.0)
    assert old.lanes == ((0, 2, 5), (0, 4, 7))  # the former rule: every successor, the ego's lane only


def test_t_junction_only_the_on_route_branch():
    m = t_junction_map(extra_dead_end=True)
    ego = np.asarray([-5.0, 0.0])
    assert build_reference_lines(m, np.asarray([0, 1, 3]), ROUTE, ego, 0.0).lanes == ((0, 1, 3),)
    assert build_reference_lines(m, np.asarray([0, 2, 4]), ROUTE, ego, 0.0).lanes == ((0, 2, 4),)


def test_a_line_ends_where_its_lane_leaves_the_route():
    # the route turns off at the exit: the left lane's line stops at x = 0 (its successor is off the route) and, short,
    # is dropped next to the long on-route line
    m = two_lane_fork()
    lines = build_reference_lines(m, np.asarray([0, 4, 7]), ROUTE, np.asarray([-5.0, 0.0]), 0.0)
    assert lines.lanes == ((0, 4, 7),)
    # with no long line, the short one is kept (PLUTO's rule)
    short = PlutoFeatureConfig(ref_line_length=400.0, max_ref_points=400)
    both = build_reference_lines(m, np.asarray([0, 4, 7]), short, np.asarray([-5.0, 0.0]), 0.0)
    assert both.lanes == ((0, 4, 7), (1,))


def test_no_route_falls_back_to_every_successor():
    m = t_junction_map()
    lines = build_reference_lines(m, NO_ROUTE, ROUTE, np.asarray([-5.0, 0.0]), 0.0)
    assert sorted(lines.lanes) == [(0, 1, 3), (0, 2, 4)]
    m2 = two_lane_fork()
    lines2 = build_reference_lines(m2, NO_ROUTE, ROUTE, np.asarray([-5.0, 0.0]), 0.0)
    assert sorted(lines2.lanes) == [(0, 2, 5), (0, 4, 7), (1, 3, 6)]  # the roadblock still starts lines


def test_route_end_falls_back_to_every_successor():
    # the route ends on lane 0 (the sample's last route lane): both branches past it still give full lines
    m = t_junction_map()
    lines = build_reference_lines(m, np.asarray([0]), ROUTE, np.asarray([-5.0, 0.0]), 0.0)
    assert sorted(lines.lanes) == [(0, 1, 3), (0, 2, 4)]
    np.testing.assert_allclose(lines.length, 120.0)
    # ... and so does a route ending in the two-lane roadblock before the fork, for both of its lanes
    m2 = two_lane_fork()
    lines2 = build_reference_lines(m2, np.asarray([0]), ROUTE, np.asarray([-5.0, 0.0]), 0.0)
    assert sorted(lines2.lanes) == [(0, 2, 5), (0, 4, 7), (1, 3, 6)]


def test_ego_off_the_route_still_gets_lines():
    # an ego whose lane is not on the route (e.g. a surrounding vehicle with another's route) follows every successor
    m = t_junction_map()
    lines = build_reference_lines(m, np.asarray([4]), ROUTE, np.asarray([-5.0, 0.0]), 0.0)
    assert lines.lanes[0] == (0, 2, 4)  # reaches the route: on-route first
    assert sorted(lines.lanes) == [(0, 1, 3), (0, 2, 4)]


def test_invalid_mode_and_distance_rejected():
    with pytest.raises(ValueError, match="ref_line_mode"):
        PlutoFeatureConfig(ref_line_mode="lanes")
    with pytest.raises(ValueError, match="ref_neighbour_distance"):
        PlutoFeatureConfig(ref_neighbour_distance=-1.0)
