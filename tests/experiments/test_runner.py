import json
import sys
from pathlib import Path

import pytest
import yaml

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


def test_an_unfinished_cell_reruns_from_an_empty_folder(tmp_path: Path):
    grid = expand_grid(SPEC)
    stale = tmp_path / "cells/aug__size10__seed0/checkpoints/last.ckpt"  # an interrupted run's leftovers
    stale.parent.mkdir(parents=True)
    stale.write_text("stale")
    finished = tmp_path / "cells/baseline__size10__seed0"
    finished.mkdir(parents=True)
    (finished / "result.json").write_text('{"score": 1}')
    (finished / "keep.txt").write_text("mine")
    status = run_grid(grid, tmp_path, jobs=1, command=_fake_command(set()))
    assert status["aug__size10__seed0"] == "done" and status["baseline__size10__seed0"] == "skipped"
    assert not stale.parent.exists()
    assert sorted(p.name for p in (tmp_path / "cells/aug__size10__seed0").iterdir()) == [
        "cell.json",
        "log.txt",
        "result.json",
    ]
    assert (finished / "keep.txt").read_text() == "mine"  # a finished cell is never touched


def test_an_interrupted_fit_with_the_grids_settings_keeps_its_checkpoint(tmp_path: Path):
    grid = expand_grid(SPEC)
    run_grid(grid, tmp_path, jobs=1, command=_fake_command(set()), only=["aug__size10__seed0", "aug__size20__seed0"])
    for cell_id, params in (("aug__size10__seed0", None), ("aug__size20__seed0", {"size": 99})):
        folder = tmp_path / "cells" / cell_id
        (folder / "result.json").unlink()  # interrupted: no result, but an end-of-epoch checkpoint
        (folder / "checkpoints").mkdir()
        (folder / "checkpoints/last.ckpt").write_text("epoch 3")
        (folder / "log.txt").write_text("first session\n")
        if params is not None:  # the grid changed under this cell id since the fit started
            cell = json.loads((folder / "cell.json").read_text())
            (folder / "cell.json").write_text(json.dumps({**cell, "params": {**cell["params"], **params}}))
    status = run_grid(
        grid, tmp_path, jobs=1, command=_fake_command(set()), only=["aug__size10__seed0", "aug__size20__seed0"]
    )
    assert status == {"aug__size10__seed0": "done", "aug__size20__seed0": "done"}
    kept, emptied = tmp_path / "cells/aug__size10__seed0", tmp_path / "cells/aug__size20__seed0"
    assert (kept / "checkpoints/last.ckpt").read_text() == "epoch 3"  # the resume starts from it
    assert (kept / "log.txt").read_text().startswith("first session")  # the log goes on
    assert not (emptied / "checkpoints").exists()  # other settings: from scratch


def test_cli_args_follow_argparse_conventions():
    from planners.experiments.runner import _cli_args

    assert _cli_args({"n": 30, "seed": 7, "per_type_max": 5}) == ["-n", "30", "--seed", "7", "--per-type-max", "5"]


def test_test_set_keys_are_checked():
    with pytest.raises(ValueError, match="test_set takes 'generate' and 'curate' or 'split'"):
        expand_grid({**SPEC, "test_set": {"bogus": {}}}, "g.yaml")
    with pytest.raises(ValueError, match="not both"):
        expand_grid({**SPEC, "test_set": {"curate": {}, "split": "s.yaml"}}, "g.yaml")


def test_a_shipped_split_is_copied_beside_the_scenes_and_fingerprinted(tmp_path: Path):
    from planners.experiments.runner import HARD_SPLIT, folder_test_set_fingerprint, prepare_test_set

    grids = tmp_path / "grids"
    grids.mkdir()  # the grid file's folder (the split path is relative to it)
    (tmp_path / "splits").mkdir()
    shipped = tmp_path / "splits" / "hard.yaml"
    shipped.write_text(
        "scenarios:\n- {scene_id: procedural-straight-s9-i0, start_step: 20, type: high_magnitude_speed}\n"
    )
    spec = {**SPEC, "test_set": {"generate": {"n": 1, "seed": 9, "duration": 3}, "split": "../splits/hard.yaml"}}
    grid = expand_grid(spec, str(grids / "g.yaml"))
    out = tmp_path / "run"
    out.mkdir()
    settings = prepare_test_set(grid, out)
    assert settings["test_split"] == str(out / HARD_SPLIT)
    assert (out / HARD_SPLIT).read_bytes() == shipped.read_bytes()
    assert len(list((out / "test_scenes").glob("*.scene.npz"))) == 1
    (out / "grid.yaml").write_text(yaml.safe_dump(spec))
    before = folder_test_set_fingerprint(out)
    (out / HARD_SPLIT).write_text("scenarios: []\n")  # another split under the same recipe: another test set
    assert folder_test_set_fingerprint(out) != before
    missing = expand_grid({**spec, "test_set": {**spec["test_set"], "split": "nope.yaml"}}, str(grids / "g.yaml"))
    with pytest.raises(FileNotFoundError, match="test_set.split nope.yaml is not there"):
        prepare_test_set(missing, out)


def test_a_shipped_split_alone_builds_just_its_scenes_from_its_generator_record(tmp_path: Path):
    from planners.experiments.runner import prepare_test_set
    from surround_aug.io.procedural import ProceduralConfig, generate_scene
    from surround_aug.io.procedural.manifest import manifest

    grids, splits = tmp_path / "grids", tmp_path / "splits"
    grids.mkdir()
    splits.mkdir()
    config = ProceduralConfig(duration_s=3.0, shoulder_width=1.0)
    record = manifest(9, range(3), config)
    scene_id = generate_scene(9, 2, config).scene_id
    scenarios = [{"scene_id": scene_id, "start_step": 20, "type": "high_magnitude_speed"}]
    (splits / "hard.yaml").write_text(yaml.safe_dump({"scenarios": scenarios, "meta": {"generator": record}}))
    grid = expand_grid({**SPEC, "test_set": {"split": "../splits/hard.yaml"}}, str(grids / "g.yaml"))
    out = tmp_path / "run"
    out.mkdir()
    prepare_test_set(grid, out)
    written = sorted(p.name for p in (out / "test_scenes").glob("*.scene.npz"))
    assert written == [f"{scene_id}.scene.npz"]  # scene 2 only
    with pytest.raises(ValueError, match="test_set needs 'generate'"):
        expand_grid({**SPEC, "test_set": {"curate": {"keep": 1}}}, str(grids / "g.yaml"))


def _fake_test_set(folder: Path, split: str) -> None:
    """A finished experiment folder's test-set identity: its grid's recipe and curated split."""
    folder.mkdir(parents=True, exist_ok=True)
    (folder / "grid.yaml").write_text(
        "name: t\ntest_set:\n  generate: {n: 3, seed: 5}\n  curate: {keep: 1}\n"
        "axes: {seed: [0]}\nvariants:\n- {name: baseline}\n"
    )
    (folder / "hard_split.yaml").write_text(split)


def test_reuse_copies_identical_cells_and_reruns_the_rest(tmp_path: Path):
    from planners.experiments.grid import Cell
    from planners.experiments.runner import copy_reused, folder_test_set_fingerprint, reusable_cells, training_settings

    def find_reusable(params, fingerprint, sources):  # the runner's lookup: the catalogue, by training settings
        return reusable_cells(sources, fingerprint).get(training_settings(params))

    source, other_split = tmp_path / "source", tmp_path / "other"
    _fake_test_set(source, "scenarios: [a]\n")
    _fake_test_set(other_split, "scenarios: [b]\n")
    fingerprint = folder_test_set_fingerprint(source)
    assert fingerprint and fingerprint != folder_test_set_fingerprint(other_split)
    assert folder_test_set_fingerprint(tmp_path / "no_grid_here") is None
    for folder in (source, other_split):
        done = Cell(
            "per_scene__seed0",
            "per_scene",
            {"seed": 0},
            {"seed": 0, "tau": 0.5, "variant": "per_scene", "test_paths": [str(folder / "test_scenes")]},
        )
        copy_reused_src = folder / "cells" / done.cell_id
        copy_reused_src.mkdir(parents=True)
        (copy_reused_src / "cell.json").write_text(done.to_json())
        (copy_reused_src / "scenarios.csv").write_text("scenario_id,score\ns1,0.25\n")
        (copy_reused_src / "scenarios_pure_learning.csv").write_text("scenario_id,score\ns1,0.125\n")
        (copy_reused_src / "result.json").write_text(
            json.dumps({"cell_id": done.cell_id, "variant": "per_scene", "timing": {"total_s": 9.0}})
        )
    # Same settings under another name and another test-set location: found, in the folder with the same split.
    params = {"seed": 0, "tau": 0.5, "variant": "ns1", "test_paths": ["elsewhere"]}
    assert find_reusable(params, fingerprint, [other_split, source]) == source / "cells/per_scene__seed0"
    # Any training setting that differs, or a different test set, is not reusable.
    assert find_reusable({**params, "tau": 0.1}, fingerprint, [source]) is None
    assert find_reusable(params, "0" * 64, [source, other_split]) is None
    # The copy takes this grid's id and variant, keeps the source's timing and names it.
    target = tmp_path / "target" / "cells" / "ns1__seed0"
    copy_reused(source / "cells/per_scene__seed0", Cell("ns1__seed0", "ns1", {"seed": 0}, params), target)
    result = json.loads((target / "result.json").read_text())
    assert (result["cell_id"], result["variant"], result["timing"]) == ("ns1__seed0", "ns1", {"total_s": 9.0})
    assert result["reused_from"] == str(source / "cells/per_scene__seed0")
    assert (target / "scenarios.csv").read_text() == "scenario_id,score\ns1,0.25\n"
    assert (target / "scenarios_pure_learning.csv").read_text() == "scenario_id,score\ns1,0.125\n"
    assert json.loads((target / "cell.json").read_text())["params"]["variant"] == "ns1"
    assert result["params"] == params
    # A copy of the copy still names the cell that ran.
    again = tmp_path / "third" / "cells" / "x__seed0"
    copy_reused(target, Cell("x__seed0", "x", {"seed": 0}, params), again)
    assert json.loads((again / "result.json").read_text())["reused_from"] == str(source / "cells/per_scene__seed0")


def test_run_grid_reuses_only_matching_cells(tmp_path: Path):
    spec = {
        "name": "t",
        "test_set": {"generate": {"n": 3, "seed": 5}, "curate": {"keep": 1}},
        "axes": {"size": [10], "seed": [0]},
        "variants": [{"name": "baseline"}, {"name": "aug", "augment": True, "tau": 0.5}],
    }
    first = tmp_path / "first"
    _fake_test_set(first, "scenarios: [a]\n")  # a finished test set, so no scenes are generated
    (first / "test_scenes").mkdir()
    (first / "test_scenes.done").write_text("ok\n")
    run_grid(expand_grid(spec), first, command=_fake_command(set()))
    assert json.loads((first / "cells/baseline__size10__seed0/cell.json").read_text())["params"]["test_source"]
    # A second grid names the same baseline differently and adds a new variant; its test set is copied.
    spec2 = {**spec, "variants": [{"name": "base"}, {"name": "aug_tau01", "augment": True, "tau": 0.1}]}
    second = tmp_path / "second"
    status = run_grid(expand_grid(spec2), second, command=_fake_command(set()), reuse=[first])
    assert status == {"base__size10__seed0": "reused", "aug_tau01__size10__seed0": "done"}
    assert (second / "test_scenes.done").read_text() == f"copied from {first}\n"
    params = json.loads((second / "cells/base__size10__seed0/cell.json").read_text())["params"]
    assert params["test_paths"] == [str(second / "test_scenes")]
    assert params["test_split"] == str(second / "hard_split.yaml")


def test_a_finished_test_set_with_the_same_recipe_is_copied(tmp_path: Path):
    from planners.experiments.grid import load_grid
    from planners.experiments.runner import prepare_test_set

    source = tmp_path / "source"
    _fake_test_set(source, "scenarios: [a]\n")
    (source / "test_scenes").mkdir()
    (source / "test_scenes" / "x.scene.npz").write_bytes(b"scene")
    (source / "test_scenes.done").write_text("ok\n")
    grid = load_grid(source / "grid.yaml")
    out = tmp_path / "out"
    out.mkdir()
    settings = prepare_test_set(grid, out, [tmp_path / "missing", source])
    assert settings == {
        "test_source": "cache",
        "test_paths": [str(out / "test_scenes")],
        "test_split": str(out / "hard_split.yaml"),
    }
    assert (out / "hard_split.yaml").read_text() == "scenarios: [a]\n"
    assert (out / "test_scenes" / "x.scene.npz").read_bytes() == b"scene"
    assert (out / "test_scenes.done").read_text() == f"copied from {source}\n"


def test_an_archive_without_scenes_lends_its_curated_split(tmp_path: Path, monkeypatch):
    """docs/results/* keep a grid's split but not its scenes: the scenes are generated again, the split is the
    archive's (not curated again), so the archived cells' test-set fingerprint still matches."""
    import subprocess

    from planners.experiments.grid import load_grid
    from planners.experiments.runner import folder_test_set_fingerprint, prepare_test_set

    archive = tmp_path / "archive"
    _fake_test_set(archive, "scenarios: [archived]\n")
    grid = load_grid(archive / "grid.yaml")
    calls: list[list[str]] = []

    def fake_run(cmd, check):  # generate writes the scenes; curate-hard must not run
        calls.append(cmd)
        assert "curate-hard" not in cmd
        Path(cmd[cmd.index("--out") + 1]).mkdir(parents=True)

    monkeypatch.setattr(subprocess, "run", fake_run)
    out = tmp_path / "out"
    out.mkdir()
    (out / "grid.yaml").write_text((archive / "grid.yaml").read_text())
    prepare_test_set(grid, out, [archive])
    assert [c[3] for c in calls] == ["generate"]
    assert (out / "hard_split.yaml").read_text() == "scenarios: [archived]\n"
    assert folder_test_set_fingerprint(out) == folder_test_set_fingerprint(archive)


def test_a_corrupt_cell_file_in_a_reuse_folder_is_named(tmp_path: Path):
    from planners.experiments.runner import folder_test_set_fingerprint, reusable_cells

    source = tmp_path / "source"
    _fake_test_set(source, "scenarios: [a]\n")
    bad = source / "cells" / "x__seed0"
    bad.mkdir(parents=True)
    (bad / "result.json").write_text("{}")
    (bad / "cell.json").write_text("{truncated")
    with pytest.raises(ValueError, match=r"x__seed0/cell.json: not a cell file"):
        reusable_cells([source], folder_test_set_fingerprint(source))


def test_a_finished_cell_of_a_changed_grid_runs_again(tmp_path: Path):
    """Same cell id, other settings (a default changed in the grid): the old result is not the new cell's."""
    run_grid(expand_grid(SPEC), tmp_path, jobs=1, command=_fake_command(set()))
    changed = {**SPEC, "defaults": {"preset": "cpu", "zero_init_heads": True}}
    status = run_grid(expand_grid(changed), tmp_path, jobs=1, command=_fake_command(set()))
    assert set(status.values()) == {"done"}
    stored = json.loads((tmp_path / "cells/baseline__size10__seed0/cell.json").read_text())["params"]
    assert stored["zero_init_heads"] is True
    assert set(run_grid(expand_grid(changed), tmp_path, jobs=1, command=_fake_command(set())).values()) == {"skipped"}


_RUNNER = """
import sys
from planners.experiments.grid import expand_grid
from planners.experiments.runner import run_grid
spec = {"name": "t", "axes": {"seed": [0, 1]}, "variants": [{"name": "baseline"}]}
sleeper = "import os, pathlib, sys, time; pathlib.Path(sys.argv[2], 'pid').write_text(str(os.getpid()));"
sleeper += "time.sleep(120)"
run_grid(expand_grid(spec), sys.argv[1], jobs=2, command=lambda j, d: [sys.executable, "-c", sleeper, str(j), str(d)])
"""


def _alive(pid: int) -> bool:
    import os

    try:
        os.kill(pid, 0)
    except OSError:
        return False
    return Path(f"/proc/{pid}").exists() and "Z" not in Path(f"/proc/{pid}/stat").read_text().split()[2]


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_a_signal_to_the_runner_ends_its_cells_and_leaves_them_unfinished(tmp_path: Path, sig):
    """The cells run in their own process groups; SIGTERM / SIGINT to the runner ends them (no orphan keeps
    training), removes their locks and leaves them unfinished, so a rerun resumes them."""
    import signal
    import subprocess
    import time

    runner = subprocess.Popen([sys.executable, "-c", _RUNNER, str(tmp_path)])
    pid_files = [tmp_path / "cells" / f"baseline__seed{s}" / "pid" for s in (0, 1)]
    deadline = time.time() + 60
    while not all(f.is_file() and f.read_text() for f in pid_files) and time.time() < deadline:
        time.sleep(0.1)
    cells = [int(f.read_text()) for f in pid_files]
    assert all(_alive(pid) for pid in cells)
    runner.send_signal(getattr(signal, sig))
    assert runner.wait(timeout=30) != 0
    deadline = time.time() + 15
    while any(_alive(pid) for pid in cells) and time.time() < deadline:
        time.sleep(0.1)
    assert not any(_alive(pid) for pid in cells)
    for f in pid_files:
        assert not is_done(f.parent) and not (f.parent / "running.pid").exists()


def test_a_rerun_never_deletes_a_cell_that_a_live_process_is_writing(tmp_path: Path):
    """A cell folder whose lock names a live cell process is left alone (status busy); a stale lock (the process
    is gone) is not a reason to wait."""
    import subprocess

    from planners.experiments.runner import LOCK_FILE

    spec = {"name": "t", "axes": {"size": [10], "seed": [0]}, "variants": [{"name": "baseline"}]}
    cell_dir = tmp_path / "cells" / "baseline__size10__seed0"
    cell_dir.mkdir(parents=True)
    (cell_dir / "partial.ckpt").write_text("being written")
    owner = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(60)", str(cell_dir / "cell.json")])
    import time

    deadline = time.time() + 10  # until the child has exec'd (before, /proc shows the forking parent's cmdline)
    while b"cell.json" not in Path(f"/proc/{owner.pid}/cmdline").read_bytes() and time.time() < deadline:
        time.sleep(0.01)
    try:
        (cell_dir / LOCK_FILE).write_text(f"{owner.pid}\n")
        status = run_grid(expand_grid(spec), tmp_path, command=_fake_command(set()))
        assert status["baseline__size10__seed0"] == f"busy (pid {owner.pid} is running it)"
        assert (cell_dir / "partial.ckpt").read_text() == "being written"
    finally:
        owner.kill()
        owner.wait()
    status = run_grid(expand_grid(spec), tmp_path, command=_fake_command(set()))  # the lock is stale now
    assert status["baseline__size10__seed0"] == "done" and not (cell_dir / LOCK_FILE).exists()


def test_grids_are_validated_before_anything_runs(tmp_path: Path, cli_error):
    """An unknown top-level key (``axis:`` for ``axes:``), augmentation settings without ``augment: true`` (which
    trained as the baseline) and a setting no constructor takes are errors naming the grid and the key; the
    experiment command refuses them, --list included, and nothing is written."""
    from planners.experiments.grid import validate_grid

    with pytest.raises(ValueError, match=r"unknown key\(s\) \['axis'\]"):
        expand_grid({**SPEC, "axis": {"seed": [0]}}, "g.yaml")
    bad_variant = {**SPEC, "variants": [{"name": "baseline"}, {"name": "aug", "tau": 0.5, "n_s": 2}]}
    with pytest.raises(ValueError, match=r"variant 'aug' sets augmentation settings \['n_s', 'tau'\] without"):
        expand_grid(bad_variant, "g.yaml")
    expand_grid({**SPEC, "defaults": {"tau": 0.5}})  # shared defaults are fine: only the augmented cells read them
    typo = expand_grid({**SPEC, "variants": [{"name": "baseline", "max_epoch": 3}]}, "g.yaml")
    with pytest.raises(ValueError, match=r"grid 'g.yaml': cell 'baseline__size10__seed0': cell setting 'max_epoch'"):
        validate_grid(typo)
    grid_file = tmp_path / "g.yaml"
    grid_file.write_text(yaml.safe_dump({**SPEC, "variants": [{"name": "baseline", "max_epoch": 3}]}))
    for extra in ([], ["--list"]):
        assert "cell setting 'max_epoch'" in cli_error(
            ["experiment", str(grid_file), "--out", str(tmp_path / "out"), *extra]
        )
    assert not (tmp_path / "out").exists()
    grid_file.write_text(yaml.safe_dump(SPEC))
    assert "--only names no cell" in cli_error(
        ["experiment", str(grid_file), "--out", str(tmp_path / "out"), "--only", "nope"]
    )
