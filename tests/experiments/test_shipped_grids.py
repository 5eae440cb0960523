"""The grids in examples/experiments: each one loads, and every cell's settings reach a constructor.

A typo in a shipped grid would otherwise surface only when its cell process starts, hours into a run.
"""

from pathlib import Path

import pytest

from planners.experiments.cell import route_params
from planners.experiments.grid import load_grid

GRIDS = sorted((Path(__file__).resolve().parents[2] / "examples" / "experiments").glob("*.yaml"))


def test_the_grids_are_there():
    assert {p.stem for p in GRIDS} >= {"table1", "ablation_filters", "ablation_ns_tau", "ablation_sampling", "ngsim"}


@pytest.mark.parametrize("path", GRIDS, ids=[p.stem for p in GRIDS])
def test_every_cell_routes(path):
    grid = load_grid(path)
    assert grid.cells, f"{path.name}: no cells"
    assert len({c.cell_id for c in grid.cells}) == len(grid.cells)
    assert grid.baseline in {c.variant for c in grid.cells}, f"{path.name}: baseline '{grid.baseline}' not a variant"
    for cell in grid.cells:
        data, model, trainer = route_params(cell.params)  # raises on a key no constructor takes
        if "size" in cell.params:
            assert data["num_scenes"] == cell.params["size"]
        assert trainer.get("max_epochs", None) == cell.params.get("max_epochs", None)


def test_table1_is_sizes_by_seeds_by_variants():
    grid = load_grid(next(p for p in GRIDS if p.stem == "table1"))
    variants = {c.variant for c in grid.cells}
    assert variants == {
        "baseline",
        "baseline_step_matched",
        "per_scene",
        "per_scene_disp",
        "per_scene_disp_ttc",
        "per_scene_disp_ttc_comf",
    }
    assert len(grid.cells) == 4 * 3 * 6  # sizes 300 / 1K / 3K / 10K x seeds 0-2 x variants
    matched = [c for c in grid.cells if c.variant == "baseline_step_matched"]
    assert {c.params["max_epochs"] for c in matched} == {24}  # twice the 12 epochs: an N_s = 1 run's steps
    filters = {c.variant: c.params.get("filters") for c in grid.cells}
    assert filters["per_scene_disp_ttc_comf"] == "disp,ttc,comf" and filters["per_scene"] == ""


def test_an_unknown_setting_is_named():
    with pytest.raises(ValueError, match="'n_ss'"):
        route_params({"variant": "x", "n_ss": 2})
