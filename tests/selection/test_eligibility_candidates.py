"""Eq. 1 eligibility edge cases and the candidate statistics of a hand-built scene."""

from __future__ import annotations

import math

import numpy as np
import pytest

from surround_aug.datatypes import SampleWindow
from surround_aug.selection import (
    CandidateStats,
    FilterConfig,
    SelectionConfig,
    candidate_stats,
    eligible_mask,
    filtered_probabilities,
    select_rows,
    selection_probabilities,
)
from surround_aug.windows import make_sample

WINDOW = SampleWindow(history_steps=21, future_steps=10)
FINGERPRINT = "459c4abaffeb1e23"


@pytest.fixture(scope="module")
def sample(hand_scene):
    return make_sample(hand_scene, WINDOW.current, WINDOW)


def _rows(mask: np.ndarray, sample) -> list[str]:
    return sorted(sample.tracks.track_id[mask].tolist())


def test_eligibility_edge_cases_window(sample):
    mask = eligible_mask(sample, observed="window")
    assert not mask[sample.expert_row]
    assert _rows(mask, sample) == ["1", "7", "8"]


def test_eligibility_history_admits_a_future_dropout(sample):
    mask = eligible_mask(sample, observed="history")
    assert _rows(mask, sample) == ["1", "3", "7", "8"]


def test_radius_and_tolerance(sample):
    # row 3 is sqrt(20^2 + 3.5^2) = 20.30 m from the expert at every step
    assert "3" not in _rows(eligible_mask(sample, observed="history", radius=20.0), sample)
    assert "3" in _rows(eligible_mask(sample, observed="history", radius=20.5), sample)
    # the parked car sits 25 m left of lane 0, 19.75 m off the 2-lane road's edge (y = 5.25)
    assert "4" in _rows(eligible_mask(sample, drivable_tolerance=20.0), sample)


def test_no_expert_row_is_a_clear_error(sample):
    with pytest.raises(ValueError, match="no expert row"):
        eligible_mask(sample.replace(expert_row=-1))


def test_candidate_stats_of_the_hand_built_scene(sample):
    stats = candidate_stats(sample, SelectionConfig())
    assert isinstance(stats, CandidateStats)
    ids = sample.tracks.track_id[stats.rows].tolist()
    assert ids == ["1", "7", "8"]
    np.testing.assert_allclose(stats.heading_deviation, [0.3, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(stats.displacement, [20.0, 20.0, 0.0], atol=1e-9)  # 10 m/s over 2 s
    np.testing.assert_array_equal(stats.ttc_violations, [0, 21, 0])
    assert stats.passes_filters.all()  # no filter enabled
    assert stats.expert_displacement == pytest.approx(20.0)
    assert stats.expert_heading_deviation == 0.0
    # the expert closes at 10 m/s on the stopped car 8: 40 m - 4.8 m bumper gap - 10 m/s * t; ttc < 0.95 s
    # when 35.2 - 10 t < 9.5, i.e. t > 2.57 s: never inside the 2 s history
    assert stats.expert_ttc_violations == 0
    assert stats.expert_comfort_violations == 0
    # Fig. 3 population: vehicles observed over the whole history except the expert (rows 1,2,3,4,7,8)
    assert len(stats.observed_heading_deviation) == 6
    assert sorted(stats.observed_heading_deviation.tolist())[-1] == pytest.approx(0.3)


def test_filters_and_the_per_scene_draw(sample):
    cfg = SelectionConfig(filters=FilterConfig.parse("disp,ttc", d_min=3.0, k_ttc=0))
    stats = candidate_stats(sample, cfg)
    np.testing.assert_array_equal(stats.passes_filters, [True, False, False])  # 7 tailgates, 8 stands still
    assert sample.tracks.track_id[select_rows(stats, 0.5, 2, np.random.default_rng(0))].tolist() == ["1"]
    np.testing.assert_allclose(filtered_probabilities(stats, 0.5), [1.0, 0.0, 0.0])
    stats_all = candidate_stats(sample, SelectionConfig())
    p = filtered_probabilities(stats_all, 0.1)
    np.testing.assert_allclose(p, selection_probabilities(np.array([0.3, 0.0, 0.0]), 0.1))
    assert math.isclose(p[0], math.exp(3) / (math.exp(3) + 2))


def test_fingerprint_is_stable_and_sensitive():
    a = SelectionConfig(filters=FilterConfig.parse("ttc,disp"))
    b = SelectionConfig(filters=FilterConfig.parse("disp,ttc"))
    assert a.fingerprint() == b.fingerprint()
    assert a.fingerprint() == FINGERPRINT  # pinned: a change invalidates every on-disk index cache
    for changed in (
        SelectionConfig(radius=40.0, filters=a.filters),
        SelectionConfig(observed="history", filters=a.filters),
        SelectionConfig(drivable_tolerance=0.0, filters=a.filters),
        SelectionConfig(filters=FilterConfig.parse("disp,ttc", d_min=2.0)),
        SelectionConfig(filters=FilterConfig.parse("disp,ttc", comfort_mode="all")),
        SelectionConfig(filters=FilterConfig.parse("disp")),
        SelectionConfig(weight="jerk", filters=a.filters),
    ):
        assert changed.fingerprint() != a.fingerprint()
