"""Realism over 100 generated scenes: behaviour shares in stated ranges, no overlaps, on the road.

The ranges (justified in docs/procedural.md, "Procedural traffic") bracket the measured shares with margin:
turning tracks 2-20 % (NGSIM Lankershim ~5 %, nuPlan-like urban data a few % to 20 %), lane changes
2-15 %, stops (>= 1 s below 0.5 m/s after moving; many at lights) 10-45 %, barely moving (< 3 m)
0.5-15 % of the non-parked vehicles.
"""

from __future__ import annotations

import numpy as np
import pytest

from surround_aug.io.procedural import generate_scene, parked_rows
from tests.procedural.realism import off_drivable, overlapping_pairs, vehicle_behaviours

RANGES = {"turn": (0.02, 0.20), "lane_change": (0.02, 0.15), "stop": (0.10, 0.45), "static": (0.005, 0.15)}


@pytest.fixture(scope="module")
def scenes():
    return [generate_scene(2024, i) for i in range(100)]


def test_behaviour_shares_lie_in_their_ranges(scenes):
    flags = [vehicle_behaviours(s) for s in scenes]
    shares = {k: float(np.concatenate([f[k] for f in flags]).mean()) for k in RANGES}
    for key, (lo, hi) in RANGES.items():
        assert lo <= shares[key] <= hi, (key, shares)
    # the maneuvers come from where they should: turns only at junctions, lane changes everywhere
    turns = {s.tags[0]: 0 for s in scenes}
    for s, f in zip(scenes, flags, strict=True):
        turns[s.tags[0]] += int(f["turn"].sum())
    assert turns["straight"] == 0 and turns["intersection"] > 0 and turns["tjunction"] > 0


def test_no_two_vehicle_boxes_overlap(scenes):
    bad = {s.scene_id: overlapping_pairs(s)[:3] for s in scenes if overlapping_pairs(s)}
    assert not bad


def test_moving_vehicles_stay_on_the_drivable_area_and_parked_ones_do_not(scenes):
    bad = {s.scene_id: off_drivable(s).tolist() for s in scenes if len(off_drivable(s))}
    assert not bad
    parked = [s.map.drivable_mask(s.tracks.position[parked_rows(s), 0], 0.5) for s in scenes if len(parked_rows(s))]
    assert len(parked) > 50 and not np.concatenate(parked).any()  # eligibility drops them
