"""generate_scene: determinism, validity, the expert, noise, caching."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from surround_aug.datatypes import AgentType, Scene, TrafficLight
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.io.procedural import (
    NoiseConfig,
    ProceduralConfig,
    cache_scenes,
    generate_scene,
    generate_scenes,
    parked_rows,
)
from surround_aug.io.scene_cache import read_scene
from surround_aug.route import nearest_lanes


def arrays(scene: Scene) -> dict[str, np.ndarray]:
    tr = scene.tracks
    return {f.name: getattr(tr, f.name) for f in dataclasses.fields(tr)} | {
        "lights": scene.traffic_lights,
        "route": scene.route_lanes,
        "points": scene.map.centerlines.points,
    }


def test_same_seed_and_index_give_identical_scenes():
    for index in range(6):
        a, b = generate_scene(3, index), generate_scene(3, index)
        assert a.scene_id == b.scene_id == f"procedural-{a.tags[0]}-s3-i{index}"
        for key, value in arrays(a).items():
            assert np.array_equal(value, arrays(b)[key]), key
    x, y = generate_scene(3, 0), generate_scene(4, 0)
    assert x.tracks.position.shape != y.tracks.position.shape or not np.allclose(x.tracks.position, y.tracks.position)


def test_generate_scenes_streams_the_same_scenes():
    stream = generate_scenes(3, 5)
    assert iter(stream) is stream
    for i, scene in enumerate(stream):
        assert np.array_equal(scene.tracks.position, generate_scene(5, i).tracks.position)


@pytest.fixture(scope="module")
def scenes():
    return [generate_scene(11, i) for i in range(24)]


def test_scenes_are_valid_and_nuplan_like(scenes):
    kinds = {s.tags[0] for s in scenes}
    assert kinds == {"intersection", "tjunction", "straight"}
    for s in scenes:
        s.validate()
        assert s.source == "procedural" and s.num_steps == 121 and np.allclose(np.diff(s.timestamps), 0.1)
        types = set(s.tracks.agent_type.tolist())
        assert AgentType.VEHICLE in types and AgentType.EGO not in types
        if s.tags[0] != "straight":
            assert AgentType.PEDESTRIAN in types or len(s.map.crosswalks) > 0
            lit = s.traffic_lights[s.map.is_connector]
            assert np.isin(lit, (TrafficLight.GREEN, TrafficLight.YELLOW, TrafficLight.RED)).all()
            assert (
                s.traffic_lights[~s.map.is_connector & ~np.isin(np.arange(s.map.num_lanes), s.map.stop_line_lane)]
                == TrafficLight.UNKNOWN
            ).all()
        else:
            assert (s.traffic_lights == TrafficLight.UNKNOWN).all()
    bikes = sum(int((s.tracks.agent_type == AgentType.BICYCLE).sum()) for s in scenes)
    peds = sum(int((s.tracks.agent_type == AgentType.PEDESTRIAN).sum()) for s in scenes)
    assert bikes > 0 and peds > 0
    lengths = np.concatenate([s.tracks.size[s.tracks.agent_type == AgentType.VEHICLE, 0, 0] for s in scenes])
    assert lengths.min() >= 3.9 and lengths.max() > 8.0  # cars and some trucks/buses


def test_expert_is_observed_throughout_and_follows_its_route(scenes):
    for s in scenes:
        e = s.expert_index
        assert e == 0 and s.tracks.valid[e].all() and s.tracks.agent_type[e] == AgentType.VEHICLE
        assert e not in parked_rows(s)
        assert len(s.route_lanes) >= 1
        lanes, dist = nearest_lanes(s.map, s.tracks.position[e], s.tracks.heading[e])
        on_route = np.isin(lanes, s.route_lanes) & (dist < 2.0)
        assert on_route.mean() > 0.95, s.scene_id
        # it entered at the border: its first lane is where a route starts
        assert s.route_lanes[0] not in s.map.successors[:, 1]


def test_heading_and_velocity_are_consistent_with_motion(scenes):
    for s in scenes:
        tr = s.tracks
        rows = np.flatnonzero(tr.agent_type != AgentType.PEDESTRIAN)
        v, p, h, valid = tr.velocity[rows], tr.position[rows], tr.heading[rows], tr.valid[rows]
        both = valid[:, 1:-1] & valid[:, 2:] & valid[:, :-2]
        fd = (p[:, 2:] - p[:, :-2]) / (2 * s.dt)
        assert np.abs(fd - v[:, 1:-1])[both].max() < 0.35  # central difference vs the recorded velocity
        speed = np.linalg.norm(v, axis=-1)
        moving = valid & (speed > 1.0)
        diff = wrap_angle(np.arctan2(v[..., 1], v[..., 0]) - h)
        assert np.abs(diff[moving]).max() < np.deg2rad(5)
        parked = np.isin(rows, parked_rows(s))
        assert (speed[parked] == 0).all()


def test_noise_is_off_by_default_and_spares_the_expert():
    assert not ProceduralConfig().noise.enabled
    clean = generate_scene(2, 1)
    noisy = generate_scene(2, 1, ProceduralConfig(noise=NoiseConfig.sensor_like()))
    assert np.array_equal(clean.tracks.position[0], noisy.tracks.position[0]) and noisy.tracks.valid[0].all()
    both = clean.tracks.valid[1:] & noisy.tracks.valid[1:]
    err = np.linalg.norm(noisy.tracks.position[1:] - clean.tracks.position[1:], axis=-1)[both]
    assert 0.1 < np.sqrt((err**2).mean() / 2) < 0.2  # per-axis std 0.15 m
    dropped = clean.tracks.valid[1:] & ~noisy.tracks.valid[1:]
    assert 0 < dropped.mean() < 0.1
    assert not (~clean.tracks.valid[1:] & noisy.tracks.valid[1:]).any()  # noise never invents observations


def test_duration_kinds_and_config_checks():
    long = generate_scene(0, 0, ProceduralConfig(duration_s=20.0, kinds=("intersection",), kind_weights=(1.0,)))
    assert long.num_steps == 201 and long.tracks.valid[0].all() and long.tags[0] == "intersection"
    only = ProceduralConfig().with_kinds(("straight",))
    assert {generate_scene(0, i, only).tags[0] for i in range(4)} == {"straight"}
    with pytest.raises(ValueError, match="kinds"):
        ProceduralConfig(kinds=("roundabout",), kind_weights=(1.0,))
    with pytest.raises(ValueError, match="kind_weights"):
        ProceduralConfig(kind_weights=(1.0,))
    with pytest.raises(ValueError, match="sim_dt"):
        ProceduralConfig(sim_dt=0.25)
    with pytest.raises(ValueError, match="lane_change_prob"):
        ProceduralConfig(lane_change_prob=1.5)
    with pytest.raises(ValueError, match="noise"):
        NoiseConfig(position_std=-1.0)


def test_cache_scenes_round_trip(tmp_path):
    config = ProceduralConfig().with_kinds(("straight", "tjunction"))
    paths = cache_scenes(tmp_path / "one", 3, 9, config)
    assert [p.name for p in paths] == [f"{generate_scene(9, i, config).scene_id}.scene.npz" for i in range(3)]
    for i, path in enumerate(paths):
        back, fresh = read_scene(path), generate_scene(9, i, config)
        for key, value in arrays(fresh).items():
            assert np.array_equal(value, arrays(back)[key]), key
    two = cache_scenes(tmp_path / "two", 3, 9, config, workers=2)
    assert [p.name for p in two] == [p.name for p in paths]
    assert all(
        np.array_equal(read_scene(a).tracks.position, read_scene(b).tracks.position)
        for a, b in zip(paths, two, strict=True)
    )


def test_cache_scenes_over_several_chunks_keeps_index_order_and_shows_progress(tmp_path, capsys):
    config = ProceduralConfig(duration_s=3.0).with_kinds(("straight",))
    indices = list(range(40, 20, -1))  # 20 scenes: two chunks of the work (16 + 4), given in reverse
    one = cache_scenes(tmp_path / "one", 0, 5, config, indices=indices, progress=True)
    assert "generate" in capsys.readouterr().err  # the bar, on stderr
    two = cache_scenes(tmp_path / "two", 0, 5, config, workers=2, indices=indices, progress=False)
    assert capsys.readouterr().err == ""
    expected = [f"{generate_scene(5, i, config).scene_id}.scene.npz" for i in indices]
    assert [p.name for p in one] == [p.name for p in two] == expected
    for a, b in zip(one, two, strict=True):
        assert np.array_equal(read_scene(a).tracks.position, read_scene(b).tracks.position)


def test_a_shoulder_is_tagged_and_widens_only_the_drivable_area():
    from dataclasses import replace

    from surround_aug.io.procedural import ProceduralConfig
    from surround_aug.io.procedural.generator import generate_scene

    plain = generate_scene(5, 3, ProceduralConfig())
    paved = generate_scene(5, 3, replace(ProceduralConfig(), shoulder_width=1.0))
    assert not any(t.startswith("shoulder:") for t in plain.tags) and "shoulder:1" in paved.tags
    np.testing.assert_array_equal(plain.tracks.position, paved.tracks.position)  # the same traffic
    assert len(paved.map.drivable_areas) > len(plain.map.drivable_areas)
