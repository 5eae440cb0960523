"""The ``surround-aug`` console script: one subcommand per module, imported lazily.

The plugin's own subcommands live in ``surround_aug/commands/<name>.py`` and expose ``add_arguments(parser)`` and
``run(args) -> int``. Other installed packages add theirs through the entry-point group
:data:`ENTRY_POINT_GROUP` (``planners`` registers ``fit``, ``validate``, ``test``, ``curate-hard``, ``experiment``
and ``report`` in ``pyproject.toml``), so nothing here imports them: an entry point names either such a module, or
a function ``main(argv) -> int`` that parses its own arguments (``argv[0]`` is the subcommand; LightningCLI's).
"""

from __future__ import annotations

import argparse
import ast
import importlib
import importlib.util
import sys
from importlib.metadata import EntryPoint, entry_points

#: name -> (module, one-line help): the plugin's own subcommands.
COMMANDS: dict[str, tuple[str, str]] = {
    "inspect": ("surround_aug.commands.inspect", "load scenes and print one row per scene"),
    "generate": ("surround_aug.commands.generate", "generate procedural scenes and cache them to disk"),
    "select": ("surround_aug.commands.select", "print each sample's eligible pool, weights and selection"),
    "stats": ("surround_aug.commands.stats", "write the paper's selection figures (Fig. 3, Fig. 6) and their numbers"),
}
#: The entry-point group of subcommands that other packages add.
ENTRY_POINT_GROUP = "surround_aug.commands"


def plugin_commands() -> dict[str, EntryPoint]:
    """The subcommands registered under :data:`ENTRY_POINT_GROUP` by installed packages (none are imported)."""
    return {ep.name: ep for ep in entry_points(group=ENTRY_POINT_GROUP) if ep.name not in COMMANDS}


def _summary(ep: EntryPoint) -> str:
    """The first docstring line of an entry point's module or function, read from its source without importing
    it (so ``--help`` stays fast); the entry point's value when there is none."""
    try:
        spec = importlib.util.find_spec(ep.module)
        tree = ast.parse(open(spec.origin, encoding="utf-8").read()) if spec and spec.origin else None
    except (ImportError, OSError, SyntaxError, ValueError):
        tree = None
    node = tree
    if tree is not None and ep.attr:
        node = next((n for n in tree.body if getattr(n, "name", None) == ep.attr), None)
    doc = ast.get_docstring(node) if isinstance(node, (ast.Module, ast.FunctionDef)) else None
    return doc.strip().splitlines()[0].replace("``", "").replace("`", "").rstrip(".") if doc else ep.value


def main(argv: list[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    plugins = plugin_commands()
    if argv and argv[0] in plugins and plugins[argv[0]].attr:  # a function that parses its own arguments
        return int(plugins[argv[0]].load()(argv) or 0)
    parser = argparse.ArgumentParser(prog="surround-aug", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name, (_, help_text) in COMMANDS.items():
        sub.add_parser(name, help=help_text, add_help=False)
    for name, ep in sorted(plugins.items()):
        sub.add_parser(name, help=_summary(ep), add_help=False)
    if argv and argv[0] == "--version":
        from importlib.metadata import PackageNotFoundError, version

        try:
            print(f"surround-aug {version('surround-aug')}")
        except PackageNotFoundError:  # a checkout on sys.path without an install
            from surround_aug import __version__

            print(f"surround-aug {__version__}")
        return 0
    if not argv or argv[0] in ("-h", "--help") or (argv[0] not in COMMANDS and argv[0] not in plugins):
        parser.print_help()
        if not plugins:
            print(
                f"\n(no subcommands registered under '{ENTRY_POINT_GROUP}': install the package, `pip install -e .`, "
                "for fit, test, experiment and the others)",
                file=sys.stderr,
            )
        return 0 if not argv or argv[0] in ("-h", "--help") else 2
    name = argv[0]
    if name in COMMANDS:
        module, help_text = importlib.import_module(COMMANDS[name][0]), COMMANDS[name][1]
    else:
        module, help_text = plugins[name].load(), _summary(plugins[name])
    cmd_parser = argparse.ArgumentParser(prog=f"surround-aug {name}", description=help_text)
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
