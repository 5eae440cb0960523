"""examples/nuplan_quickstart.sh as a nuPlan user runs it (NUPLAN_DATA_ROOT, NUPLAN_MAPS_ROOT), on two fixture logs
in nuPlan's layout with the maps elsewhere: inspect, stats, fit and the closed-loop test all run. Also the maps
folder from ``NUPLAN_MAPS_ROOT``."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from fixtures import write_gpkg, write_log

from surround_aug.io.nuplan import MAPS_ROOT_ENV, default_maps_root, load_nuplan

SCRIPT = Path(__file__).resolve().parents[2] / "examples" / "nuplan_quickstart.sh"
LOGS = ["2021.06.07.12.54.00_veh-35_01843_02314", "2021.08.17.13.02.11_veh-40_00412_00987"]


@pytest.fixture(scope="module")
def dataset(ngsim_scene, nuplan_fixture, tmp_path_factory) -> tuple[Path, Path]:
    """``(NUPLAN_DATA_ROOT, NUPLAN_MAPS_ROOT)``: two logs under ``<root>/nuplan-v1.1/splits/mini``, the maps in a
    folder of their own (no ``maps`` folder above the logs)."""
    scene, ego, route = ngsim_scene
    base = tmp_path_factory.mktemp("nuplan_user")
    maps = base / "elsewhere" / "nuplan-maps"
    shutil.copytree(nuplan_fixture.maps_root, maps)
    root = base / "dataset"
    mini = root / "nuplan-v1.1" / "splits" / "mini"
    mini.mkdir(parents=True)
    lane_fid, roadblock = write_gpkg(base / "scratch.gpkg", scene)
    for i, log in enumerate(LOGS):
        write_log(mini / f"{log}.db", scene, ego, lane_fid, roadblock, route, token_seed=11 + i)
    return root, maps


def test_the_maps_come_from_nuplan_maps_root(dataset, monkeypatch) -> None:
    root, maps = dataset
    db = next((root / "nuplan-v1.1" / "splits" / "mini").glob("*.db"))
    monkeypatch.delenv(MAPS_ROOT_ENV, raising=False)
    with pytest.raises(FileNotFoundError, match=f"set {MAPS_ROOT_ENV}"):
        default_maps_root(db)
    monkeypatch.setenv(MAPS_ROOT_ENV, str(maps))
    assert default_maps_root(db) == maps
    assert len(list(load_nuplan(db))) == 2  # two tagged scenarios, their map read from there
    monkeypatch.setenv(MAPS_ROOT_ENV, str(root / "missing"))
    with pytest.raises(FileNotFoundError, match=f"{MAPS_ROOT_ENV}=.*missing is not a folder"):
        default_maps_root(db)


@pytest.mark.e2e
def test_the_nuplan_quickstart_runs_on_a_nuplan_layout(dataset, tmp_path) -> None:
    root, maps = dataset
    bin_dir = str(Path(sys.executable).parent)  # the venv's surround-aug
    env = {
        **os.environ,
        "PATH": bin_dir + os.pathsep + os.environ.get("PATH", ""),
        "NUPLAN_DATA_ROOT": str(root),
        "NUPLAN_MAPS_ROOT": str(maps),
        "SMOKE": "1",
        "TEST_SPLIT": str(root / "nuplan-v1.1" / "splits" / "mini"),  # two logs: train and val, no test split
    }
    proc = subprocess.run(["bash", str(SCRIPT)], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, (proc.stdout[-2000:], proc.stderr[-3000:])
    out = proc.stdout
    assert "== closed-loop test" in out and list((tmp_path / "runs" / "nuplan_per_scene").rglob("last.ckpt"))
    assert list((tmp_path / "runs" / "nuplan_quickstart").iterdir())  # the selection figures
    metrics = dict(line.split()[:2] for line in out.splitlines() if line.strip().startswith("test/"))
    assert float(metrics["test/num_scenarios"]) == 4.0  # two tagged scenarios in each log
    assert 0.0 <= float(metrics["test/cls_nr"]) <= 1.0
