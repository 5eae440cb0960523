"""``surround-aug inspect`` rows and totals on hand-built files."""

from __future__ import annotations

import json

from cr_xml import scenario
from test_scene_cache import rich_scene

from surround_aug.cli import main
from surround_aug.datatypes import SampleWindow
from surround_aug.io.scene_cache import write_scene
from surround_aug.windows import sample_steps


def test_inspect_json(tmp_path, capsys):
    (tmp_path / "a.xml").write_text(scenario())  # 8 steps, car fully observed
    write_scene(rich_scene("r"), tmp_path / "r.scene.npz")  # 12 steps
    (tmp_path / "junk.txt").write_text("x")
    assert (
        main(["inspect", str(tmp_path), "--json", "--history-steps", "3", "--future-steps", "4", "--stride", "1"]) == 0
    )
    lines = [json.loads(x) for x in capsys.readouterr().out.splitlines()]
    rows, total = lines[:-1], lines[-1]
    assert [r["scene_id"] for r in rows] == ["TEST_1_T-1", "r"]
    a = rows[0]
    assert (a["vehicles"], a["pedestrians"], a["bicycles"], a["steps"], a["lanes"], a["lights"]) == (1, 1, 1, 8, 5, 2)
    # window 3+4 = 7 steps in 8: current steps 2 and 3; the car (nearest the origin, fully observed) is the expert
    assert a["samples"] == 2
    r = rows[1]
    assert r["samples"] == len(sample_steps(rich_scene("r"), SampleWindow(3, 4))) == 6  # 12 - 7 + 1
    assert total["kind"] == "total" and total["scenes"] == 2 and total["samples"] == 8
    assert total["unknown_files"] == 1 and total["too_short"] == 0 and total["failed"] == 0
    assert total["vehicles"] == 3 and total["lights"] == 3 and total["crosswalks"] == 1


def test_inspect_table_counts_short_scenes(tmp_path, capsys):
    (tmp_path / "a.xml").write_text(scenario())
    assert main(["inspect", str(tmp_path / "a.xml")]) == 0  # default 21+80 window
    out = capsys.readouterr().out
    assert out.splitlines()[1].startswith("TEST_1_T-1")
    assert "0 samples from 1 scenes; 1 scene(s) too short (< 101 steps)" in out


def test_inspect_reports_failures(tmp_path, capsys):
    (tmp_path / "bad.scene.npz").write_bytes(b"nope")
    assert main(["inspect", str(tmp_path), "--json"]) == 1
    captured = capsys.readouterr()
    assert json.loads(captured.out.splitlines()[-1])["failed"] == 1
    assert "bad.scene.npz" in captured.err


def test_one_name_and_one_default_per_setting_across_the_commands_and_the_datamodule():
    import argparse
    import inspect as pyinspect

    from planners.datamodule import DrivingDataModule
    from surround_aug.commands import inspect as inspect_command
    from surround_aug.commands import select as select_command

    def defaults(module) -> dict:
        parser = argparse.ArgumentParser()
        module.add_arguments(parser)
        return vars(parser.parse_args(["x"]))

    data = {k: p.default for k, p in pyinspect.signature(DrivingDataModule).parameters.items()}
    shown, chosen = defaults(inspect_command), defaults(select_command)
    for name in ("history_steps", "future_steps", "stride"):  # the same option name and default everywhere
        assert shown[name] == chosen[name] == data[name], name
    for name in ("selection_radius", "selection_weight", "tau", "n_s", "d_min", "k_comf", "k_ttc", "comfort_mode"):
        assert chosen[name] == data[name], name
