import numpy as np
import pytest

from planners.experiments.statistics import mean_std, paired_bootstrap


def test_mean_std_matches_hand_values():
    assert mean_std(np.array([1.0, 2.0, 3.0])) == pytest.approx((2.0, 1.0))
    assert mean_std(np.array([5.0])) == (5.0, 0.0)


def test_constant_shift_gives_degenerate_ci():
    base = {0: {"a": 0.5, "b": 0.7, "c": 0.2}, 1: {"a": 0.1, "b": 0.9, "c": 0.4}}
    var = {s: {k: v + 0.1 for k, v in d.items()} for s, d in base.items()}
    diff = paired_bootstrap(var, base, rng=np.random.default_rng(0))
    assert diff.mean == pytest.approx(0.1)
    assert diff.low == pytest.approx(0.1) and diff.high == pytest.approx(0.1)
    assert diff.verdict == "better" and diff.num_seeds == 2 and diff.num_scenarios == 6


def test_pairing_removes_scenario_variance():
    # Scenario difficulty varies hugely, the variant is uniformly +0.05: pairing must see it.
    rng = np.random.default_rng(1)
    hard = rng.uniform(0, 1, 200)
    base = {0: {str(i): float(h) for i, h in enumerate(hard)}}
    var = {0: {str(i): float(h) + 0.05 + rng.normal(0, 0.01) for i, h in enumerate(hard)}}
    diff = paired_bootstrap(var, base, rng=np.random.default_rng(2))
    assert diff.low > 0.04 and diff.high < 0.06


def test_zero_effect_is_inconclusive():
    rng = np.random.default_rng(3)
    base = {0: {str(i): float(v) for i, v in enumerate(rng.uniform(0, 1, 100))}}
    var = {0: {k: v + float(rng.normal(0, 0.2)) for k, v in base[0].items()}}
    diff = paired_bootstrap(var, base, rng=np.random.default_rng(4))
    assert diff.low < 0 < diff.high and diff.verdict == "inconclusive"


def test_unpaired_input_is_rejected():
    with pytest.raises(ValueError, match="no seed"):
        paired_bootstrap({0: {"a": 1.0}}, {1: {"a": 1.0}}, rng=np.random.default_rng(0))
    with pytest.raises(ValueError, match="seed 0: no test scenario"):
        paired_bootstrap({0: {"a": 1.0}}, {0: {"b": 1.0}}, rng=np.random.default_rng(0))


def test_per_seed_differences_are_each_seeds_mean_gap():
    base = {0: {"a": 0.5, "b": 0.7}, 2: {"a": 0.1, "b": 0.9}, 5: {"a": 0.3}}
    var = {0: {"a": 0.7, "b": 0.7}, 2: {"a": 0.0, "b": 0.6}}  # seed 0: +0.1; seed 2: (-0.1 - 0.3) / 2 = -0.2
    diff = paired_bootstrap(var, base, rng=np.random.default_rng(0))
    assert diff.per_seed == pytest.approx((0.1, -0.2))
    assert diff.mean == pytest.approx(-0.05) and diff.num_seeds == 2
