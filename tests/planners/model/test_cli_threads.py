"""`--threads` sets torch's intra-op threads before LightningCLI parses the rest; `--planner` picks the test's module
before LightningCLI builds it. Both stay on the command line: the parser declares them (so `--help` lists them)."""

import pytest
import torch

from planners import cli


def test_threads_option_is_applied_before_the_cli_and_kept_for_its_parser(monkeypatch):
    seen = {}

    class FakeCLI:
        def __init__(self, *args, args_list=None, **kwargs):
            seen["argv"] = kwargs["args"]
            seen["threads"] = torch.get_num_threads()

    monkeypatch.setattr(cli, "PlutoCLI", FakeCLI)
    before = torch.get_num_threads()
    try:
        cli.lightning_main(["fit", "--threads", "2", "--config", "x.yaml"])
        assert seen == {"argv": ["fit", "--threads", "2", "--config", "x.yaml"], "threads": 2}
        cli.lightning_main(["validate", "--config", "x.yaml"])
        assert seen["threads"] == 1
    finally:
        torch.set_num_threads(before)


def test_the_planner_is_read_before_the_cli_from_the_command_line_or_the_config(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text("model: {preset: cpu}\n")
    argv, planner = cli.closed_loop_arguments(["test", "--config", str(config), "--render", "3"])
    assert argv == ["test", "--config", str(config), "--render", "3"] and planner == "learned"
    argv, planner = cli.closed_loop_arguments(["test", "-c", str(config), "--planner", "pdm_closed"])
    assert argv == ["test", "-c", str(config), "--planner", "pdm_closed", "--model.planner", "pdm_closed"]
    assert planner == "pdm_closed"
    reference = tmp_path / "r.yaml"
    reference.write_text("model: {planner: log_replay}\n")
    assert cli.closed_loop_arguments(["test", "-c", str(reference)])[1] == "log_replay"
    argv, planner = cli.closed_loop_arguments(["fit", "--render", "3"])
    assert argv == ["fit", "--render", "3"] and planner == "learned"  # fit's parser refuses it (next test)
    with pytest.raises(SystemExit, match="--planner must be one of"):
        cli.closed_loop_arguments(["test", "--planner", "nope"])


def test_the_test_options_are_refused_by_fit(tmp_path, capsys):
    config = tmp_path / "c.yaml"
    config.write_text("model: {preset: cpu}\ndata: {num_scenes: 4}\ntrainer: {max_epochs: 1}\n")
    with pytest.raises(SystemExit) as done:
        cli.lightning_main(["fit", "--config", str(config), "--render", "2"])
    assert done.value.code == 2
    assert "--render is an option of `surround-aug test`" in capsys.readouterr().err
