import json
import sys
from pathlib import Path

import pytest

from planners.experiments.grid import expand_grid
from planners.experiments.runner import is_done, run_grid

SPEC = {
    "name": "t",
    "defaults": {"preset": "cpu"},
    "axes": {"size": [10, 20], "seed": [0, 1]},
    "variants": [{"name": "baseline"}, {"name": "aug", "augment": True, "tau": "inf"}],
}


def test_expand_grid_is_the_full_product():
    grid = expand_grid(SPEC)
    assert len(grid.cells) == 2 * 2 * 2
    ids = {c.cell_id for c in grid.cells}
    assert "aug__size20__seed1" in ids and len(ids) == 8
    aug = next(c for c in grid.cells if c.cell_id == "aug__size10__seed0")
    assert aug.params == {
        "preset": "cpu",
        "size": 10,
        "seed": 0,
        "augment": True,
        "tau": float("inf"),
        "variant": "aug",
    }


def test_bad_grids_name_the_key():
    with pytest.raises(ValueError, match="missing key 'variants'"):
        expand_grid({"name": "x"}, "g.yaml")
    with pytest.raises(ValueError, match="axis 'seed'"):
        expand_grid({"name": "x", "variants": [{"name": "a"}], "axes": {"seed": []}})
    with pytest.raises(ValueError, match="unique 'name'"):
        expand_grid({"name": "x", "variants": [{"name": "a"}, {"name": "a"}]})


def _fake_command(fail_ids):
    script = (
        "import json,sys,pathlib;c=json.load(open(sys.argv[1]));d=pathlib.Path(sys.argv[2]);"
        f"sys.exit(3) if c['cell_id'] in {sorted(fail_ids)!r} else "
        "(d/'result.json').write_text(json.dumps({'score': c['params']['size']}))"
    )
    return lambda cell_json, cell_dir: [sys.executable, "-c", script, str(cell_json), str(cell_dir)]


def test_runner_runs_skips_finished_and_reports_failures(tmp_path: Path):
    grid = expand_grid(SPEC)
    status = run_grid(grid, tmp_path, jobs=2, command=_fake_command({"aug__size10__seed0"}))
    assert status["aug__size10__seed0"].startswith("failed (rc 3")
    assert sum(s == "done" for s in status.values()) == 7
    assert json.loads((tmp_path / "cells/baseline__size20__seed1/result.json").read_text()) == {"score": 20}
    # Resume: the 7 finished cells are skipped, the failed one runs again (and now succeeds).
    status = run_grid(grid, tmp_path, jobs=2, command=_fake_command(set()))
    assert sum(s == "skipped" for s in status.values()) == 7
    assert status["aug__size10__seed0"] == "done"
    assert is_done(tmp_path / "cells/aug__size10__seed0")


def test_cli_args_follow_argparse_conventions():
    from planners.experiments.runner import _cli_args

    assert _cli_args({"n": 30, "seed": 7, "per_type_max": 5}) == ["-n", "30", "--seed", "7", "--per-type-max", "5"]


def test_test_set_keys_are_checked():
    with pytest.raises(ValueError, match="test_set takes 'generate' and 'curate'"):
        expand_grid({**SPEC, "test_set": {"bogus": {}}}, "g.yaml")
