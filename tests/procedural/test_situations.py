"""Situations: each builds the scenes of its nuPlan type (the tagger finds it), deterministically, and a config
without one generates exactly the scenes of before."""

from __future__ import annotations

import numpy as np
import pytest

from planners.scenarios.tagger import tag_scenario
from surround_aug.cli import main
from surround_aug.datatypes import TrafficLight
from surround_aug.io.procedural import ProceduralConfig, generate_scene
from surround_aug.io.procedural.maps import build_network
from surround_aug.io.procedural.situations import SITUATIONS, signal_offset
from surround_aug.io.procedural.traffic import light_states
from surround_aug.io.scene_cache import read_scene

SCENES = 8
#: The tagger's hits of 8 scenes built for each type, at least (seed 7: deterministic, so this cannot flake;
#: measured 5-8 of 8, near_multiple_vehicles 2, docs/procedural.md).
#: cut_in and blocked_lane are events, not types; an unprotected left turn is tagged starting_left_turn.
AT_LEAST = {name: 4 for name in SITUATIONS} | {"near_multiple_vehicles": 2, "cut_in": 0, "blocked_lane": 0}
TYPE_OF = {"unprotected_left_turn": "starting_left_turn"}


def _scenes(name: str, n: int = SCENES, seed: int = 7):
    config = ProceduralConfig(duration_s=17.5, situations=(name,))
    return [generate_scene(seed, i, config) for i in range(n)]


@pytest.mark.parametrize("name", list(SITUATIONS))
def test_each_situation_is_generated_and_tagged_as_its_type(name):
    scenes = _scenes(name)
    assert all(f"situation:{name}" in s.tags for s in scenes)
    assert all(s.tags[0] in SITUATIONS[name].kinds for s in scenes)
    built_for = TYPE_OF.get(name, name)
    hits = sum(built_for in tag_scenario(s, 20, 150, 0) for s in scenes)  # the Table I window: 2 s history + 15 s
    assert hits >= AT_LEAST[name], f"{name}: tagged in {hits} of {SCENES} scenes built for it"


def test_situation_scenes_are_deterministic_per_seed_and_index():
    config = ProceduralConfig(duration_s=17.5, situations=tuple(SITUATIONS))
    for index in range(4):
        a, b = generate_scene(3, index, config), generate_scene(3, index, config)
        assert a.tags == b.tags
        np.testing.assert_array_equal(a.tracks.position, b.tracks.position)
        np.testing.assert_array_equal(a.traffic_lights, b.traffic_lights)
    tags = {generate_scene(3, i, config).tags[-1] for i in range(24)}
    assert len(tags) >= 8  # drawn per scene, not one for the stream


#: sha256 of a default scene's tracks (rounded to 0.1 mm / 0.1 mrad), lights and route, as generated before
#: situations existed (commit 139d705): the embedded default data must not move.
DEFAULT_SCENES = {
    12.0: "b543e435435920d2f93f047f23ff28fab13c569f3a05d5264e0a7bc46cd24869",
    17.5: "c8590d53cbd93e87148b8300c9fe5e4c54d0e26143462833c679b5b8214c1779",
}


@pytest.mark.parametrize("duration", sorted(DEFAULT_SCENES))
def test_a_config_without_situations_gives_the_scenes_of_before(duration):
    """The situation draws come from their own generator ([seed, index, 1]): the default scenes do not move."""
    import hashlib

    scene = generate_scene(5, 2, ProceduralConfig(duration_s=duration))
    assert not any(t.startswith("situation:") for t in scene.tags)
    digest = hashlib.sha256()
    for array in (
        np.round(scene.tracks.position, 4),
        np.round(scene.tracks.heading, 4),
        scene.tracks.valid,
        scene.traffic_lights,
        scene.route_lanes,
    ):
        digest.update(np.ascontiguousarray(array).tobytes())
    assert digest.hexdigest() == DEFAULT_SCENES[duration]


def test_a_queue_is_stopped_without_overlap_and_the_expert_inside_it():
    for scene in _scenes("stationary_in_traffic", 4):
        tr = scene.tracks
        assert tr.speed[0, 0] == 0.0
        ahead = (tr.valid[1:, 0]) & (np.linalg.norm(tr.position[1:, 0] - tr.position[0, 0], axis=-1) < 15.0)
        assert ahead.sum() >= 4  # queued around it, on its lane and both neighbours
        # no two vehicle boxes overlap at the start (bumper gaps >= 0 along each lane)
        from surround_aug.geometry.boxes import box_corners, boxes_overlap

        rows = np.flatnonzero(tr.valid[:, 0] & (tr.agent_type == 0))
        corners = box_corners(tr.position[rows, 0], tr.heading[rows, 0], *tr.size[rows, 0].T)
        i, j = np.triu_indices(len(rows), 1)
        assert not boxes_overlap(corners[i], corners[j]).any()


def test_a_cut_in_changes_into_the_experts_lane_ahead_of_it():
    entered = 0
    for scene in _scenes("cut_in"):
        tr = scene.tracks
        h = tr.heading[0]
        rel = tr.position[1] - tr.position[0]
        lat = -rel[:, 0] * np.sin(h) + rel[:, 1] * np.cos(h)
        lon = rel[:, 0] * np.cos(h) + rel[:, 1] * np.sin(h)
        assert abs(abs(lat[0]) - 3.5) < 0.1 and lon[0] > 0  # starts ahead in a neighbour lane
        inside = np.flatnonzero((np.abs(lat) < 1.0) & (lon > 0))
        entered += bool(len(inside)) and inside[0] * scene.dt < 8.0
    assert entered >= 4, f"the cut-in vehicle entered the expert's lane within 8 s in {entered} of {SCENES} scenes"


def test_a_blocker_stays_stopped_partly_in_the_lane_and_the_expert_changes_lane_past_it():
    """The blocker (row 1) never moves; what it leaves of the lane (3.5 m less the 1.6-2.1 m it covers) is narrower
    than the expert; the expert ends a lane to the left, past it and moving, in every one of the 8 scenes (seed 7;
    31 of the first 32: where the gap test fails until the expert is too slow to change, it waits behind it); no two
    boxes overlap."""
    from tests.procedural.realism import overlapping_pairs

    spec = SITUATIONS["blocked_lane"].blocker
    passed = 0
    for scene in _scenes("blocked_lane"):
        tr = scene.tracks
        assert tr.valid[1].all() and np.abs(tr.position[1] - tr.position[1, :1]).max() == 0.0
        h = tr.heading[0, 0]
        rel = tr.position[1, 0] - tr.position[0, 0]
        lat0 = -rel[0] * np.sin(h) + rel[1] * np.cos(h)  # + left of the expert's start
        covered = 3.5 / 2 + lat0 + tr.size[1, 0, 1] / 2  # from the lane's right edge to the blocker's left side
        assert spec.into_lane[0] - 1e-6 <= covered <= spec.into_lane[1] + 1e-6
        assert 3.5 - covered < tr.size[0, 0, 1]
        end = tr.position[0, -1] - tr.position[0, 0]
        lat_end = -end[0] * np.sin(h) + end[1] * np.cos(h)
        ahead = (tr.position[0, -1] - tr.position[1, -1]) @ np.array([np.cos(h), np.sin(h)])
        passed += abs(lat_end - 3.5) < 0.2 and ahead > 0 and tr.speed[0, -1] > 3.0
        assert overlapping_pairs(scene) == []
    assert passed == SCENES


def test_permissive_lefts_come_in_the_drawn_share_of_signalized_scenes():
    """``permissive_left`` is the share of signalized scenes built on the permissive plan (tagged
    ``lefts:permissive``; the plan itself: tests/procedural/test_traffic.py); 0 keeps the protected phases."""
    config = ProceduralConfig(permissive_left=0.5)
    scenes = [generate_scene(9, i, config) for i in range(60)]
    signalized = [s for s in scenes if s.tags[0] in ("intersection", "tjunction")]
    tagged = [s for s in signalized if "lefts:permissive" in s.tags]
    assert not any("lefts:permissive" in s.tags for s in scenes if s not in signalized)
    assert 0.3 * len(signalized) <= len(tagged) <= 0.7 * len(signalized) and len(signalized) >= 30
    always = ProceduralConfig(permissive_left=1.0)
    assert all("lefts:permissive" in generate_scene(9, i, always).tags for i in range(60) if scenes[i] in signalized)
    assert not any("lefts:permissive" in generate_scene(9, i, ProceduralConfig()).tags for i in range(20))
    assert all("lefts:permissive" in s.tags for s in _scenes("unprotected_left_turn", 4))
    with pytest.raises(ValueError, match="permissive_left"):
        ProceduralConfig(permissive_left=1.5)


def test_a_lead_starts_in_the_gap_and_length_it_was_drawn_with():
    spec = SITUATIONS["behind_long_vehicle"].lead
    for scene in _scenes("behind_long_vehicle", 4):
        tr = scene.tracks
        h = tr.heading[0, 0]
        rel = tr.position[1, 0] - tr.position[0, 0]
        lon = rel[0] * np.cos(h) + rel[1] * np.sin(h)
        gap = lon - (tr.size[0, 0, 0] + tr.size[1, 0, 0]) / 2
        assert spec.gap[0] - 1e-6 <= gap <= spec.gap[1] + 1e-6
        assert spec.length[0] <= tr.size[1, 0, 0] <= spec.length[1]
        assert abs(tr.speed[1, 0] - tr.speed[0, 0]) < 1e-6  # the expert starts at its lead's speed


def test_signal_offset_gives_the_asked_light_over_the_interval():
    net = build_network("intersection", 2, 13.9, 200.0)
    timing = {"green": 6.0, "yellow": 3.0, "all_red": 1.0, "walk": 6.0, "clearance": 3.0}
    rng = np.random.default_rng(0)
    route = 0
    phase = int(net.lane_phase[net.signal_lane[route]])
    for state, at in ((TrafficLight.GREEN, (1.0, 4.0)), (TrafficLight.RED, (0.0, 10.0))):
        offset = signal_offset(net, route, state, at, timing, rng)
        states, _ = light_states(np.linspace(*at, 31), net.num_phases, offset, **timing)
        assert (states[phase] == state).all()
    # green lasts 6 s: no offset keeps it over 7 s
    assert signal_offset(net, route, TrafficLight.GREEN, (0.0, 7.0), timing, rng) is None


def test_bad_situation_settings_are_named():
    with pytest.raises(ValueError, match="unknown situations"):
        ProceduralConfig(situations=("roundabout_chaos",))
    with pytest.raises(ValueError, match="one non-negative weight per situation"):
        ProceduralConfig(situations=("changing_lane",), situation_weights=(1.0, 2.0))
    with pytest.raises(ValueError, match="needs a map kind"):
        ProceduralConfig(situations=("stationary_in_traffic",)).with_kinds(("straight",))


def test_generate_command_builds_every_situation(tmp_path, capsys):
    out = tmp_path / "cache"
    assert (
        main(["generate", "--out", str(out), "-n", "22", "--seed", "1", "--duration", "17.5", "--situations", "all"])
        == 0
    )
    text = capsys.readouterr().out
    assert "situations: " in text
    seen = {t for f in out.glob("*.scene.npz") for t in read_scene(f).tags if t.startswith("situation:")}
    assert len(seen) >= 8
