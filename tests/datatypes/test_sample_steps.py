"""sample_steps (vectorized) agrees with designate_expert applied step by step."""

from __future__ import annotations

import numpy as np
import pytest

from surround_aug.datatypes import SampleWindow
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.datatypes.enums import AgentType
from surround_aug.windows import designate_expert, sample_steps, windows_observed


def _scene(rng: np.random.Generator, expert_index: int, num_steps: int = 40):
    a = 5
    pos = rng.uniform(-20, 20, (a, 1, 2)) + np.linspace(0, 5, num_steps)[None, :, None]
    valid = np.ones((a, num_steps), bool)
    for i in range(a):  # random gaps
        gaps = rng.integers(0, num_steps, rng.integers(0, 3))
        valid[i, gaps] = False
    types = rng.choice([AgentType.VEHICLE, AgentType.PEDESTRIAN], a)
    tracks = tracks_from_positions(pos, 0.1, valid=valid, agent_type=types)
    return scene_from_tracks(tracks, straight_road(2), 0.1, expert_index=expert_index)


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("expert_index", [-1, 0, 2])
def test_matches_designate_expert_step_by_step(seed, expert_index):
    scene = _scene(np.random.default_rng(seed), expert_index)
    window = SampleWindow(history_steps=6, future_steps=8, stride=2)
    steps = np.arange(window.current, scene.num_steps - window.future_steps, window.stride)
    expected = [s for s in steps if designate_expert(scene, int(s), window) >= 0]
    got = sample_steps(scene, window)
    assert got.dtype == np.int64
    np.testing.assert_array_equal(got, expected)


def test_windows_observed_hand_case():
    valid = np.array([[1, 1, 0, 1, 1, 1], [1, 1, 1, 1, 1, 1]], bool)
    out = windows_observed(valid, np.array([0, 1, 3]), 3)
    np.testing.assert_array_equal(out, [[False, False, True], [True, True, True]])


def test_window_longer_than_the_scene_gives_no_step():
    scene = _scene(np.random.default_rng(0), 0, num_steps=10)
    assert sample_steps(scene, SampleWindow(6, 8)).shape == (0,)
