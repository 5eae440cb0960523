"""`--threads` sets torch's intra-op threads before LightningCLI parses the rest (it stays on the command line: the
parser declares it); the planner is the model's class_path; fit refuses the test's options."""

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


def test_the_planner_is_the_models_class_path(tmp_path, capsys):
    """A plain ``model:`` section is PlutoModule's; ``--model NAME`` or a config's ``class_path`` picks a rule-based
    planner, and ``--help`` lists them."""
    config = tmp_path / "c.yaml"
    config.write_text("model: {preset: cpu}\ndata: {num_scenes: 4}\n")
    with pytest.raises(SystemExit):
        cli.lightning_main(["test", "--config", str(config), "--print_config"])
    printed = capsys.readouterr().out
    assert "class_path: planners.pluto.module.PlutoModule" in printed and "preset: cpu" in printed
    with pytest.raises(SystemExit):
        cli.lightning_main(["test", "-c", str(config), "--model", "PDMClosedPlanner", "--print_config"])
    assert "class_path: planners.closed_loop.planners.PDMClosedPlanner" in capsys.readouterr().out
    with pytest.raises(SystemExit):
        cli.lightning_main(["test", "--help"])
    helped = capsys.readouterr().out
    for name in ("PlutoModule", "PDMClosedPlanner", "LogReplayPlanner", "ConstantVelocityPlanner"):
        assert name in helped


def test_fit_refuses_a_rule_based_planner(tmp_path, capsys):
    config = tmp_path / "c.yaml"
    config.write_text("data: {num_scenes: 4}\ntrainer: {max_epochs: 1}\n")
    with pytest.raises(SystemExit) as done:
        cli.lightning_main(["fit", "--config", str(config), "--model", "LogReplayPlanner"])
    assert done.value.code == 2
    assert "is a rule-based planner: it runs under `test` only" in capsys.readouterr().err


def test_the_test_options_are_refused_by_fit(tmp_path, capsys):
    config = tmp_path / "c.yaml"
    config.write_text("model: {preset: cpu}\ndata: {num_scenes: 4}\ntrainer: {max_epochs: 1}\n")
    with pytest.raises(SystemExit) as done:
        cli.lightning_main(["fit", "--config", str(config), "--render", "2"])
    assert done.value.code == 2
    assert "--render is an option of `surround-aug test`" in capsys.readouterr().err
