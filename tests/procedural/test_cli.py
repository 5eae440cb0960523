"""``surround-aug generate`` writes the cache and prints a summary."""

from __future__ import annotations

from surround_aug.cli import main
from surround_aug.io.procedural import ProceduralConfig, generate_scene
from surround_aug.io.scene_cache import read_scene


def test_generate_command_writes_scenes(tmp_path, capsys):
    out = tmp_path / "cache"
    assert (
        main(
            [
                "generate",
                "--out",
                str(out),
                "-n",
                "3",
                "--seed",
                "4",
                "--kinds",
                "straight,tjunction",
                "--duration",
                "12",
                "--noise",
            ]
        )
        == 0
    )
    files = sorted(out.glob("*.scene.npz"))
    assert len(files) == 3
    text = capsys.readouterr().out
    assert "wrote 3 scenes" in text and "noise on" in text and "121 steps" in text
    scene = read_scene(files[0])
    assert scene.tags[0] in ("straight", "tjunction")
    config = ProceduralConfig(noise=ProceduralConfig().noise.sensor_like()).with_kinds(("straight", "tjunction"))
    ids = {generate_scene(4, i, config).scene_id for i in range(3)}
    assert {read_scene(f).scene_id for f in files} == ids


def test_generate_command_rejects_unknown_kinds(tmp_path, cli_error):
    assert "kinds" in cli_error(["generate", "--out", str(tmp_path), "-n", "1", "--kinds", "roundabout"])


def test_version(capsys):
    from surround_aug import __version__

    assert main(["--version"]) == 0
    assert capsys.readouterr().out.strip() == f"surround-aug {__version__}"
