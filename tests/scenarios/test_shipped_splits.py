"""The shipped closed-loop splits (examples/splits/): the bar each was built to, checked against the file itself.

The scores in ``meta`` were measured by ``surround-aug curate-hard`` when the split was built (docs/procedural.md has
the commands); these tests hold the file to its description: types, counts, one type per scenario, the scores'
bars, and a ``meta.generator`` that rebuilds exactly its scenes.
"""

from __future__ import annotations

from collections import Counter
from pathlib import Path

import pytest
import yaml

from planners.experiments.grid import load_grid
from planners.scenarios.hard_split import load_split
from planners.scenarios.tagger import SCENARIO_TYPES
from surround_aug.io.procedural.manifest import check_manifest, split_indices

ROOT = Path(__file__).resolve().parents[2]
SPLITS = ROOT / "examples" / "splits"


def _split(name: str) -> tuple[list, dict]:
    path = SPLITS / f"{name}.yaml"
    return load_split(path), yaml.safe_load(path.read_text())["meta"]


@pytest.mark.parametrize("name", ["procedural_hard", "procedural_random"])
def test_a_shipped_split_holds_what_its_meta_says(name):
    entries, meta = _split(name)
    types = Counter(e.type for e in entries)
    assert dict(types) == meta["types"]
    assert len({e.scenario_id for e in entries}) == len(entries) == meta["scenarios"]  # one type per scenario
    assert set(types) <= set(SCENARIO_TYPES) and len(types) >= 13
    assert min(types.values()) >= 15 and meta["horizon_s"] == 15.0
    check_manifest(meta["generator"], name)
    seed, _ = split_indices([e.scene_id for e in entries], name)
    assert seed == meta["generator"]["seed"]
    assert all(e.start_step == 20 for e in entries)  # 2 s of history, then the 15 s window


def test_the_hard_split_is_hard_for_pdm_closed_but_not_for_the_expert():
    entries, meta = _split("procedural_hard")
    assert len(entries) >= 250
    assert meta["pick"] == "lowest" and meta["pdm_closed_cls_nr"] <= 80.0 and meta["log_replay_cls_nr"] >= 90.0


def test_the_random_split_is_easier_for_pdm_closed():
    _, hard = _split("procedural_hard")
    _, random = _split("procedural_random")
    assert random["pick"] == "random" and random["pdm_closed_cls_nr"] >= 85.0
    assert random["types"].keys() == hard["types"].keys()  # the same types
    assert random["generator"] == hard["generator"]  # from the same held-out scenes


def test_the_paper_grids_test_on_the_shipped_hard_split():
    for name in ("table1", "ablation_filters", "ablation_ns_tau", "ablation_sampling", "beyond_paper"):
        grid = load_grid(ROOT / "examples" / "experiments" / f"{name}.yaml")
        assert grid.test_set == {"split": "../splits/procedural_hard.yaml"}, name
