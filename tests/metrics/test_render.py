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


def test_panels_carry_a_legend_a_true_scale_bar_the_score_and_the_plan_above_the_driven_path(tmp_path, monkeypatch):
    import matplotlib.pyplot as plt

    from planners import render

    figures = []
    monkeypatch.setattr(plt, "close", figures.append)  # keep the figure to look at it
    ep = _episode()
    render_episode(ep, tmp_path / "ep.png", frames=[40], score=0.734)
    fig = figures[0]
    assert fig._suptitle.get_text() == f"demo ({ep.scenario_type}), CLS-NR 0.73"
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"ego", "vehicle", "expert (logged)", "driven", "plan", "at-fault collision"} <= set(labels)
    ax = fig.axes[0]
    bar = [ln for ln in ax.lines if ln.get_color() == "k"][0]
    (x0, x1), _ = bar.get_data()
    assert x1 - x0 == render.SCALE_BAR_M  # data units: metres
    assert any(t.get_text() == "10 m" for t in ax.texts)
    plan = [ln for ln in ax.lines if ln.get_color() == render.PLAN_COLOR][0]
    driven = [ln for ln in ax.lines if ln.get_color() == render.DRIVEN_COLOR and ln.get_linestyle() == "-"][0]
    assert plan.get_zorder() > driven.get_zorder() and plan.get_linestyle() == "--"
    assert render.render_title(ep, None) == f"demo ({ep.scenario_type})"  # no score, no number
