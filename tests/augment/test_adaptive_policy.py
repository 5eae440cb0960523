"""The adaptive per-scene policy (beyond the paper): N_s by rarity of the expert's behaviour."""

import numpy as np
import pytest

from surround_aug.index import SelectionIndex
from surround_aug.policies import Adaptive, PerScene
from surround_aug.selection import SelectionConfig


def _index(expert_h, pool=3):
    n = len(expert_h)
    k = n * pool
    return SelectionIndex(
        offsets=np.arange(n + 1, dtype=np.int64) * pool,
        rows=np.tile(np.arange(1, pool + 1), n).astype(np.int64),
        heading_deviation=np.linspace(0.1, 1.0, k),
        displacement=np.full(k, 10.0),
        comfort_violations=np.zeros(k, np.int64),
        ttc_violations=np.zeros(k, np.int64),
        passes_filters=np.ones(k, bool),
        selection_weight=np.linspace(0.1, 1.0, k),
        scene_ids=np.asarray([f"s{i}" for i in range(n)]),
        current_steps=np.full(n, 20, np.int64),
        expert_heading_deviation=np.asarray(expert_h, float),
        expert_displacement=np.full(n, 10.0),
        expert_comfort_violations=np.zeros(n, np.int64),
        expert_ttc_violations=np.zeros(n, np.int64),
        observed_offsets=np.zeros(n + 1, np.int64),
        observed_heading_deviation=np.zeros(0),
        config=SelectionConfig(),
    )


def test_rare_expert_behaviour_gets_more_draws():
    # bins of 0.1 rad: three routine experts in bin 0, one turning expert in bin 9.
    # share = [1, 1, 1, 1/3] -> N_s = 1 + round(1 - share) = [1, 1, 1, 2].
    idx = _index([0.01, 0.02, 0.05, 0.9])
    policy = Adaptive(n_min=1, n_max=2, tau=0.5, bin_width=0.1)
    np.testing.assert_array_equal(policy.counts(idx), [1, 1, 1, 2])
    plan = policy.plan(idx, seed=0, epoch=0)
    np.testing.assert_array_equal(plan.base_index, [0, 1, 2, 3, 3])
    assert len(set(plan.row[plan.base_index == 3].tolist())) == 2  # without replacement


def test_uniform_behaviour_reduces_to_per_scene():
    idx = _index([0.01, 0.02, 0.03])
    a = Adaptive(n_min=1, n_max=3, tau=0.5).plan(idx, seed=4, epoch=2)
    b = PerScene(n_s=1, tau=0.5).plan(idx, seed=4, epoch=2)
    np.testing.assert_array_equal(a.row, b.row)
    np.testing.assert_allclose(a.probability, b.probability)


def test_bad_arguments():
    with pytest.raises(ValueError, match="n_min <= n_max"):
        Adaptive(n_min=3, n_max=2)
    with pytest.raises(ValueError, match="bin_width"):
        Adaptive(bin_width=0.0)
