"""``surround-aug fit | validate | test --config FILE``: LightningCLI over PlutoModule and DrivingDataModule.

Defaults: gradient clipping 5.0, TensorBoard + CSV logs and checkpoints (best 3 on ``val/loss`` and the last)
under ``runs/<experiment>/version_<n>/``, a progress bar, ``seed_everything 0``. The data window and the
reference-line length are linked into the model (``data.future_steps -> model.future_steps``,
``data.history_steps -> model.history_steps``, ``data.ref_line_length -> model.ref_length``), so the label bin
width and the decoder horizon always match the features, and ``trainer.max_epochs -> model.max_epochs``, so the
cosine schedule ends with the training.

``test`` is the closed loop (``planners.closed_loop``). The planner is the model's ``class_path``
(``--model NAME`` or ``model: {class_path: ...}``): ``PlutoModule``, the default (a plain ``model:`` section of
init arguments is PlutoModule's; ``--ckpt_path`` gives its weights), or a rule-based ``PDMClosedPlanner`` /
``LogReplayPlanner`` / ``ConstantVelocityPlanner`` (no checkpoint); ``--help`` lists them. ``--render K`` (test's
own option, declared in the parser: the K lowest-CLS-NR scenarios rendered, = ``model.render``). ``fit`` and
``validate`` refuse a rule-based planner and ``--render``.

``--threads N`` (every subcommand): torch's intra-op threads, default 1. On a small CPU the DataLoader workers
use the other cores, and more threads oversubscribe them (measured on 2 cores: an epoch ~10x slower with 2).
"""

from __future__ import annotations

import importlib
import sys
import warnings
from pathlib import Path

import torch
from lightning.pytorch.callbacks import LearningRateMonitor, ModelCheckpoint
from lightning.pytorch.cli import LightningArgumentParser, LightningCLI

import planners.closed_loop.planners  # noqa: F401  (the rule-based planner classes --model can name)
from planners.closed_loop.loop import PlannerModule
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


class LearningRateLog(LearningRateMonitor):
    """Lightning's learning-rate monitor, which a trainer without a logger (``--trainer.logger false``) skips
    instead of refusing to start."""

    def on_train_start(self, trainer, *args, **kwargs) -> None:
        if trainer.loggers:
            super().on_train_start(trainer, *args, **kwargs)

    def on_train_batch_start(self, trainer, *args, **kwargs) -> None:
        if trainer.loggers:
            super().on_train_batch_start(trainer, *args, **kwargs)

    def on_train_epoch_start(self, trainer, *args, **kwargs) -> None:
        if trainer.loggers:
            super().on_train_epoch_start(trainer, *args, **kwargs)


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
        LearningRateLog(logging_interval="epoch"),
    ]


class PlutoCLI(LightningCLI):
    """LightningCLI with the data -> model argument links."""

    def parse_arguments(self, parser: LightningArgumentParser, args) -> None:
        """Parse, and remember the closed-loop test settings given (the checkpoint's saved ones must not win). A
        linked model argument given by hand is refused (the link would override it without a word)."""
        if isinstance(args, list):
            for target, source in LINKED_MODEL_ARGUMENTS.items():
                if _sets_model_argument(args, target):
                    usage_error(
                        str(args[0]) if args else "fit",
                        f'"model.{target}" is linked: give it via "{source}" (the model takes it from there)',
                    )
        super().parse_arguments(parser, args)
        sub = self.config.get("subcommand")
        prefix = f"{sub}." if sub else ""
        self._test_time = {k: self.config.get(f"{prefix}model.init_args.{k}") for k in TEST_TIME_OPTIONS}

    def before_instantiate_classes(self) -> None:
        """Put back the test-time settings that ``--ckpt_path`` replaced with the checkpoint's hyperparameters, and
        apply the top-level options: ``threads`` (torch's), ``render`` (= ``model.render``)."""
        sub = self.config.get("subcommand")
        prefix = f"{sub}." if sub else ""
        for key, value in self._test_time.items():
            if self.config.get(f"{prefix}model.init_args.{key}", value) != value:
                self.config[f"{prefix}model.init_args.{key}"] = value
        torch.set_num_threads(max(1, int(self.config.get(f"{prefix}threads") or 1)))
        class_path = str(self.config.get(f"{prefix}model.class_path"))
        if sub != "test":
            if self.config.get(f"{prefix}render") is not None:
                usage_error(str(sub), "--render is an option of `surround-aug test` (the closed loop)")
            if not issubclass(_import_class(class_path), PlutoModule):
                usage_error(str(sub), f"the model {class_path} is a rule-based planner: it runs under `test` only")
        render = self.config.get(f"{prefix}render")
        if render is not None:
            self.config[f"{prefix}model.init_args.render"] = render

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
        parser.set_defaults({"model": {"class_path": "planners.pluto.module.PlutoModule"}})
        parser.add_argument("--render", type=int, default=None, help="test: render the K lowest-CLS-NR scenarios")
        # read by lightning_main before the data module is built; declared here so that --help lists it
        parser.add_argument("--threads", type=int, default=1, help="torch intra-op threads (default 1)")
        # PlutoModule's: a rule-based planner has none of these arguments, and the links skip it
        for target, source in LINKED_MODEL_ARGUMENTS.items():  # max_epochs: the cosine schedule's length
            parser.link_arguments(source, f"model.init_args.{target}")


#: PlutoModule arguments that come from elsewhere in the config: model argument -> its source.
LINKED_MODEL_ARGUMENTS = {
    "max_epochs": "trainer.max_epochs",
    "future_steps": "data.future_steps",
    "history_steps": "data.history_steps",
    "ref_length": "data.ref_line_length",
}


def _sets_model_argument(argv: list[str], name: str) -> bool:
    """Whether ``argv`` sets ``model.<name>`` (``--model.<name>``, ``--model.init_args.<name>``, or the ``model``
    section of a ``--config`` / ``-c`` file, directly or under ``init_args``)."""
    import yaml

    flags = (f"--model.{name}", f"--model.init_args.{name}")
    for i, arg in enumerate(argv):
        if arg in flags or arg.startswith(tuple(f + "=" for f in flags)):
            return True
        path = argv[i + 1] if arg in ("--config", "-c") and i + 1 < len(argv) else None
        if arg.startswith(("--config=", "-c=")):
            path = arg.split("=", 1)[1]
        if path is not None and Path(path).is_file():
            doc = yaml.safe_load(Path(path).read_text())
            model = doc.get("model") if isinstance(doc, dict) else None
            if isinstance(model, dict) and (name in model or name in (model.get("init_args") or {})):
                return True
    return False


def _import_class(class_path: str) -> type:
    module, _, name = class_path.rpartition(".")
    return getattr(importlib.import_module(module), name)


def lightning_main(argv: list[str]) -> int:
    """LightningCLI fit / validate / test of the planner (--config FILE, --print_config; argv[0] names which).

    Returns the exit status."""
    _, threads = _pop_option(argv, "--threads")  # read now (the data module is built with it); the parser has it too
    torch.set_num_threads(max(1, int(threads)) if threads else 1)
    # The arguments come as `args`. sys.argv stays whole: Lightning's DDP launcher starts the other ranks with it
    # (an emptied argv started ranks with no command, and rank 0 waited forever); LightningCLI's warning that both
    # are set is expected here, so it is silenced.
    try:
        with warnings.catch_warnings():
            warnings.filterwarnings("ignore", message="LightningCLI's args parameter is intended")
            PlutoCLI(
                PlannerModule,
                DrivingDataModule,
                args=argv,
                trainer_defaults={**TRAINER_DEFAULTS, "callbacks": default_callbacks()},
                seed_everything_default=0,
                subclass_mode_model=True,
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
