"""render_episode writes PNG panels and GIF animations."""

from __future__ import annotations

import numpy as np
import pytest

from planners.metrics.episode import episode_from_path
from planners.render import default_frames, render_episode
from surround_aug.datatypes.builders import straight_road, tracks_from_positions

DT = 0.1


def _episode():
    n = 130
    path = np.stack([10.0 * DT * np.arange(n), np.zeros(n), np.zeros(n)], -1)
    car = tracks_from_positions(np.stack([np.full(n, 60.0), np.zeros(n)], -1)[None], DT)
    plans = np.repeat(path[:, None, :], 5, 1) + np.arange(5)[None, :, None] * np.array([1.0, 0.0, 0.0])
    return episode_from_path(path, DT, straight_road(2), agents=car, planned=plans, scenario_id="demo")


def test_png_and_gif(tmp_path):
    ep = _episode()
    assert default_frames(ep) == [0, 40, 80, 120]
    png = render_episode(ep, tmp_path / "ep.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    gif = render_episode(ep, tmp_path / "ep.gif", frames=[0, 1, 2])
    assert gif.read_bytes()[:6] in (b"GIF89a", b"GIF87a")
    with pytest.raises(ValueError, match="demo"):
        render_episode(ep, tmp_path / "x.png", frames=[500])
