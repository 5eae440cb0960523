"""One policy for bad files in every command that reads many: a file whose name claims a known format but cannot
be read is a failure naming the file and why (never "no known format"); ``--on-error skip`` reads the rest, lists
every failed file at the end and exits 1; ``--on-error fail`` stops at once, naming the file."""

from __future__ import annotations

import gzip
import shutil

import numpy as np
import pytest
from cr_xml import obstacle, scenario, state

from surround_aug.cli import main
from surround_aug.errors import DataFormatError
from surround_aug.io.load import LoadReport, load_scenes, scan


def _good(folder, name, x0):
    states = [state(t, x0 + t * 1.0, 0.0, 0.0, 10.0) for t in range(110)]  # 10 m/s for 11 s
    xml = scenario(obstacles=obstacle(7, "car", states)).replace('benchmarkID="TEST_1_T-1"', f'benchmarkID="{name}-1"')
    (folder / name).write_text(xml)


@pytest.fixture
def folder(tmp_path):
    """Two good CommonRoad files and one of each kind of bad file."""
    _good(tmp_path, "a.xml", 0.0)
    _good(tmp_path, "b.xml", 5.0)
    (tmp_path / "truncated.xml.gz").write_bytes(gzip.compress((tmp_path / "a.xml").read_bytes())[:40])
    (tmp_path / "empty.xml.gz").write_bytes(b"")
    (tmp_path / "not_sqlite.db").write_text("junk")
    np.save(tmp_path / "x.npy", np.zeros(3))
    shutil.move(tmp_path / "x.npy", tmp_path / "renamed.scene.npz")
    (tmp_path / "junk.gpkg").write_text("junk")
    (tmp_path / "scenario_abc.parquet").write_bytes(b"PAR1")  # an AV2 scenario without its map JSON
    (tmp_path / "notes.txt").write_text("not data")
    return tmp_path


BAD = {
    "truncated.xml.gz": "element 'gzip': cannot decompress",
    "empty.xml.gz": "element 'xml'",
    "not_sqlite.db": "not an SQLite database",
    "renamed.scene.npz": "a single .npy array",
    "junk.gpkg": "not a GeoPackage",
    "scenario_abc.parquet": "without its map log_map_archive_abc.json",
}


def test_known_extensions_that_cannot_be_read_are_failures_not_unknown(folder):
    found = scan([folder])
    assert [p.name for p in found.unknown] == ["notes.txt"]
    broken = {p.name: why for p, why in found.broken}
    assert set(broken) == set(BAD) - {"renamed.scene.npz"}  # the cache suffix is decisive: its reader fails
    report = LoadReport()
    scenes = list(load_scenes([folder], "skip", report))
    assert sorted(s.scene_id.split("-")[0] for s in scenes) == ["a.xml", "b.xml"]
    failed = {p.name: why for p, why in report.failed}
    assert set(failed) == set(BAD) and all(BAD[name] in why for name, why in failed.items()), failed
    assert report.read == 2 and not report.ok and "notes.txt" in str(report.unknown)
    with pytest.raises(DataFormatError, match="and 4 more bad file"):
        list(load_scenes([folder]))  # fail: before any scene
    with pytest.raises(ValueError, match="on_error"):
        list(load_scenes([folder], "ignore"))


@pytest.mark.parametrize("command", ["inspect", "select"])
def test_skip_prints_every_good_scene_lists_each_bad_file_and_exits_1(folder, command, capsys):
    args = [command, str(folder)] + (["--stride", "10"] if command == "select" else [])
    assert main(args + ["--on-error", "skip"]) == 1
    out, err = capsys.readouterr()
    if command == "inspect":  # (select finds no sample in these two 11 s scenes without an expert)
        assert "a.xml-1" in out and "b.xml-1" in out and "2 scenes" in out
    for name, why in BAD.items():
        assert f"failed: {folder / name}: " in err and why in err, (name, err)
    assert main(args + ["--on-error", "fail"]) == 1
    out, err = capsys.readouterr()
    assert "a.xml-1" not in out and err.startswith(f"surround-aug {command}: error: file '{folder}")


def test_a_good_folder_exits_0_and_a_missing_path_is_one_line(tmp_path, capsys):
    _good(tmp_path, "a.xml", 0.0)
    assert main(["inspect", str(tmp_path)]) == 0
    capsys.readouterr()
    assert main(["inspect", str(tmp_path / "nowhere")]) == 2
    assert capsys.readouterr().err.strip().endswith("does not exist")


def test_fit_stops_before_training_naming_the_bad_file(folder):
    from planners.datamodule import DrivingDataModule

    data = DrivingDataModule(source="commonroad", paths=[str(folder)])
    with pytest.raises(DataFormatError, match=r"file '.*', element 'file'"):
        data.split_scenes()
