"""The plugin knows no planner: every module of ``surround_aug`` imports with ``planners`` blocked, no source of it
names ``planners``, and its containers depend on geometry and errors only."""

from __future__ import annotations

import ast
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PLUGIN = ROOT / "surround_aug"

_BLOCKED_WALK = """
import importlib, importlib.abc, pkgutil, sys

class Block(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path=None, target=None):
        if name == "planners" or name.startswith("planners."):
            raise ImportError(f"blocked: {name}")
        return None

sys.meta_path.insert(0, Block())
import surround_aug
names = [m.name for m in pkgutil.walk_packages(surround_aug.__path__, "surround_aug.")]
for name in names:
    importlib.import_module(name)
assert not any(m == "planners" or m.startswith("planners.") for m in sys.modules), "planners got imported"
print(len(names))
"""


def _imports(path: Path) -> list[str]:
    """Every module an ``import`` / ``from ... import`` of ``path`` names, at any depth (lazy imports too)."""
    names = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            names += [alias.name for alias in node.names]
        elif isinstance(node, ast.ImportFrom) and node.module and node.level == 0:
            names.append(node.module)
    return names


def test_every_plugin_module_imports_with_planners_blocked() -> None:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", _BLOCKED_WALK], capture_output=True, text=True, env=env, cwd=ROOT)
    assert out.returncode == 0, out.stderr[-3000:]
    assert int(out.stdout.split()[-1]) > 30  # the walk saw the whole package


def test_no_plugin_source_names_planners() -> None:
    offenders = [
        f"{path.relative_to(ROOT)}: {name}"
        for path in sorted(PLUGIN.rglob("*.py"))
        for name in _imports(path)
        if name == "planners" or name.startswith("planners.")
    ]
    assert offenders == []


def test_containers_import_only_geometry_and_errors() -> None:
    allowed = ("surround_aug.datatypes", "surround_aug.geometry", "surround_aug.errors")
    offenders = [
        f"{path.relative_to(ROOT)}: {name}"
        for path in sorted((PLUGIN / "datatypes").glob("*.py"))
        for name in _imports(path)
        if name.startswith("surround_aug") and not name.startswith(allowed)
    ]
    assert offenders == []


def test_the_planner_subcommands_come_through_the_entry_point_group() -> None:
    pyproject = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert '[project.entry-points."surround_aug.commands"]' in pyproject
    from surround_aug.cli import COMMANDS, ENTRY_POINT_GROUP, plugin_commands

    assert ENTRY_POINT_GROUP == "surround_aug.commands"
    assert not any(module.startswith("planners") for module, _ in COMMANDS.values())
    registered = plugin_commands()
    assert {"fit", "validate", "test", "curate-hard", "experiment", "report"} <= set(registered)
    assert all(ep.value.startswith("planners.") for ep in registered.values())
