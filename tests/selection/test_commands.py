"""``surround-aug select`` and ``stats`` end to end on hand-built scenes written to the scene cache."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest
from selection_scenes import build_hand_scene

from surround_aug.cli import main
from surround_aug.io.scene_cache import write_scenes

WINDOW_ARGS = ["--history-steps", "21", "--future-steps", "10", "--stride", "1"]


@pytest.fixture(scope="module")
def scene_dir(tmp_path_factory):
    folder = tmp_path_factory.mktemp("scenes")
    write_scenes([build_hand_scene("a"), build_hand_scene("b")], folder)
    return folder


def test_select_json_pool_and_draw(scene_dir, capsys):
    assert main(["select", str(scene_dir), *WINDOW_ARGS, "--json", "--filters", "disp,ttc", "--tau", "0.5"]) == 0
    records = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    assert [r["scene_id"] for r in records] == ["a", "b"]  # one valid current step per scene (31 steps)
    rec = records[0]
    assert rec["current_step"] == 20 and rec["expert"]["track_id"] == "0"
    pool = {v["track_id"]: v for v in rec["pool"]}
    assert sorted(pool) == ["1", "7", "8"]
    assert pool["7"]["v_ttc"] == 21 and not pool["7"]["passes"]  # tailgater, ttc 0.3 s
    assert pool["8"]["d"] == pytest.approx(0.0) and not pool["8"]["passes"]  # stopped
    assert pool["7"]["failed_filters"] == ["ttc"] and pool["8"]["failed_filters"] == ["disp"]
    assert pool["1"]["failed_filters"] == []
    assert pool["1"]["p"] == pytest.approx(1.0) and pool["1"]["h"] == pytest.approx(0.3)
    assert rec["selected"] == ["1"]


def test_select_text_and_limit(scene_dir, capsys):
    assert main(["select", str(scene_dir), *WINDOW_ARGS, "--limit", "1", "--n-s", "3", "--tau", "inf"]) == 0
    out = capsys.readouterr().out
    assert "scene a step 20: expert 0" in out and "scene b" not in out
    assert out.count(" *") == 3  # all three unfiltered candidates drawn
    assert "1 sample(s) from 1 scene(s)" in out


def test_select_text_names_the_filters_that_failed(scene_dir, capsys):
    assert main(["select", str(scene_dir), *WINDOW_ARGS, "--limit", "1", "--filters", "disp,ttc"]) == 0
    lines = capsys.readouterr().out.splitlines()
    rows = {line.split()[0]: line for line in lines[2:] if line.startswith("  ")}  # the pool's rows
    assert rows["7"].endswith("no (ttc)") and rows["8"].endswith("no (disp)") and " yes" in rows["1"]


def test_select_draw_is_seeded(scene_dir, capsys):
    def draw(seed: str) -> list[list[str]]:
        main(["select", str(scene_dir), *WINDOW_ARGS, "--json", "--tau", "inf", "--seed", seed])
        return [json.loads(line)["selected"] for line in capsys.readouterr().out.splitlines()]

    assert draw("3") == draw("3")
    assert {tuple(s) for seed in range(12) for s in draw(str(seed))} == {("1",), ("7",), ("8",)}


def test_stats_writes_figures_and_numbers(scene_dir, tmp_path, capsys):
    out = tmp_path / "out"
    assert main(["stats", str(scene_dir), *WINDOW_ARGS, "--out", str(out), "--prefix", "t", "--n-s", "2"]) == 0
    for name in ("t_heading_hist.png", "t_violations.png", "t_heading_hist.csv", "t_violations.csv"):
        assert (out / name).stat().st_size > 0
    numbers = json.loads((out / "t_stats.json").read_text())
    assert numbers["samples"] == 2 and numbers["scenes"] == 2
    assert numbers["h"]["observed"]["n"] == 12  # 6 observed non-expert vehicles per sample
    assert numbers["h"]["sampled"]["n"] == 4
    assert numbers["ttc"]["others"]["mean_violations"] == pytest.approx(21 / 3)  # only the tailgater, 21 steps
    assert numbers["ttc"]["expert"]["mean_violations"] == 0.0
    with (out / "t_heading_hist.csv").open() as fh:
        rows = list(csv.DictReader(fh))
    assert sum(int(r["observed"]) for r in rows) == 12 and sum(int(r["sampled"]) for r in rows) == 4
    obs_frac = np.array([float(r["observed_fraction"]) for r in rows])
    assert obs_frac.sum() == pytest.approx(1.0)
    with (out / "t_violations.csv").open() as fh:
        viol = [r for r in csv.DictReader(fh) if r["metric"] == "ttc" and r["violating_steps"] == "21"]
    assert viol[0]["others"] == "2" and viol[0]["experts"] == "0"


def test_stats_reports_the_configured_weight(scene_dir, tmp_path):
    def numbers(*extra: str) -> dict:
        out = tmp_path / "_".join(extra)
        assert main(["stats", str(scene_dir), *WINDOW_ARGS, "--out", str(out), *extra]) == 0
        return json.loads((out / "selection_stats.json").read_text())

    heading = numbers("--tau", "inf")
    weight = heading["selection_weight"]
    # The default weight is h itself; uniform over the 3-vehicle pools -> the top probability is 1/3.
    assert weight["name"] == "heading_deviation" and weight["pool"] == heading["h"]["pool"]
    assert weight["top_probability"]["mean"] == pytest.approx(1 / 3)
    jerk = numbers("--tau", "inf", "--selection-weight", "jerk")["selection_weight"]
    assert jerk["name"] == "jerk" and jerk["pool"]["n"] == weight["pool"]["n"]
    assert jerk["pool"]["mean"] != pytest.approx(weight["pool"]["mean"])
    # Only vehicle 1 passes disp + ttc: it takes all the probability whatever the weight.
    assert numbers("--filters", "disp,ttc", "--selection-weight", "interaction")["selection_weight"]["top_probability"][
        "mean"
    ] == pytest.approx(1.0)


@pytest.mark.parametrize("command", ["select", "stats"])
@pytest.mark.parametrize(
    "bad, words",
    [
        (["--selection-radius", "-5"], "--selection-radius must be > 0 m, got -5"),
        (["--history-steps", "0"], "--history-steps must be >= 1 step"),
        (["--stride", "0"], "--stride must be >= 1 step, got 0"),
        (["--d-min", "-1"], "--d-min must be >= 0 m, got -1"),
        (["--n-s", "-3"], "--n-s must be >= 1 vehicle, got -3"),
        (["--tau", "0"], "--tau must be > 0 or inf, got 0"),
        (["--filters", "disp,speed"], "--filters: unknown filter(s) ['speed']; choose from ['comf', 'disp', 'ttc']"),
    ],
)
def test_user_errors_are_one_line_exit_2_before_any_data_is_read(tmp_path, capsys, command, bad, words):
    """The folder does not even exist: the settings are refused first."""
    extra = ["--out", str(tmp_path / "o")] if command == "stats" else []
    with pytest.raises(SystemExit) as exit_info:
        main([command, str(tmp_path / "nowhere"), *extra, *bad])
    assert exit_info.value.code == 2
    err = capsys.readouterr().err.strip()
    assert err == f"surround-aug {command}: error: {words}" or err.startswith(f"surround-aug {command}: error: {words}")
    assert "\n" not in err and "Traceback" not in err


def test_filter_names_are_case_insensitive_and_tau_zero_is_refused_in_the_api_too(scene_dir, capsys):
    from surround_aug.policies import PerScene
    from surround_aug.selection import FilterConfig

    assert FilterConfig.parse("Disp, TTC").enabled == {"disp", "ttc"}
    assert main(["select", str(scene_dir), *WINDOW_ARGS, "--limit", "1", "--filters", "DISP"]) == 0
    with pytest.raises(ValueError, match="tau must be > 0"):
        PerScene(1, 0.0)


def test_a_window_longer_than_every_scene_says_how_long_they_are(scene_dir, capsys):
    assert main(["select", str(scene_dir), "--history-steps", "21", "--future-steps", "400"]) == 0
    err = capsys.readouterr().err
    assert "no sample: 2 of 2 scene(s) are shorter than the window's 421 steps (21 + 400); the longest has" in err


def test_select_over_a_folder_with_a_truncated_file_prints_every_good_sample_and_exits_1(scene_dir, tmp_path, capsys):
    """The issue's check: every sample of the good scenes is printed (the same as without the bad file), the
    truncated file is named at the end, and the exit code is 1."""
    import shutil

    assert main(["select", str(scene_dir), *WINDOW_ARGS, "--json"]) == 0
    clean = capsys.readouterr().out
    folder = tmp_path / "mixed"
    shutil.copytree(scene_dir, folder)
    good = sorted(folder.glob("*.scene.npz"))[0]
    (folder / "cut.scene.npz").write_bytes(good.read_bytes()[:300])
    assert main(["select", str(folder), *WINDOW_ARGS, "--json"]) == 1
    out, err = capsys.readouterr()
    assert out == clean and len(out.splitlines()) == 2  # one sample of each of the two good scenes
    assert f"failed: {folder / 'cut.scene.npz'}: " in err
