"""Box corners and overlap (hand cases, torch twins), polyline projection, drivable mask."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from surround_aug.datatypes.builders import straight_road
from surround_aug.datatypes.map import Polylines
from surround_aug.geometry.boxes import box_corners, box_corners_torch, boxes_overlap, boxes_overlap_torch
from surround_aug.geometry.polylines import (
    arc_length,
    project_points,
    ragged_arc_length,
    resample_by_count,
    resample_by_spacing,
)


def corners(x, y, h, length=4.0, width=2.0):
    return box_corners(np.array([x, y], float), np.asarray(h, float), np.asarray(length), np.asarray(width))


def test_corner_order_fl_rl_rr_fr():
    np.testing.assert_allclose(corners(0, 0, 0), [[2, 1], [-2, 1], [-2, -1], [2, -1]])
    np.testing.assert_allclose(corners(1, 1, np.pi / 2), [[0, 3], [0, -1], [2, -1], [2, 3]], atol=1e-12)


@pytest.mark.parametrize(
    "b, expected",
    [
        ((3.9, 0.0, 0.0), True),  # overlapping along x
        ((4.0, 0.0, 0.0), False),  # touching at the faces: strict overlap only
        ((4.1, 0.0, 0.0), False),  # separated
        ((0.0, 2.0, 0.0), False),  # touching side by side
        ((0.0, 1.9, 0.0), True),
        ((10.0, 10.0, 1.0), False),  # far away
        # rotated 45 deg, a 2x2 square whose corner reaches 2 + sqrt(2) along x from the centre at x=2+sqrt(2)+d
        ((2 + np.sqrt(2) - 0.05, 0.0, np.pi / 4), True),
        ((2 + np.sqrt(2) + 0.05, 0.0, np.pi / 4), False),
    ],
)
def test_overlap_hand_cases(b, expected):
    length = 2.0 if b[2] == np.pi / 4 else 4.0
    width = 2.0
    a = corners(0, 0, 0)
    other = corners(*b, length=length, width=width)
    assert bool(boxes_overlap(a, other)) is expected
    assert bool(boxes_overlap(other, a)) is expected  # symmetric


def test_rotated_45_corner_into_face():
    # the tip of a 45-deg square pokes 0.1 m into the front face (x = 2) of the axis-aligned box
    tip = np.sqrt(2)
    assert boxes_overlap(corners(0, 0, 0), corners(2 + tip - 0.1, 0, np.pi / 4, 2.0, 2.0))
    assert not boxes_overlap(corners(0, 0, 0), corners(2 + tip + 0.1, 0, np.pi / 4, 2.0, 2.0))


def test_torch_twins_match_numpy():
    rng = np.random.default_rng(1)
    c = rng.uniform(-4, 4, size=(64, 2))
    h = rng.uniform(-np.pi, np.pi, size=64)
    ln, wd = rng.uniform(1, 5, 64), rng.uniform(0.5, 2.5, 64)
    cn = box_corners(c, h, ln, wd)
    ct = box_corners_torch(torch.tensor(c), torch.tensor(h), torch.tensor(ln), torch.tensor(wd))
    np.testing.assert_allclose(ct.numpy(), cn, atol=1e-12)
    a, b = cn[:32], cn[32:]
    got = boxes_overlap_torch(torch.tensor(a), torch.tensor(b)).numpy()
    np.testing.assert_array_equal(got, boxes_overlap(a, b))
    assert 0 < got.sum() < 32  # both outcomes exercised
    # broadcasting: one box against many
    np.testing.assert_array_equal(boxes_overlap(cn[:1], cn), [bool(boxes_overlap(cn[0], x)) for x in cn])


def test_project_points_hand_cases():
    line = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0]])
    arc, lat = project_points(np.array([[5.0, 2.0], [5.0, -3.0], [12.0, 5.0], [-2.0, 0.0], [10.0, 4.0]]), line)
    np.testing.assert_allclose(arc, [5.0, 5.0, 15.0, 0.0, 14.0])
    # left of the direction of travel is positive; (-2, 0) lies on the line's extension behind its start,
    # so it has no lateral offset (the cross product is 0) although it is 2 m from the polyline
    np.testing.assert_allclose(lat, [2.0, -3.0, -2.0, 0.0, 0.0])


def test_arc_length_and_resampling():
    line = np.array([[0.0, 0.0], [3.0, 4.0], [3.0, 10.0]])
    np.testing.assert_allclose(arc_length(line), [0, 5, 11])
    r = resample_by_count(line, 12)
    np.testing.assert_allclose(np.diff(arc_length(r)), 1.0, atol=1e-9)
    s = resample_by_spacing(line, 2.0)
    assert len(s) == 6 and np.allclose(s[-1], [3.0, 9.0])  # s = 10 m: 5 m up the second segment


def test_ragged_arc_length_restarts_at_every_polyline_and_feeds_the_lane_lengths():
    # polyline 0: (0,0) -> (3,4) -> (3,10): 5 then 6 m; polyline 1: one point; polyline 2: (9,9) -> (9,7): 2 m.
    lines = Polylines.from_list(
        [np.array([[0, 0], [3, 4], [3, 10]], float), np.array([[7.0, 7.0]]), np.array([[9, 9], [9, 7]], float)]
    )
    np.testing.assert_allclose(ragged_arc_length(lines.points, lines.offsets), [0, 5, 11, 0, 0, 2])
    road = straight_road(num_lanes=2, length=80.0)
    np.testing.assert_allclose(road.lane_lengths, [80.0, 80.0])
    assert road.lane_lengths[0] == road.centerline_arc[road.centerlines.offsets[1] - 1]


def test_drivable_mask_straight_road():
    m = straight_road(2, length=100.0, width=3.5, x0=0.0)  # lanes y in [-1.75, 1.75] and [1.75, 5.25]
    pts = np.array([[50, 0], [50, 5.0], [50, 5.5], [50, -2.0], [50, -1.5], [120, 0], [50, 6.0]])
    np.testing.assert_array_equal(m.drivable_mask(pts), [True, True, False, False, True, False, False])
    np.testing.assert_array_equal(m.drivable_mask(pts, tolerance=0.5), [True, True, True, True, True, False, False])
    assert m.drivable_mask(pts.reshape(7, 1, 2)).shape == (7, 1)
