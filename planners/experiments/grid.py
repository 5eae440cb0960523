"""Experiment grids in YAML: defaults x axes x variants -> cells.

A grid file::

    name: table1
    defaults: {source: procedural, preset: cpu, max_epochs: 10}
    axes: {size: [1000, 10000], seed: [0, 1, 2]}
    variants:
      - {name: baseline}
      - {name: per_scene, augment: true, n_s: 1, tau: 0.5}
      - {name: ablation, n_s: 2, only: {size: [1000]}}   # this variant at these axis values only
    baseline: baseline        # the variant others are compared with (default "baseline")
    test_set:                 # optional: a held-out hard split built once for every cell
      generate: {n: 300, seed: 100000, duration: 17.5}     # `surround-aug generate` arguments
      curate: {per_type_max: 30, keep: 20, horizon: 15}     # `surround-aug curate-hard` arguments
      # or, instead of curate, a shipped split of those scenes (a path relative to the grid file):
      # split: ../splits/procedural_hard.yaml
      # and a shipped split alone, without generate, builds just its own scenes from its meta.generator

Every cell is ``defaults | axis values | variant``; its id names the variant and
the axis values, so a rerun finds finished cells by id.
"""

from __future__ import annotations

import itertools
import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import yaml


@dataclass(frozen=True)
class Cell:
    """One fit + closed-loop test. ``params`` holds every setting, JSON-serialisable."""

    cell_id: str
    variant: str
    axes: dict[str, Any]
    params: dict[str, Any]

    def to_json(self) -> str:
        return json.dumps({"cell_id": self.cell_id, "variant": self.variant, "axes": self.axes, "params": self.params})


@dataclass(frozen=True)
class Grid:
    name: str
    cells: tuple[Cell, ...]
    baseline: str
    path: str = ""
    test_set: dict[str, Any] | None = None


def _format(value: Any) -> str:
    if isinstance(value, float) and value == float("inf"):
        return "inf"
    return str(value).replace("/", "-").replace(" ", "")


#: The keys a grid file may have at its top level.
TOP_LEVEL_KEYS = frozenset({"name", "variants", "defaults", "axes", "baseline", "test_set"})
#: Settings that only act on augmented training (``DrivingDataModule(augment=True)``).
AUGMENTATION_KEYS = frozenset(
    {"policy", "n_s", "n_e", "n_s_max", "tau", "filters", "d_min", "k_comf", "k_ttc", "comfort_mode"}
    | {"selection_radius", "selection_weight"}
)


def validate_grid(grid: Grid) -> None:
    """Route every cell's settings to its constructors (``cell.route_params``) before anything runs: a setting that
    is no argument of the DataModule, the model or the Trainer is an error naming the grid, the cell and the key."""
    from planners.experiments.cell import route_params

    for cell in grid.cells:
        try:
            route_params(cell.params)
        except ValueError as err:
            raise ValueError(f"grid '{grid.path}': cell '{cell.cell_id}': {err}") from err


def expand_grid(spec: dict[str, Any], path: str = "<dict>") -> Grid:
    """Cells of a grid spec (the parsed YAML). Raises ``ValueError`` naming the file and key on bad input."""
    for key in ("name", "variants"):
        if key not in spec:
            raise ValueError(f"grid '{path}': missing key '{key}'")
    unknown = sorted(set(spec) - TOP_LEVEL_KEYS)
    if unknown:
        raise ValueError(f"grid '{path}': unknown key(s) {unknown}; a grid has {sorted(TOP_LEVEL_KEYS)}")
    defaults = dict(spec.get("defaults") or {})
    axes = dict(spec.get("axes") or {})
    for key, values in axes.items():
        if not isinstance(values, list) or not values:
            raise ValueError(f"grid '{path}': axis '{key}' must be a non-empty list")
    variants = spec["variants"]
    names = [v.get("name") for v in variants]
    if any(n is None for n in names) or len(set(names)) != len(names):
        raise ValueError(f"grid '{path}': every variant needs a unique 'name'")
    baseline = spec.get("baseline", "baseline")
    for variant in variants:
        only = variant.get("only") or {}
        if (
            not isinstance(only, dict)
            or set(only) - set(axes)
            or not all(isinstance(v, list) and v for v in only.values())
        ):
            raise ValueError(
                f"grid '{path}': variant '{variant['name']}': 'only' must map axes {sorted(axes)} to value lists, "
                f"got {only!r}"
            )
    for variant in variants:
        own = sorted(AUGMENTATION_KEYS & set(variant))
        if own and not {**defaults, **variant}.get("augment", False):
            raise ValueError(
                f"grid '{path}': variant '{variant['name']}' sets augmentation settings {own} without 'augment: true' "
                "(it would train as the baseline)"
            )
    cells = []
    keys = list(axes)
    for combo in itertools.product(*(axes[k] for k in keys)):
        axis_values = dict(zip(keys, combo, strict=True))
        for variant in variants:
            only = variant.get("only") or {}
            if any(axis_values[k] not in list(v) for k, v in only.items()):
                continue
            params = {**defaults, **axis_values, **{k: v for k, v in variant.items() if k not in ("name", "only")}}
            params["variant"] = variant["name"]
            params = {k: (float("inf") if v == "inf" else v) for k, v in params.items()}
            cell_id = "__".join([variant["name"]] + [f"{k}{_format(v)}" for k, v in axis_values.items()])
            cells.append(Cell(cell_id, variant["name"], axis_values, params))
    test_set = spec.get("test_set")
    if test_set is not None and set(test_set) - {"generate", "curate", "split"}:
        raise ValueError(f"grid '{path}': test_set takes 'generate' and 'curate' or 'split', got {sorted(test_set)}")
    if test_set is not None and {"curate", "split"} <= set(test_set):
        raise ValueError(f"grid '{path}': test_set takes 'curate' (build a split) or 'split' (a shipped one), not both")
    if test_set is not None and "generate" not in test_set and "split" not in test_set:
        raise ValueError(f"grid '{path}': test_set needs 'generate' (scenes to build) or 'split' (a shipped split)")
    return Grid(name=str(spec["name"]), cells=tuple(cells), baseline=baseline, path=path, test_set=test_set)


def load_grid(path: str | Path) -> Grid:
    path = Path(path)
    try:
        spec = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f"grid '{path}': cannot read it: {err}") from err
    if not isinstance(spec, dict):
        raise ValueError(f"grid '{path}': expected a mapping at the top level")
    return expand_grid(spec, str(path))
