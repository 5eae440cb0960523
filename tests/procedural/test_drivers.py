"""Driver types: drawn by share within their ranges, only for cars, from their own generator; they move the
traffic the way their parameters say (shorter headways and higher speeds for aggressive drivers)."""

from __future__ import annotations

import json
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from surround_aug.cli import main
from surround_aug.io.procedural import ProceduralConfig, generate_scene
from surround_aug.io.procedural.drivers import DRIVER_TYPES, RANGED, draw_driver_types
from surround_aug.io.procedural.generator import MAX_SPEED_FACTOR
from surround_aug.io.procedural.manifest import config_from_dict, config_to_dict
from surround_aug.io.scene_cache import read_scene
from surround_aug.traffic_statistics import traffic_statistics

NAMES = tuple(DRIVER_TYPES)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**31), n=st.integers(1, 300), car_share=st.floats(0.0, 1.0))
def test_each_car_draws_within_its_types_ranges_and_nothing_else_draws(seed, n, car_share):
    rng = np.random.default_rng(seed)
    cars = rng.random(n) < car_share
    types, params = draw_driver_types(cars, NAMES, (), np.random.default_rng(seed + 1))
    assert ((types >= 0) == cars).all()
    for name in (*RANGED, "lc_headway", "lc_safe_decel"):
        assert np.isnan(params[name][~cars]).all()
    for t, name in enumerate(NAMES):
        mine = types == t
        for field in RANGED:
            lo, hi = getattr(DRIVER_TYPES[name], field)
            assert ((params[field][mine] >= lo) & (params[field][mine] <= hi)).all()
        assert (params["lc_headway"][mine] == DRIVER_TYPES[name].lc_headway).all()
    assert max(t.speed_factor[1] for t in DRIVER_TYPES.values()) <= MAX_SPEED_FACTOR  # the maps stay long enough


def test_types_come_in_their_shares_or_the_given_weights():
    cars = np.ones(40_000, bool)
    types, _ = draw_driver_types(cars, NAMES, (), np.random.default_rng(0))
    shares = np.bincount(types, minlength=3) / len(cars)
    want = np.array([DRIVER_TYPES[n].share for n in NAMES])
    np.testing.assert_allclose(shares, want / want.sum(), atol=0.01)  # 0.01 is > 4 binomial sd at n = 40,000
    only_aggressive, _ = draw_driver_types(cars[:500], NAMES, (0.0, 0.0, 1.0), np.random.default_rng(0))
    assert (only_aggressive == NAMES.index("aggressive")).all()


def test_driver_types_keep_the_rest_of_the_scene_and_are_deterministic():
    """Their draws come from their own generator ([seed, index, 2]): the map, the lights, who is where at the
    start and every agent's size are those of the scene without them; only the motion differs."""
    base = ProceduralConfig(duration_s=12.0)
    typed = replace(base, driver_types=NAMES)
    for index in range(3):
        plain, a, b = generate_scene(4, index, base), generate_scene(4, index, typed), generate_scene(4, index, typed)
        np.testing.assert_array_equal(a.tracks.position, b.tracks.position)
        np.testing.assert_array_equal(plain.traffic_lights, a.traffic_lights)
        np.testing.assert_array_equal(plain.tracks.size, a.tracks.size)
        np.testing.assert_array_equal(plain.tracks.position[:, 0], a.tracks.position[:, 0])
        assert plain.map.num_lanes == a.map.num_lanes and plain.tags == a.tags
    moved = [generate_scene(4, i, base).tracks.position[:, -1] for i in range(3)]
    assert any(not np.array_equal(m, generate_scene(4, i, typed).tracks.position[:, -1]) for i, m in enumerate(moved))


def _pooled(weights: tuple[float, float, float], n: int = 24):
    config = ProceduralConfig(duration_s=12.0, driver_types=NAMES, driver_type_weights=weights)
    stats = [traffic_statistics(generate_scene(11, i, config)) for i in range(n)]
    return np.concatenate([s.headway for s in stats]), np.concatenate([s.speed for s in stats])


def test_aggressive_traffic_follows_closer_and_drives_faster_than_cautious_traffic():
    """The same 24 scenes with every car cautious, then every car aggressive (desired time gaps 1.6-2.4 s against
    0.6-1.1 s, desired speeds 0.80-0.95 against 1.00-1.10 of the limit): the measured median headway falls by
    more than 0.3 s and the median speed rises."""
    headway_c, speed_c = _pooled((1.0, 0.0, 0.0))
    headway_a, speed_a = _pooled((0.0, 0.0, 1.0))
    assert len(headway_c) > 200 and len(headway_a) > 200
    assert np.median(headway_a) < np.median(headway_c) - 0.3
    assert np.median(speed_a) > np.median(speed_c)


def test_bad_driver_type_settings_are_named():
    with pytest.raises(ValueError, match=r"unknown driver types \['reckless'\]"):
        ProceduralConfig(driver_types=("reckless",))
    with pytest.raises(ValueError, match="driver_type_weights"):
        ProceduralConfig(driver_types=("normal", "cautious"), driver_type_weights=(1.0,))
    with pytest.raises(ValueError, match="driver_type_weights"):
        ProceduralConfig(driver_types=("normal",), driver_type_weights=(-1.0,))


def test_driver_types_survive_the_manifest_and_the_generate_command(tmp_path, cli_error):
    config = ProceduralConfig(driver_types=NAMES, driver_type_weights=(1.0, 2.0, 1.0))
    assert config_from_dict(json.loads(json.dumps(config_to_dict(config)))) == config
    out = tmp_path / "cache"
    assert main(["generate", "--out", str(out), "-n", "2", "--seed", "4", "--driver-types", "all"]) == 0
    record = json.loads((out / "generator.json").read_text())
    assert tuple(record["config"]["driver_types"]) == NAMES
    scene = read_scene(sorted(out.glob("*.scene.npz"))[0])
    want = generate_scene(4, 0, ProceduralConfig(driver_types=NAMES))
    np.testing.assert_array_equal(scene.tracks.position, want.tracks.position)
    assert "unknown driver types" in cli_error(
        ["generate", "--out", str(tmp_path / "x"), "-n", "1", "--driver-types", "wild"]
    )
