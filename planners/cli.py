"""``surround-aug fit | validate | test --config FILE``: LightningCLI over PlutoModule and DrivingDataModule.

Defaults: gradient clipping 5.0, TensorBoard + CSV logs and checkpoints (best 3 on ``val/loss`` and the last)
under ``runs/<experiment>/version_<n>/``, a progress bar, ``seed_everything 0``. The data window and the
reference-line length are linked into the model (``data.future_steps -> model.future_steps``,
``data.history_steps -> model.history_steps``, ``data.ref_line_length -> model.ref_length``), so the label bin
width and the decoder horizon always match the features, and ``trainer.max_epochs -> model.max_epochs``, so the
cosine schedule ends with the training.

``test`` is the closed loop (``planners.closed_loop``). Its own options, declared in the parser (``--help`` lists
them, the saved config holds them, ``-c`` and ``--config`` both work): ``--render K`` (the K lowest-CLS-NR
scenarios rendered, = ``model.render``) and ``--planner pdm_closed|log_replay|constant_velocity|learned``, read
before LightningCLI builds the model class; a config whose ``model`` section names a ``planner`` runs that
reference planner (``ReferencePlannerModule``, no checkpoint), ``learned`` (the default) runs ``PlutoModule``.
``fit`` and ``validate`` refuse both.

``--threads N`` (every subcommand): torch's intra-op threads, default 1. On a small CPU the DataLoader workers
use the other cores, and more threads oversubscribe them (measured on 2 cores: an epoch ~10x slower with 2).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import torch
from lightning.pytorch.callbacks import LearningRateMonitor, ModelCheckpoint
from lightning.pytorch.cli import LightningArgumentParser, LightningCLI

from planners.closed_loop.planners import REFERENCE_PLANNERS, ReferencePlannerModule
from planners.datamodule import DrivingDataModule
from planners.pluto.module import PlutoModule
from planners.resume import RandomStateCheckpoint
from surround_aug.commands.usage import usage_error
from surround_aug.errors import SurroundAugError

TRAINER_DEFAULTS = {
    "gradient_clip_val": 5.0,
    "default_root_dir": "runs",
    "logger": [
        {"class_path": f"lightning.pytorch.loggers.{name}", "init_args": {"save_dir": save_dir, "name": "pluto"}}
        for name, save_dir in (("TensorBoardLogger", "runs"), ("CSVLogger", "runs/csv"))
    ],
}


#: PlutoModule arguments that are closed-loop test settings: the config / command line wins over a checkpoint's.
TEST_TIME_OPTIONS = (
    "closed_loop_horizon_s",
    "replan_interval_steps",
    "render",
    "render_format",
    "closed_loop_out",
    "post_processing",
)


def default_callbacks() -> list:
    """Checkpoints (best 3 on ``val/loss`` and the last), torch's random state in each checkpoint (so
    ``fit --ckpt_path`` resumes exactly, ``planners.resume``) and the learning-rate monitor, added to every run."""
    return [
        RandomStateCheckpoint(),
        ModelCheckpoint(
            monitor="val/loss",
            mode="min",
            save_top_k=3,
            save_last=True,
            filename="epoch{epoch:02d}-step{step}",
            auto_insert_metric_name=False,
        ),
        LearningRateMonitor(logging_interval="epoch"),
    ]


class PlutoCLI(LightningCLI):
    """LightningCLI with the data -> model argument links."""

    def parse_arguments(self, parser: LightningArgumentParser, args) -> None:
        """Parse, and remember the closed-loop test settings given (the checkpoint's saved ones must not win)."""
        super().parse_arguments(parser, args)
        sub = self.config.get("subcommand")
        self._test_time = {k: self.config.get(f"{sub}.model.{k}") for k in TEST_TIME_OPTIONS} if sub else {}

    def before_instantiate_classes(self) -> None:
        """Put back the test-time settings that ``--ckpt_path`` replaced with the checkpoint's hyperparameters, and
        apply the top-level options: ``threads`` (torch's), ``render`` (= ``model.render``)."""
        sub = self.config.get("subcommand")
        prefix = f"{sub}." if sub else ""
        for key, value in self._test_time.items():
            if self.config.get(f"{prefix}model.{key}", value) != value:
                self.config[f"{prefix}model.{key}"] = value
        torch.set_num_threads(max(1, int(self.config.get(f"{prefix}threads") or 1)))
        if sub != "test":
            for name, default in (("planner", "learned"), ("render", None)):
                if self.config.get(f"{prefix}{name}", default) != default:
                    usage_error(str(sub), f"--{name} is an option of `surround-aug test` (the closed loop)")
        render = self.config.get(f"{prefix}render")
        if render is not None:
            self.config[f"{prefix}model.render"] = render

    def instantiate_classes(self) -> None:
        """Build the model, data and trainer; a setting the DataModule or the model refuses (``source 'commonroad'
        needs paths``, a path that is not there, a negative weight) is a one-line usage error, exit 2."""
        try:
            super().instantiate_classes()
        except (ValueError, FileNotFoundError) as err:
            if isinstance(err, SurroundAugError):  # a bad file: it names itself; exit 1 as the other commands
                print(f"surround-aug {self.config.get('subcommand')}: error: {err}", file=sys.stderr)
                raise SystemExit(1) from err
            usage_error(str(self.config.get("subcommand")), str(err))

    def add_arguments_to_parser(self, parser: LightningArgumentParser) -> None:
        # Read before LightningCLI parses (they choose the model class, or torch's threads); declared here so that
        # --help lists them. closed_loop_arguments() and lightning_main() take them off the command line.
        parser.add_argument(
            "--planner",
            choices=["learned", *REFERENCE_PLANNERS],
            default="learned",
            help="test: the planner that drives (learned: PlutoModule from --ckpt_path; the rest need no checkpoint)",
        )
        parser.add_argument("--render", type=int, default=None, help="test: render the K lowest-CLS-NR scenarios")
        parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads (default 1)")
        if not issubclass(self._model_class, PlutoModule):
            return
        parser.link_arguments("trainer.max_epochs", "model.max_epochs")  # the cosine schedule's length
        parser.link_arguments("data.future_steps", "model.future_steps")
        parser.link_arguments("data.history_steps", "model.history_steps")
        parser.link_arguments("data.ref_line_length", "model.ref_length")


def lightning_main(argv: list[str]) -> int:
    """LightningCLI fit / validate / test of the planner (--config FILE, --print_config; argv[0] names which).

    Returns the exit status."""
    argv, planner = closed_loop_arguments(argv)
    _, threads = _pop_option(argv, "--threads")  # read now (the data module is built with it); the parser has it too
    torch.set_num_threads(max(1, int(threads)) if threads else 1)
    # The arguments come as `args`. sys.argv stays whole: Lightning's DDP launcher starts the other ranks with it
    # (an emptied argv started ranks with no command, and rank 0 waited forever); LightningCLI's warning that both
    # are set is expected here, so it is silenced.
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="LightningCLI's args parameter is intended")
            PlutoCLI(
                PlutoModule if planner == "learned" else ReferencePlannerModule,
                DrivingDataModule,
                args=argv,
                trainer_defaults={**TRAINER_DEFAULTS, "callbacks": default_callbacks()},
                seed_everything_default=0,
                save_config_kwargs={"overwrite": True},
                parser_kwargs={"prog": "surround-aug"},
            )
    except SurroundAugError as err:  # a bad data file met while setting up (it names the file and the field)
        print(f"surround-aug {argv[0] if argv else 'fit'}: error: {err}", file=sys.stderr)
        return 1
    return 0


def _pop_option(argv: list[str], name: str) -> tuple[list[str], str | None]:
    """``argv`` without ``name VALUE`` / ``name=VALUE`` (the last one wins), and that value."""
    out, value, i = [], None, 0
    while i < len(argv):
        arg = argv[i]
        if arg == name:
            if i + 1 >= len(argv):
                raise SystemExit(f"surround-aug: {name} needs a value")
            value, i = argv[i + 1], i + 2
            continue
        if arg.startswith(name + "="):
            value = arg.split("=", 1)[1]
        else:
            out.append(arg)
        i += 1
    return out, value


def _config_planner(argv: list[str]) -> str | None:
    """``model.planner`` of the last ``--config`` / ``-c`` file that sets it, or a ``--model.planner`` argument."""
    import yaml

    planner = None
    for i, arg in enumerate(argv):
        path = (
            argv[i + 1]
            if arg in ("--config", "-c") and i + 1 < len(argv)
            else (arg.split("=", 1)[1] if arg.startswith(("--config=", "-c=")) else None)
        )
        if path is not None:
            doc = yaml.safe_load(Path(path).read_text()) or {}
            model = doc.get("model") if isinstance(doc, dict) else None
            if isinstance(model, dict) and model.get("planner"):
                planner = str(model["planner"])
            elif isinstance(doc, dict) and doc.get("planner") not in (None, "learned"):
                planner = str(doc["planner"])
        elif arg == "--model.planner" and i + 1 < len(argv):
            planner = argv[i + 1]
        elif arg.startswith("--model.planner="):
            planner = arg.split("=", 1)[1]
    return planner


def closed_loop_arguments(argv: list[str]) -> tuple[list[str], str]:
    """Which module ``test`` runs: ``--planner NAME`` (or a config's ``planner`` / ``model.planner``) is read
    here, before LightningCLI builds the model class, and left on the command line (the parser declares it, so
    ``--help`` lists it and the saved config holds it); a reference planner also gets ``--model.planner NAME``.
    Returns the LightningCLI argv and ``learned`` or a reference planner's name."""
    if not argv or argv[0] != "test":
        return argv, "learned"
    _, planner = _pop_option(argv, "--planner")
    planner = planner or _config_planner(argv) or "learned"
    choices = ["learned", *REFERENCE_PLANNERS]
    if planner not in choices:
        raise SystemExit(f"surround-aug test: --planner must be one of {choices}, got {planner!r}")
    if planner != "learned":
        argv = [*argv, "--model.planner", planner]
    elif _config_planner(argv):
        raise SystemExit("surround-aug test: --planner learned, but the config's model section names a planner")
    return argv, planner
