"""The loaders on the real data in ../shared/data: every file loads, matches its manifest, and the
``inspect`` totals are pinned (skipped, saying why, when the data is absent)."""

from __future__ import annotations

import csv

import numpy as np
import pytest

from surround_aug.commands.inspect import scene_row, total_row
from surround_aug.datatypes import AgentType, SampleWindow, TrafficLight
from surround_aug.io.load import load_scenes, scan
from surround_aug.io.scene_cache import read_scene, write_scene

pytestmark = pytest.mark.data


@pytest.fixture(scope="module")
def ngsim(shared_data):
    return list(load_scenes([shared_data / "commonroad_ngsim"]))


@pytest.fixture(scope="module")
def av2(shared_data):
    pytest.importorskip("pyarrow")
    return list(load_scenes([shared_data / "argoverse2_sample"]))


def test_ngsim_matches_manifest(shared_data, ngsim):
    rows = {r["benchmark_id"]: r for r in csv.DictReader(open(shared_data / "commonroad_ngsim" / "manifest.csv"))}
    assert sorted(s.scene_id for s in ngsim) == sorted(rows)
    long_tracks = 0
    for s in ngsim:
        r = rows[s.scene_id]
        assert s.num_steps == int(r["last_step"]) + 1
        assert s.num_agents == int(r["n_dynamic_obstacles"])
        assert s.map.num_lanes == int(r["n_lanelets"])
        assert s.dt == pytest.approx(float(r["dt_s"]))
        long_tracks += int((s.tracks.valid.sum(1) >= 80).sum())
        assert (s.tracks.agent_type == AgentType.VEHICLE).all() and s.expert_index == -1
        # lights only where the manifest has traffic lights
        assert (s.traffic_lights != TrafficLight.UNKNOWN).any() == (int(r["n_traffic_lights"]) > 0)
        assert s.map.is_connector.any() == (int(r["n_intersections"]) > 0)
    assert long_tracks == 900  # README: tracks >= 8 s


def test_ngsim_geometry_is_consistent(ngsim):
    for s in ngsim[::7]:
        tr = s.tracks
        v = tr.valid
        # velocity is along the heading (scalar speed in the file)
        ang = np.arctan2(tr.velocity[..., 1], tr.velocity[..., 0])
        moving = v & (tr.speed > 1.0)
        assert np.abs(np.angle(np.exp(1j * (ang - tr.heading))))[moving].max() < 1e-9
        # most vehicle positions lie on the map's lanes
        assert s.map.drivable_mask(tr.position[v], tolerance=1.0).mean() > 0.9


@pytest.mark.parametrize(
    "window, expected",
    [
        (
            SampleWindow(21, 80),
            {
                "scenes": 56,
                "vehicles": 2283,
                "steps": 3983,
                "lanes": 3286,
                "lights": 1036,
                "samples": 172,
                "too_short": 48,
            },
        ),
        (
            SampleWindow(11, 30),
            {
                "scenes": 56,
                "vehicles": 2283,
                "steps": 3983,
                "lanes": 3286,
                "lights": 1036,
                "samples": 1985,
                "too_short": 11,
            },
        ),
    ],
)
def test_ngsim_inspect_totals(ngsim, window, expected):
    total = total_row([scene_row(s, window) for s in ngsim], 0, 0, window)
    assert {k: total[k] for k in expected} == expected


@pytest.mark.parametrize("window, samples", [(SampleWindow(21, 80), 10), (SampleWindow(11, 30), 70)])
def test_av2_inspect_totals(av2, window, samples):
    total = total_row([scene_row(s, window) for s in av2], 0, 0, window)
    expected = {
        "scenes": 1,
        "agents": 58,
        "vehicles": 40,
        "pedestrians": 14,
        "bicycles": 4,
        "steps": 110,
        "lanes": 71,
        "crosswalks": 6,
        "lights": 0,
        "samples": samples,
        "too_short": 0,
    }
    assert {k: total[k] for k in expected} == expected


def test_av2_scene(av2):
    (s,) = av2
    assert s.tracks.track_id[s.expert_index] == "AV" and s.tracks.valid[s.expert_index].all()
    np.testing.assert_allclose(s.tracks.position[s.expert_index, 0], [0.0, 0.0])
    assert s.map.is_connector.sum() == 32 and len(s.map.drivable_areas) == 2  # README: 32 intersection segments
    ego = s.tracks.position[s.expert_index]
    assert s.map.drivable_mask(ego, tolerance=0.5).all()


def test_real_scene_cache_round_trip(ngsim, tmp_path):
    s = max(ngsim, key=lambda x: x.num_agents)
    back = read_scene(write_scene(s, tmp_path))
    for name in ("position", "heading", "velocity", "valid", "track_id"):
        np.testing.assert_array_equal(getattr(back.tracks, name), getattr(s.tracks, name))
    np.testing.assert_array_equal(back.traffic_lights, s.traffic_lights)
    assert back.tags == s.tags and back.source_file == s.source_file


def test_unknown_files_are_counted(shared_data):
    found = scan([shared_data])
    assert len(found.files) == 57
    assert sorted(p.name for p in found.unknown) == [
        "LICENSE-argoverse2.txt",
        "LICENSE-commonroad_ngsim.txt",
        "README.md",
        "manifest.csv",
    ]
