"""Heading deviation, softmax probabilities and Gumbel-top-k sampling against hand-derived numbers."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.stats import chisquare

from surround_aug.selection import heading_deviation, sample_without_replacement, selection_probabilities


def test_heading_deviation_hand_computed():
    heading = np.array([[0.0, 0.1, 0.3, 0.2], [1.0, 1.0, 1.0, 1.0]])
    np.testing.assert_allclose(heading_deviation(heading), [0.1 + 0.2 + 0.1, 0.0])


def test_heading_deviation_wraps_across_pi():
    # +179 deg -> -179 deg -> +179 deg: two 2-degree steps, not two 358-degree ones.
    d = math.radians(179.0)
    h = heading_deviation(np.array([[d, -d, d]]))
    np.testing.assert_allclose(h, [2 * math.radians(2.0)], atol=1e-12)


def test_heading_deviation_skips_pairs_with_an_invalid_step():
    heading = np.array([[0.0, 0.5, 9.0, 0.7, 0.8]])  # 9.0 is garbage at an invalid step
    valid = np.array([[True, True, False, True, True]])
    np.testing.assert_allclose(heading_deviation(heading, valid), [0.5 + 0.1])


@settings(max_examples=50, deadline=None)
@given(
    st.lists(st.floats(-math.pi, math.pi), min_size=2, max_size=30),
    st.floats(-10.0, 10.0),
)
def test_heading_deviation_invariant_to_global_rotation(angles, offset):
    heading = np.array([angles])
    rotated = (heading + offset + math.pi) % (2 * math.pi) - math.pi
    np.testing.assert_allclose(heading_deviation(rotated), heading_deviation(heading), atol=1e-9)


def test_softmax_hand_computed():
    p = selection_probabilities(np.array([0.0, math.log(3.0)]), 1.0)
    np.testing.assert_allclose(p, [0.25, 0.75])
    p = selection_probabilities(np.array([0.0, 0.5]), 0.5)  # e^0 : e^1
    np.testing.assert_allclose(p, [1 / (1 + math.e), math.e / (1 + math.e)])


def test_tau_inf_is_uniform_and_tau_zero_is_argmax_with_ties():
    h = np.array([0.3, 2.0, 0.1, 2.0])
    np.testing.assert_allclose(selection_probabilities(h, math.inf), [0.25] * 4)
    np.testing.assert_allclose(selection_probabilities(h, 0.0), [0, 0.5, 0, 0.5])
    np.testing.assert_allclose(selection_probabilities(h, 1e-6), [0, 0.5, 0, 0.5])  # stable, no overflow
    with pytest.raises(ValueError, match="tau"):
        selection_probabilities(h, -1.0)
    assert selection_probabilities(np.zeros(0), 0.5).shape == (0,)


@settings(max_examples=60, deadline=None)
@given(
    st.lists(st.floats(0.0, 500.0), min_size=1, max_size=40),
    st.floats(1e-4, 1e4) | st.just(math.inf) | st.just(0.0),
)
def test_probabilities_sum_to_one_and_are_monotone(h, tau):
    h = np.array(h)
    p = selection_probabilities(h, tau)
    assert np.isfinite(p).all() and (p >= 0).all()
    assert abs(p.sum() - 1.0) < 1e-9
    order = np.argsort(h)
    assert (np.diff(p[order]) >= -1e-12).all()  # higher h never gets lower probability


def test_no_duplicates_and_fewer_than_k():
    rng = np.random.default_rng(0)
    p = np.array([0.1, 0.2, 0.3, 0.4])
    for _ in range(200):
        draw = sample_without_replacement(p, 3, rng)
        assert len(draw) == 3 and len(set(draw.tolist())) == 3
    all_of_them = sample_without_replacement(np.array([0.5, 0.0, 0.5]), 5, rng)
    assert sorted(all_of_them.tolist()) == [0, 2]  # zero-probability entries never drawn
    assert sample_without_replacement(p, 0, rng).shape == (0,)
    assert sample_without_replacement(np.zeros(0), 2, rng).dtype == np.int64


def test_same_seed_same_draw():
    p = np.array([0.1, 0.2, 0.3, 0.4])
    a = sample_without_replacement(p, 2, np.random.default_rng((1, 2, 3)))
    b = sample_without_replacement(p, 2, np.random.default_rng((1, 2, 3)))
    np.testing.assert_array_equal(a, b)


H = np.array([0.0, 0.2, 0.5, 1.1, 1.6])
TAU = 0.5
N_DRAWS = 20000


def _plackett_luce_pair_inclusion(p: np.ndarray) -> dict[tuple[int, int], float]:
    """P({i, j} drawn in two draws) = p_i p_j / (1 - p_i) + p_j p_i / (1 - p_j)."""
    return {
        (i, j): p[i] * p[j] / (1 - p[i]) + p[j] * p[i] / (1 - p[j]) for i, j in itertools.combinations(range(len(p)), 2)
    }


def test_first_draw_frequencies_match_softmax():
    p = selection_probabilities(H, TAU)
    expected_p = np.exp(H / TAU) / np.exp(H / TAU).sum()  # independent formula
    np.testing.assert_allclose(p, expected_p)
    rng = np.random.default_rng(12345)
    firsts = np.array([sample_without_replacement(p, 1, rng)[0] for _ in range(N_DRAWS)])
    counts = np.bincount(firsts, minlength=len(p))
    assert chisquare(counts, expected_p * N_DRAWS).pvalue > 1e-3
    # and a wrong distribution (uniform) is rejected: the test has power
    assert chisquare(counts, np.full(len(p), N_DRAWS / len(p))).pvalue < 1e-6


def test_pairwise_inclusion_of_two_draws_matches_plackett_luce():
    p = selection_probabilities(H, TAU)
    exact = _plackett_luce_pair_inclusion(p)
    assert abs(sum(exact.values()) - 1.0) < 1e-12
    rng = np.random.default_rng(54321)
    pairs = list(exact)
    counts = dict.fromkeys(pairs, 0)
    for _ in range(N_DRAWS):
        i, j = sorted(sample_without_replacement(p, 2, rng).tolist())
        counts[(i, j)] += 1
    observed = np.array([counts[q] for q in pairs])
    expected = np.array([exact[q] for q in pairs]) * N_DRAWS
    assert chisquare(observed, expected).pvalue > 1e-3
    # with-replacement-style independent pairs (p_i p_j renormalised) is a different law and is rejected
    naive = np.array([p[i] * p[j] for i, j in pairs])
    assert chisquare(observed, naive / naive.sum() * N_DRAWS).pvalue < 1e-6
