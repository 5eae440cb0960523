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


def _resolved(params):
    """The settings a cell trains and tests with: constructor defaults overridden by the routed params."""
    import inspect

    from planners.datamodule import DrivingDataModule
    from planners.pluto.model import preset_config
    from planners.pluto.module import PlutoModule

    data, model, _ = route_params(params)
    defaults = {
        cls: {k: p.default for k, p in inspect.signature(cls.__init__).parameters.items() if k != "self"}
        for cls in (DrivingDataModule, PlutoModule)
    }
    data = defaults[DrivingDataModule] | data
    model = defaults[PlutoModule] | model
    dropout = model["state_dropout"]
    if dropout is None:
        dropout = preset_config(model["preset"]).state_dropout
    return data, model, dropout


@pytest.mark.parametrize("path", GRIDS, ids=[p.stem for p in GRIDS])
def test_every_shipped_grid_trains_and_tests_as_pluto(path):
    """CIL on, state dropout 0.75, the collision loss with cost maps, post-processing at test time: in every cell,
    except the planner grid's variants that switch exactly one of them off (and its old-setup control)."""
    grid = load_grid(path)
    for cell in grid.cells:
        data, model, dropout = _resolved(cell.params)
        if path.stem == "planner" and cell.variant != "baseline":
            continue
        assert data["contrastive"], cell.cell_id
        assert dropout == 0.75, cell.cell_id
        assert model["collision_weight"] > 0 and data["cost_map_size"] > 0, cell.cell_id
        assert model["post_processing"], cell.cell_id


def test_the_planner_grid_switches_one_change_off_per_ablation():
    grid = load_grid(next(p for p in GRIDS if p.stem == "planner"))
    base = {c.axes["size"] for c in grid.cells if c.variant == "baseline"}
    assert base == {1000, 3000, 10000} and sum(c.variant == "baseline" for c in grid.cells) == 9
    references = {
        c.axes["size"]: _resolved(c.params) for c in grid.cells if c.variant == "baseline" and c.axes["seed"] == 0
    }
    off, sizes = {}, {}
    for cell in grid.cells:
        if cell.variant in ("baseline", "old_setup"):
            continue
        sizes.setdefault(cell.variant, set()).add(cell.axes["size"])
        reference = references[cell.axes["size"]]  # each ablation against the baseline at its size
        data, model, dropout = _resolved(cell.params)
        changed = {k for k in data if data[k] != reference[0][k]} | {k for k in model if model[k] != reference[1][k]}
        if dropout != reference[2]:
            changed.add("state_dropout")
        off.setdefault(cell.variant, set()).update(changed - {"cost_map_size", "variant", "seed"})
    assert off == {
        "no_cil": {"contrastive"},
        "in_batch_negatives": {"contrastive_negatives"},
        "no_state_dropout": {"state_dropout"},
        "no_collision_loss": {"collision_weight"},
        "successor_ref_lines": {"ref_line_mode"},
        "no_red_light_cut": {"mask_red_light_future"},
        "random_init_heads": {"zero_init_heads"},
        "spline_knots": {"trajectory_knots"},
        "speed_prior": {"speed_prior"},
    }
    # the ablations at 1K; no state dropout also at 3K and 10K (its 1K effect is measured across sizes), the speed
    # prior at 3K and 10K (the candidate that keeps state dropout)
    wider = {"no_state_dropout": {1000, 3000, 10000}, "speed_prior": {1000, 3000, 10000}}
    assert sizes == {v: wider.get(v, {1000}) for v in off}


def test_only_restricts_a_variant_and_names_a_bad_axis():
    from planners.experiments.grid import expand_grid

    spec = {
        "name": "g",
        "axes": {"size": [1, 2], "seed": [0]},
        "variants": [{"name": "a"}, {"name": "b", "only": {"size": [2]}}],
    }
    assert [c.cell_id for c in expand_grid(spec).cells] == ["a__size1__seed0", "a__size2__seed0", "b__size2__seed0"]
    assert "only" not in expand_grid(spec).cells[-1].params
    with pytest.raises(ValueError, match="'only' must map axes"):
        expand_grid({**spec, "variants": [{"name": "a", "only": {"sizes": [2]}}]})
    with pytest.raises(ValueError, match="'only' must map axes"):
        expand_grid({**spec, "variants": [{"name": "a", "only": {"size": 2}}]})  # a value, not a list
