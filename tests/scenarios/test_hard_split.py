"""Hard-split selection with a fake scorer, the YAML round trip, and the CLI on hand-built scenes."""

from __future__ import annotations

import numpy as np
import pytest

from planners.scenarios.hard_split import (
    Candidate,
    SplitEntry,
    curate_hard,
    enumerate_candidates,
    load_split,
    write_split,
)
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions

DT = 0.1


def _scene(name: str, speed: float, steps: int = 120):
    p = np.stack([speed * DT * np.arange(steps), np.zeros(steps)], -1)[None]
    return scene_from_tracks(tracks_from_positions(p, DT), straight_road(1), DT, scene_id=name)


def test_enumerate_counts_windows_and_skips():
    scenes = [_scene("fast", 12.0), _scene("slow", 0.8), _scene("short", 12.0, steps=40)]
    rep = enumerate_candidates(scenes, horizon_steps=50, stride_steps=10)
    assert rep.skipped_short_scene == 1
    starts = list(range(20, 120 - 50, 10))
    assert rep.windows == 2 * len(starts)
    assert [c.start_step for c in rep.by_type["high_magnitude_speed"]] == starts
    assert {c.scene.scene_id for c in rep.by_type["low_magnitude_speed"]} == {"slow"}


def _two_types() -> dict[str, list[Candidate]]:
    """Windows 20-50 of type "a" and 30, 60 of type "b" of one scene (window 30 has both types)."""
    scene = _scene("s", 12.0)
    return {
        "a": [Candidate(scene, k, 0, "a") for k in (20, 30, 40, 50)],
        "b": [Candidate(scene, k, 0, "b") for k in (30, 60)],
    }


def test_curate_keeps_lowest_per_type_and_scores_each_window_once():
    cands = _two_types()
    true_score = {20: 0.9, 30: 0.1, 40: 0.5, 50: 0.3, 60: 0.7}
    calls = []

    def scorer(batch, horizon_s):
        calls.append([c.start_step for c in batch])
        return np.array([true_score[c.start_step] for c in batch])

    cur = curate_hard(cands, scorer, per_type_max=10, keep=2, horizon_s=5.0, rng=np.random.default_rng(0))
    entries, scores = cur.entries, cur.scores
    assert cur.rejected == {} and cur.admit_scores == {}  # no admission scorer
    assert sorted(calls[0]) == [20, 30, 40, 50, 60]  # window 30 scored once for two types
    # window 30 is the lowest of both types; "a" (first) keeps it, so "b" keeps its next one: one type per scenario
    assert [(e.type, e.start_step) for e in entries] == [("a", 30), ("a", 50), ("b", 60)]
    assert scores["s@40"] == 0.5
    # per_type_max caps how many are scored per type
    cur = curate_hard(cands, scorer, per_type_max=1, keep=5, horizon_s=5.0, rng=np.random.default_rng(1))
    entries, scores = cur.entries, cur.scores
    assert len(scores) <= 2 and sum(e.type == "a" for e in entries) == 1
    with pytest.raises(ValueError, match="scorer returned"):
        curate_hard(
            cands, lambda b, h: np.zeros(1), per_type_max=5, keep=1, horizon_s=5.0, rng=np.random.default_rng(0)
        )


def test_candidates_the_expert_fails_are_dropped_and_counted_before_the_planner_scores():
    cands = _two_types()
    planner = {20: 0.1, 30: 0.2, 40: 0.3, 50: 0.4, 60: 0.5}
    expert = {20: 0.0, 30: 1.0, 40: 0.49, 50: 0.5, 60: 0.9}  # the expert's log fails windows 20 and 40
    planned = []

    def planner_scorer(batch, horizon_s):
        planned.extend(c.start_step for c in batch)
        return np.array([planner[c.start_step] for c in batch])

    def expert_scorer(batch, horizon_s):
        return np.array([expert[c.start_step] for c in batch])

    cur = curate_hard(
        cands,
        planner_scorer,
        per_type_max=10,
        keep=2,
        horizon_s=5.0,
        rng=np.random.default_rng(0),
        admit=expert_scorer,
        admit_min=0.5,
    )
    assert sorted(planned) == [30, 50, 60]  # the planner never scores a dropped window
    assert [(e.type, e.start_step) for e in cur.entries] == [("a", 30), ("a", 50), ("b", 60)]
    assert cur.rejected == {"a": 2, "b": 0}
    assert cur.admit_scores == {f"s@{k}": v for k, v in expert.items()}
    with pytest.raises(ValueError, match="admit_min"):
        curate_hard(
            cands, planner_scorer, per_type_max=1, keep=1, horizon_s=5.0, rng=np.random.default_rng(0), admit_min=2.0
        )


def test_the_parallel_scorer_keeps_the_input_order():
    from planners.scenarios.hard_split import ParallelScorer

    scene = _scene("s", 12.0)
    cands = [Candidate(scene, k, 0, "a") for k in range(20, 90, 10)]
    serial = ParallelScorer(_start_step_score, workers=1, chunk=3)(cands, 5.0)
    parallel = ParallelScorer(_start_step_score, workers=2, chunk=2)(cands, 5.0)
    assert serial.tolist() == parallel.tolist() == [k / 100 for k in range(20, 90, 10)]
    with pytest.raises(ValueError, match="workers"):
        ParallelScorer(_start_step_score, workers=0)


def _start_step_score(batch, horizon_s):
    return np.array([c.start_step / 100 for c in batch])


def test_split_round_trip_and_errors(tmp_path):
    entries = [SplitEntry("USA_Lanker-1_1_T-1", 20, "stopping_with_lead"), SplitEntry("0123", 30, "changing_lane")]
    path = write_split(entries, tmp_path / "split.yaml", {"keep": 2})
    assert load_split(path) == entries
    bad = tmp_path / "bad.yaml"
    bad.write_text("scenarios:\n  - {scene_id: x, type: y}\n")
    with pytest.raises(ValueError, match=r"bad.yaml: scenarios\[0\]"):
        load_split(bad)


def test_a_random_split_keeps_random_candidates_per_type_and_scores_them():
    scene = _scene("s", 12.0)
    cands = {"a": [Candidate(scene, k, 0, "a") for k in range(20, 120, 10)]}
    score = {k: k / 1000.0 for k in range(20, 120, 10)}  # the lowest are the earliest windows

    def scorer(batch, horizon_s):
        return np.array([score[c.start_step] for c in batch])

    lowest = curate_hard(cands, scorer, per_type_max=10, keep=3, horizon_s=5.0, rng=np.random.default_rng(0)).entries
    assert [e.start_step for e in lowest] == [20, 30, 40]
    picks = set()
    for seed in range(8):
        cur = curate_hard(
            cands, scorer, per_type_max=10, keep=3, horizon_s=5.0, rng=np.random.default_rng(seed), pick="random"
        )
        random, scores = cur.entries, cur.scores
        assert len(random) == 3 and len(scores) == 10  # every candidate scored, for the split's record
        steps = [e.start_step for e in random]
        assert steps == sorted(steps, key=lambda k: score[k])  # kept in ascending score, as the hard split
        picks.add(tuple(steps))
    assert len(picks) > 1 and any(p != (20, 30, 40) for p in picks)
    with pytest.raises(ValueError, match="pick must be"):
        curate_hard(cands, scorer, per_type_max=1, keep=1, horizon_s=5.0, rng=np.random.default_rng(0), pick="best")


def test_curate_hard_command_records_both_planners_and_the_scenes(tmp_path, capsys):
    import yaml

    from surround_aug.cli import main
    from surround_aug.io.scene_cache import write_scenes

    folder = tmp_path / "scenes"
    write_scenes([_scene("fast", 12.0, steps=200), _scene("slow", 0.8, steps=200)], folder)
    out = tmp_path / "split.yaml"
    assert main(["curate-hard", str(folder), "--out", str(out), "--keep", "1", "--horizon", "15"]) == 0
    meta = yaml.safe_load(out.read_text())["meta"]
    assert meta["pick"] == "lowest" and meta["scenes"] == {"count": 2, "duration_s": [19.9]}
    assert meta["types"] == {"high_magnitude_speed": 1, "low_magnitude_speed": 1} and meta["scenarios"] == 2
    assert 0.0 <= meta["pdm_closed_cls_nr"] <= 100.0 and 0.0 <= meta["log_replay_cls_nr"] <= 100.0
    assert meta["min_log_replay"] == 0.0 and meta["rejected_by_log_replay"] == {}
    assert "log replay" in capsys.readouterr().out
    # The strictest expert bar: every window the log replay does not score 1.0 is dropped, and counted. Each scene
    # has 3 windows of its type (starts 20, 30, 40), so a type stays in the split iff not all 3 were dropped.
    strict = tmp_path / "strict.yaml"
    args = ["curate-hard", str(folder), "--out", str(strict), "--keep", "1", "--horizon", "15"]
    assert main([*args, "--min-log-replay", "1.0", "--workers", "2"]) == 0
    meta = yaml.safe_load(strict.read_text())["meta"]
    for scenario_type in ("high_magnitude_speed", "low_magnitude_speed"):
        dropped = meta["rejected_by_log_replay"].get(scenario_type, 0)
        assert meta["types"].get(scenario_type, 0) == min(1, 3 - dropped)
    assert meta["log_replay_cls_nr"] == 100.0 or meta["scenarios"] == 0
