"""The ``surround-aug`` console script: one subcommand per module, imported lazily.

Each subcommand lives in ``surround_aug/commands/<name>.py`` (or, for the planner
and simulator, in ``planners``) and exposes ``add_arguments(parser)`` and
``run(args) -> int``. ``fit``, ``validate`` and ``test`` hand over to LightningCLI.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: name -> (module, one-line help)
COMMANDS: dict[str, tuple[str, str]] = {
    "inspect": ("surround_aug.commands.inspect", "load scenes and print one row per scene"),
    "generate": ("surround_aug.commands.generate", "generate procedural scenes and cache them to disk"),
    "select": ("surround_aug.commands.select", "print each sample's eligible pool, weights and selection"),
    "stats": ("surround_aug.commands.stats", "write the paper's selection figures (Fig. 3, Fig. 6) and their numbers"),
    "curate-hard": ("planners.commands.curate_hard", "build a hard split with the rule-based planner"),
    "experiment": ("planners.commands.experiment", "run a resumable grid of fit + closed-loop test cells"),
    "report": ("planners.commands.report", "build tables and figures from an experiment folder"),
}
#: Subcommands handed to LightningCLI (planners.cli).
LIGHTNING_COMMANDS = ("fit", "validate", "test")


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in LIGHTNING_COMMANDS:
        from planners.cli import lightning_main

        return lightning_main(argv)
    parser = argparse.ArgumentParser(prog="surround-aug", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_, help_text) in COMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    for name in LIGHTNING_COMMANDS:
        sub.add_parser(name, help=f"LightningCLI {name} (--config FILE, --print_config)", add_help=False)
    if argv and argv[0] == "--version":
        from importlib.metadata import PackageNotFoundError, version

        try:
            print(f"surround-aug {version('surround-aug')}")
        except PackageNotFoundError:  # a checkout on sys.path without an install
            from surround_aug import __version__

            print(f"surround-aug {__version__}")
        return 0
    if not argv or argv[0] in ("-h", "--help") or argv[0] not in COMMANDS:
        parser.print_help()
        return 0 if not argv or argv[0] in ("-h", "--help") else 2
    name = argv[0]
    module = importlib.import_module(COMMANDS[name][0])
    cmd_parser = argparse.ArgumentParser(prog=f"surround-aug {name}", description=COMMANDS[name][1])
    module.add_arguments(cmd_parser)
    args = cmd_parser.parse_args(argv[1:])
    from surround_aug.errors import SurroundAugError

    try:
        return int(module.run(args) or 0)
    except SurroundAugError as err:  # a bad file under --on-error fail: it names the file and the field
        print(f"surround-aug {name}: error: {err}", file=sys.stderr)
        return 1
    except FileNotFoundError as err:  # a path that is not there
        print(f"surround-aug {name}: error: {err}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    raise SystemExit(main())
