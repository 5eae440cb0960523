"""Every kind of bad input through the command line, one case each (docs/data.md, "`surround-aug inspect`"): the
exit code, a message that names the file and the field (or the option), no traceback, and, where the rest is read,
nothing else skipped.

Data errors exit 1 (``--on-error fail`` stops at the first; ``skip`` reads the rest and lists each failed file);
user errors exit 2 before any data is read."""

from __future__ import annotations

import gzip
import shutil
from pathlib import Path

import numpy as np
import pytest
import yaml
from cr_xml import obstacle, scenario, state
from test_pluto_cache import _reduce_payload
from test_scene_cache import rich_scene

from surround_aug.cli import main
from surround_aug.io.scene_cache import write_scene


def _car_xml(heading=0.05, orient=None, dt="0.1", swap=False, steps=30, kind="car", extra_state=None, nan_at=None):
    states = []
    for t in range(steps):
        x, y = t * np.cos(heading), t * np.sin(heading)
        x, y = (y, x) if swap else (x, y)
        x = "NaN" if t == nan_at else x
        states.append(state(t, x, y, heading if orient is None else orient, 10.0))
    if extra_state is not None:
        states.append(extra_state)
    return scenario(obstacles=obstacle(7, kind, states), dt=dt)


def _xml(text):
    return lambda d: (d / "s.xml").write_text(text) and d / "s.xml"


def _cache(field, change):
    def build(d):
        path = write_scene(rich_scene("s"), d / "s.scene.npz")
        with np.load(path) as npz:
            arrays = {k: npz[k] for k in npz.files}
        key = next(k for k in arrays if k.endswith(field) and "track" in k)
        arrays[key] = change(arrays[key].copy())
        with open(path, "wb") as fh:
            np.savez(fh, **arrays)
        return path

    return build


def _bytes(name, data):
    def build(d):
        path = d / name
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_bytes(data(d) if callable(data) else data)
        return path

    return build


def _full_cache(d):
    """A good cache file's bytes, written outside the scanned folder."""
    return write_scene(rich_scene("t"), d.parent / "full.scene.npz").read_bytes()


def _npy_as_cache(d):
    np.save(d / "x.npy", np.zeros(3))
    shutil.move(d / "x.npy", d / "s.scene.npz")
    return d / "s.scene.npz"


def _nan_heading(a):
    a[0, 3] = np.nan
    return a


def _degrees(a):
    a[0, :] = 90.0
    return a


def _pickle_gz(module, name, code):
    return lambda d: gzip.compress(_reduce_payload(module, name, code.format(marker=str(d / "pwned"))))


#: id -> (builds the bad file in a folder and returns its path, words the message must hold besides the path)
DATA_CASES = {
    "commonroad NaN position": (_xml(_car_xml(nan_at=3)), ["position"]),
    "commonroad degrees, large": (_xml(_car_xml(1.2, np.degrees(1.2))), ["orientation", "degrees"]),
    "commonroad degrees, small": (_xml(_car_xml(orient=np.degrees(0.05))), ["orientation", "degrees"]),
    "commonroad swapped axes": (_xml(_car_xml(swap=True)), ["orientation", "swapped axes"]),
    "commonroad dt 0.04 on 10 Hz": (_xml(_car_xml(dt="0.04")), ["timeStepSize", "25.00 m/s"]),
    "commonroad dt 100 on 10 Hz": (_xml(_car_xml(dt="100")), ["timeStepSize", "0.01 m/s"]),
    "commonroad unsupported type": (_xml(_car_xml(kind="spaceship")), ["dynamicObstacle 7/type", "spaceship"]),
    "commonroad non-integer time": (
        _xml(_car_xml(extra_state=state(30.5, 30.0, 1.5, 0.05, 10.0))),
        ["time", "30.5 is not a non-negative integer step"],
    ),
    "commonroad two states at one step": (
        _xml(_car_xml(extra_state=state(3, 3.0, 0.15, 0.05, 10.0))),
        ["dynamicObstacle 7/trajectory", "share a time step"],
    ),
    "commonroad no timeStepSize": (_xml(_car_xml().replace('timeStepSize="0.1"', "")), ["timeStepSize"]),
    "commonroad no benchmarkID": (_xml(_car_xml().replace('benchmarkID="TEST_1_T-1"', "")), ["benchmarkID"]),
    "commonroad velocity as text": (
        _xml(_car_xml().replace("<exact>10.0</exact>", "<exact>fast</exact>", 1)),
        ["velocity"],
    ),
    "empty .xml.gz": (_bytes("s.xml.gz", b""), ["xml"]),
    "truncated .xml.gz": (_bytes("s.xml.gz", gzip.compress(_car_xml().encode())[:60]), ["gzip", "cannot decompress"]),
    ".db that is not SQLite": (_bytes("log.db", b"junk"), ["not an SQLite database"]),
    ".gpkg that is not a GeoPackage": (_bytes("map.gpkg", b"junk"), ["not a GeoPackage"]),
    "AV2 parquet without its map": (_bytes("scenario_x1.parquet", b"PAR1"), ["log_map_archive_x1.json"]),
    ".npy renamed .scene.npz": (_npy_as_cache, ["npz", "a single .npy array"]),
    "truncated .scene.npz": (_bytes("t.scene.npz", lambda d: _full_cache(d)[:500]), ["npz"]),
    "cache NaN where valid": (_cache("heading", _nan_heading), ["tracks.heading", "non-finite"]),
    "cache heading in degrees": (_cache("heading", _degrees), ["tracks.heading", "radians"]),
    "cache agent_type 42": (_cache("agent_type", lambda a: np.full_like(a, 42)), ["tracks.agent_type", "code 42"]),
    "cache float agent_type": (_cache("agent_type", lambda a: a.astype(float)), ["tracks.agent_type", "float64"]),
    "cache strings for positions": (_cache("position", lambda a: a.astype(str)), ["tracks.position", "real numbers"]),
    "PLUTO cache os.system gadget": (
        _bytes("log/type/token/feature.gz", _pickle_gz("numpy.lib._npyio_impl", "os.system", "touch {marker}")),
        ["refusing global numpy.lib._npyio_impl.os.system"],
    ),
    "PLUTO cache runstring gadget": (
        _bytes(
            "log/type/token/feature.gz",
            _pickle_gz("numpy.testing._private.utils", "runstring", "open({marker!r}, 'w').close()"),
        ),
        ["refusing global numpy.testing._private.utils.runstring"],
    ),
    "PLUTO cache truncated feature.gz": (_bytes("log/type/token/feature.gz", b"\x1f\x8b\x08\x00junk"), ["gzip"]),
}


@pytest.mark.parametrize("case", list(DATA_CASES))
def test_a_bad_file_fails_naming_itself_and_the_field(tmp_path, capsys, case):
    build, words = DATA_CASES[case]
    data = tmp_path / "data"
    data.mkdir()
    path = build(data)
    assert main(["inspect", str(data), "--on-error", "fail"]) == 1
    err = capsys.readouterr().err.strip()
    assert err.startswith("surround-aug inspect: error: ") and "\n" not in err and "Traceback" not in err, err
    assert str(path) in err and all(w in err for w in words), err
    assert not (data / "pwned").exists()


@pytest.mark.parametrize("case", list(DATA_CASES))
def test_skip_reads_every_other_file_and_lists_the_bad_one(tmp_path, capsys, case):
    build, words = DATA_CASES[case]
    data = tmp_path / "data"
    data.mkdir()
    path = build(data)
    (data / "good.xml").write_text(_car_xml().replace('benchmarkID="TEST_1_T-1"', 'benchmarkID="GOOD"'))
    assert main(["inspect", str(data), "--on-error", "skip"]) == 1
    out, err = capsys.readouterr()
    assert "GOOD" in out and "TOTAL (1 scenes)" in out  # the good file, and only it, was read
    assert "1 file(s) read, 1 failed, 0 of no known format" in err
    assert f"failed: {path}: " in err and all(w in err for w in words), err


def _grid(d, **changes):
    spec = {"name": "g", "axes": {"seed": [0]}, "variants": [{"name": "baseline"}], **changes}
    (d / "g.yaml").write_text(yaml.safe_dump(spec))
    return str(d / "g.yaml")


#: id -> (argv from a folder, words the one-line error must hold); each exits 2 before any data is read.
USER_CASES = {
    "select --selection-radius -5": (
        lambda d: ["select", str(d), "--selection-radius", "-5"],
        "--selection-radius must be > 0 m",
    ),
    "select --history-steps 0": (lambda d: ["select", str(d), "--history-steps", "0"], "--history-steps must be >= 1"),
    "select --stride 0": (lambda d: ["select", str(d), "--stride", "0"], "--stride must be >= 1"),
    "select --d-min -1": (lambda d: ["select", str(d), "--d-min", "-1"], "--d-min must be >= 0 m"),
    "select --n-s -3": (lambda d: ["select", str(d), "--n-s", "-3"], "--n-s must be >= 1"),
    "select --tau 0": (lambda d: ["select", str(d), "--tau", "0"], "--tau must be > 0 or inf"),
    "select unknown filter": (lambda d: ["select", str(d), "--filters", "disp,fast"], "choose from ['comf', 'disp'"),
    "stats --n-s 0": (lambda d: ["stats", str(d), "--out", str(d / "o"), "--n-s", "0"], "--n-s must be >= 1"),
    "inspect a missing path": (lambda d: ["inspect", str(d / "nowhere")], "does not exist"),
    "generate without -n": (lambda d: ["generate", "--out", str(d / "o")], "give -n N or --for-split"),
    "generate -n -1": (lambda d: ["generate", "--out", str(d / "o"), "-n", "-1"], "-n must be >= 0"),
    "generate unknown situation": (
        lambda d: ["generate", "--out", str(d / "o"), "-n", "1", "--situations", "x"],
        "unknown situations",
    ),
    "generate unknown driver type": (
        lambda d: ["generate", "--out", str(d / "o"), "-n", "1", "--driver-types", "x"],
        "unknown driver types",
    ),
    "generate bad shoulder": (
        lambda d: ["generate", "--out", str(d / "o"), "-n", "1", "--shoulder-width", "-1"],
        "shoulder_width",
    ),
    "experiment axis: for axes:": (
        lambda d: ["experiment", _grid(d, axis={"seed": [0]}), "--out", str(d / "o")],
        "unknown key(s) ['axis']",
    ),
    "experiment augmentation without augment": (
        lambda d: [
            "experiment",
            _grid(d, variants=[{"name": "baseline"}, {"name": "a", "tau": 1.0}]),
            "--out",
            str(d / "o"),
        ],
        "without 'augment: true'",
    ),
    "experiment a setting nothing takes": (
        lambda d: ["experiment", _grid(d, defaults={"max_epoch": 2}), "--out", str(d / "o"), "--list"],
        "cell setting 'max_epoch'",
    ),
    "experiment --only an unknown cell": (
        lambda d: ["experiment", _grid(d), "--out", str(d / "o"), "--only", "x"],
        "--only names no cell",
    ),
}


@pytest.mark.parametrize("case", list(USER_CASES))
def test_a_user_error_is_one_line_exit_2(tmp_path, cli_error, case):
    argv, words = USER_CASES[case]
    err = cli_error(argv(tmp_path))
    assert words in err, err
    assert not (tmp_path / "o").exists()


def _fit(*args: str) -> tuple[int, str]:
    """``surround-aug fit ARGS`` in its own process (Lightning's loggers keep the streams they first saw)."""
    import os
    import subprocess
    import sys

    root = str(Path(__file__).resolve().parents[2])  # this checkout's code
    proc = subprocess.run(
        [sys.executable, "-m", "surround_aug.cli", "fit", *args],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": root},
    )
    return proc.returncode, proc.stderr


FIT_CASES = {
    "fit with a file source and no paths": (
        lambda d: ["--data.source", "commonroad"],
        2,
        "source 'commonroad' needs paths",
    ),
    "fit with a missing data path": (
        lambda d: ["--data.source", "commonroad", "--data.paths", f"[{d / 'nowhere'}]"],
        2,
        "do not exist",
    ),
    "fit on a folder with a bad file": (
        lambda d: ["--data.source", "commonroad", "--data.paths", f"[{d}]"],
        1,
        "bad.xml.gz",
    ),
}


@pytest.mark.parametrize("case", list(FIT_CASES))
def test_fit_refuses_bad_data_settings_in_one_line_before_training(tmp_path, case):
    argv, code, words = FIT_CASES[case]
    (tmp_path / "good.xml").write_text(_car_xml())
    (tmp_path / "bad.xml.gz").write_bytes(b"")
    rc, err = _fit(*argv(tmp_path), "--trainer.max_epochs", "1", "--trainer.default_root_dir", str(tmp_path / "runs"))
    last = err.strip().splitlines()[-1]
    assert rc == code and last.startswith("surround-aug fit: error: ") and words in last, err
    assert "Traceback" not in err and not list((tmp_path / "runs").rglob("*.ckpt"))


def test_curate_hard_fails_on_a_bad_file_by_default_and_skips_it_when_asked(tmp_path, capsys):
    from surround_aug.io.procedural import ProceduralConfig, generate_scene

    write_scene(generate_scene(1, 0, ProceduralConfig(duration_s=17.5)), tmp_path / "a.scene.npz")
    (tmp_path / "bad.xml.gz").write_bytes(b"")
    argv = ["curate-hard", str(tmp_path), "--out", str(tmp_path / "split.yaml")]
    assert main(argv) == 1
    assert capsys.readouterr().err.startswith(f"surround-aug curate-hard: error: file '{tmp_path / 'bad.xml.gz'}'")
    assert not (tmp_path / "split.yaml").exists()
    assert main([*argv, "--on-error", "skip"]) == 1  # the split is built from the rest; the bad file is listed
    assert f"failed: {tmp_path / 'bad.xml.gz'}" in capsys.readouterr().err and (tmp_path / "split.yaml").exists()


def test_the_suite_covers_forty_kinds_of_bad_input():
    assert len(DATA_CASES) + len(USER_CASES) + len(FIT_CASES) >= 40
