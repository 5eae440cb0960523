"""The cost map's scanline fill (``ring_interiors``) against shapely: hand cases and random rings, self-intersecting
ones included (shapely repairs those with ``make_valid``, as the map's lane outlines on tight curves are)."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from planners.features.cost_map import pixel_centres, ring_interiors


def _shapely_fill(rings: list[np.ndarray], axis: np.ndarray) -> np.ndarray:
    polygons = [shapely.make_valid(shapely.Polygon(r)) for r in rings]
    union = shapely.union_all(polygons)
    xs, ys = np.meshgrid(axis, axis)
    return shapely.contains_xy(union, xs, ys)


def _assert_matches_shapely_off_the_boundaries(rings: list[np.ndarray], axis: np.ndarray) -> None:
    """Every pixel centre farther than 1e-6 m from a ring is inside exactly where shapely says (on a boundary
    ``contains_xy`` is False by definition and the fill may go either way)."""
    inside = ring_interiors(*_ragged(rings), axis)
    xs, ys = np.meshgrid(axis, axis)
    with np.errstate(divide="ignore", invalid="ignore"):  # GEOS on zero-length edges of random rings
        gap = shapely.distance(shapely.union_all([shapely.LinearRing(r) for r in rings]), shapely.points(xs, ys))
    clear = gap > 1e-6
    np.testing.assert_array_equal(inside[clear], _shapely_fill(rings, axis)[clear])


def _ragged(rings: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    offsets = np.concatenate([[0], np.cumsum([len(r) for r in rings])]).astype(np.int64)
    return np.concatenate(rings), offsets


def test_a_square_fills_the_pixels_whose_centres_it_holds() -> None:
    axis = pixel_centres(10, 1.0)  # centres -4.5 .. 4.5
    square = np.asarray([[-2.0, -1.2], [3.1, -1.2], [3.1, 2.0], [-2.0, 2.0]])
    inside = ring_interiors(*_ragged([square]), axis)
    columns = (axis > -2.0) & (axis < 3.1)  # -1.5 .. 2.5: 5 columns
    rows = (axis > -1.2) & (axis < 2.0)  # -0.5 .. 1.5: 3 rows
    np.testing.assert_array_equal(inside, rows[:, None] & columns[None, :])
    assert inside.sum() == 15


def test_overlapping_rings_give_their_union_and_a_bow_tie_its_two_triangles() -> None:
    axis = pixel_centres(40, 0.5)
    a = np.asarray([[-8.0, -3.0], [4.0, -3.0], [4.0, 3.0], [-8.0, 3.0]])
    b = np.asarray([[-2.0, -7.0], [2.0, -7.0], [2.0, 7.0], [-2.0, 7.0]])
    bow_tie = np.asarray([[5.0, -6.0], [9.0, 6.0], [9.0, -6.0], [5.0, 6.0]])  # crosses itself at (7, 0)
    _assert_matches_shapely_off_the_boundaries([a, b, bow_tie], axis)
    inside = ring_interiors(*_ragged([a, b, bow_tie]), axis)
    xs, ys = np.meshgrid(axis, axis)
    assert inside[(np.abs(xs) < 1.9) & (np.abs(ys) < 2.9)].all()  # the overlap is inside, not cancelled
    row = np.abs(ys - 4.75) < 0.1  # there the left triangle spans x in (5, 5.42), the right one (8.58, 9)
    assert inside[row & (np.abs(xs - 5.25) < 0.1)].all() and inside[row & (np.abs(xs - 8.75) < 0.1)].all()
    assert not inside[row & (np.abs(xs - 7.25) < 0.1)].any()  # between the two triangles


def test_no_ring_or_a_ring_off_the_grid_fills_nothing() -> None:
    axis = pixel_centres(8, 1.0)
    assert not ring_interiors(np.zeros((0, 2)), np.zeros(1, np.int64), axis).any()
    far = np.asarray([[50.0, 50.0], [60.0, 50.0], [60.0, 60.0]])
    assert not ring_interiors(*_ragged([far]), axis).any()


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.lists(st.tuples(st.floats(-12, 12), st.floats(-12, 12)), min_size=3, max_size=9, unique=True),
        min_size=1,
        max_size=4,
    ),
    st.floats(0.3, 1.1),
)
def test_random_rings_match_shapely_off_the_boundaries(raw: list, resolution: float) -> None:
    """Random (often self-intersecting) rings against shapely's union of the repaired polygons. No two edges of a
    ring overlap: where a ring retraces a stretch of itself (a triangle walked twice), each pass flips the even-odd
    parity, while ``make_valid`` first merges the doubled stretch into one line; a lane outline retraces only
    zero-width spikes (a taper), which bound no area either way."""
    rings = [np.asarray(r, float) for r in raw]
    for r in rings:
        edges = shapely.linestrings(np.stack([r, np.roll(r, -1, axis=0)], 1))
        assume(shapely.union_all(edges).length > shapely.length(edges).sum() - 1e-9)
    axis = pixel_centres(30, resolution)
    rings = [r for r in rings if shapely.make_valid(shapely.Polygon(r)).area > 1e-6]
    if rings:
        _assert_matches_shapely_off_the_boundaries(rings, axis)
