"""``surround-aug inspect`` on a nuPlan database and on a PLUTO cache folder (the loader registry entries)."""

from __future__ import annotations

import json

import planners.features.pluto_cache_writer as writer
from surround_aug.cli import main
from surround_aug.datatypes import SampleWindow
from surround_aug.io.load import detect_format, load_scenes, scan
from surround_aug.io.nuplan import load_nuplan
from surround_aug.windows import make_sample


def test_inspect_db_and_cache(nuplan_fixture, tmp_path, capsys):
    scene = next(iter(load_nuplan(nuplan_fixture.db)))
    cache = tmp_path / "cache"
    sample = make_sample(scene, 20, SampleWindow())
    entry = writer.write_entry(cache, "log", "starting_left_turn", scene.scene_id, sample)
    assert detect_format(nuplan_fixture.db) == "nuplan"
    assert detect_format(entry / "feature.gz") == "pluto_cache"
    found = scan([cache])
    assert found.files == [(entry / "feature.gz", "pluto_cache")] and found.companions == [entry / "trajectory.gz"]
    # the registry's nuPlan filter keeps one scenario per type every 15 s: both types here
    assert [s.tags for s in load_scenes([nuplan_fixture.db])] == [("starting_left_turn",), ("stationary_in_traffic",)]
    assert main(["inspect", "--json", str(nuplan_fixture.db), str(cache)]) == 0
    rows = [json.loads(line) for line in capsys.readouterr().out.splitlines()]
    total = rows[-1]
    assert total["by_source"] == {"nuplan": 2, "pluto_cache": 1} and total["samples"] == 3 and total["failed"] == 0
    by_id = {(r["source"], r["scene_id"]): r for r in rows[:-1]}
    cached = by_id[("pluto_cache", scene.scene_id)]
    assert cached["steps"] == 101 and cached["lanes"] == by_id[("nuplan", scene.scene_id)]["lanes"]


def test_datamodule_trains_on_a_nuplan_log(nuplan_fixture):
    """The DataModule reads .db files through load_scenes (``source: cache`` until ``nuplan`` joins its Literal)."""
    from planners.datamodule import DrivingDataModule

    dm = DrivingDataModule(
        source="cache",
        paths=[str(nuplan_fixture.db)],
        val_fraction=0.0,
        test_fraction=0.0,
        augment=True,
        n_s=2,
        batch_size=4,
        stride=10,
    )
    dm.setup("fit")
    assert dm.summary()["train_scenes"] == 2
    batch = next(iter(dm.train_dataloader()))
    assert batch is not None and len(dm.datasets["train"]) > 2  # originals plus augmented vehicles
