"""`--threads` sets torch's intra-op threads before LightningCLI parses the rest."""

import pytest
import torch

from planners import cli


def test_threads_option_is_applied_and_removed(monkeypatch):
    seen = {}

    class FakeCLI:
        def __init__(self, *args, args_list=None, **kwargs):
            seen["argv"] = kwargs["args"]
            seen["threads"] = torch.get_num_threads()

    monkeypatch.setattr(cli, "PlutoCLI", FakeCLI)
    before = torch.get_num_threads()
    try:
        cli.lightning_main(["fit", "--threads", "2", "--config", "x.yaml"])
        assert seen == {"argv": ["fit", "--config", "x.yaml"], "threads": 2}
        cli.lightning_main(["validate", "--config", "x.yaml"])
        assert seen["threads"] == 1
    finally:
        torch.set_num_threads(before)


def test_render_and_planner_extras_only_for_test(tmp_path):
    config = tmp_path / "c.yaml"
    config.write_text("model: {preset: cpu}\n")
    argv, planner = cli.closed_loop_arguments(["test", "--config", str(config), "--render", "3"])
    assert argv == ["test", "--config", str(config), "--model.render", "3"] and planner == "learned"
    argv, planner = cli.closed_loop_arguments(["fit", "--render", "3"])
    assert argv == ["fit", "--render", "3"] and planner == "learned"  # only `test` takes the extras
    with pytest.raises(SystemExit, match="--planner must be one of"):
        cli.closed_loop_arguments(["test", "--planner", "nope"])
