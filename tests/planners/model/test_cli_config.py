"""LightningCLI as the one config language: no warning about ``args`` next to ``sys.argv``, and the schedule's length
linked to ``trainer.max_epochs``."""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import pytest

from planners.cli import lightning_main

CONFIG = Path(__file__).resolve().parents[3] / "examples" / "configs" / "baseline.yaml"


def test_the_console_script_gives_lightningcli_its_arguments_once(monkeypatch, capsys) -> None:
    argv = ["fit", "--config", str(CONFIG), "--print_config"]
    monkeypatch.setattr(sys, "argv", ["surround-aug", *argv])  # as the console script sees them
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        with pytest.raises(SystemExit) as done:
            lightning_main(argv)
    assert done.value.code in (0, None)
    assert not [w for w in caught if "args" in str(w.message) and "sys.argv" in str(w.message)]
    assert sys.argv == ["surround-aug", *argv]  # left whole: the DDP launcher starts the other ranks from it
    assert "max_epochs: 15" in capsys.readouterr().out


def test_the_schedule_length_is_trainer_max_epochs(capsys) -> None:
    with pytest.raises(SystemExit) as done:
        lightning_main(["fit", "--config", str(CONFIG), "--model.max_epochs", "3", "--print_config"])
    assert done.value.code == 2
    assert '"model.max_epochs" is linked: give it via "trainer.max_epochs"' in capsys.readouterr().err
