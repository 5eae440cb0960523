"""Render a closed-loop episode in the style of the paper's Fig. 5: lanes, crosswalks, boxes, plan, driven path.

Every panel has a 10 m scale bar; the figure a legend (ego, agents by type, static objects, expert, driven path,
plan, at-fault collisions) and a title with the scenario id, its type and its CLS-NR when given. The plan is drawn
above the driven path (dashed, with a marker every second), so the two stay apart where they overlap."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Patch  # noqa: E402

from planners.metrics.episode import ClosedLoopEpisode  # noqa: E402
from planners.metrics.functional import ego_at_fault_collisions  # noqa: E402
from surround_aug.datatypes import AgentType  # noqa: E402
from surround_aug.geometry.boxes import box_corners  # noqa: E402

#: Fig. 5 shows t = 0, 4, 8, 12 s.
DEFAULT_FRAME_TIMES = (0.0, 4.0, 8.0, 12.0)
AGENT_COLORS = {AgentType.VEHICLE: "#4c72b0", AgentType.PEDESTRIAN: "#dd8452", AgentType.BICYCLE: "#55a868"}
EGO_COLOR, PLAN_COLOR, DRIVEN_COLOR, EXPERT_COLOR, STATIC_COLOR = "#c44e52", "#8172b2", "#c44e52", "#aaaaaa", "#999999"
#: Length of every panel's scale bar, m.
SCALE_BAR_M = 10.0


def legend_handles() -> list:
    """The figure legend's entries, one per thing a panel draws."""
    boxes = [Patch(facecolor=EGO_COLOR, edgecolor="k", label="ego")]
    boxes += [Patch(facecolor=c, edgecolor="k", label=t.name.lower()) for t, c in AGENT_COLORS.items()]
    boxes.append(Patch(facecolor=STATIC_COLOR, edgecolor="k", label="static object"))
    lines = [
        Line2D([], [], color=EXPERT_COLOR, lw=1.0, ls=":", label="expert (logged)"),
        Line2D([], [], color=DRIVEN_COLOR, lw=1.5, label="driven"),
        Line2D([], [], color=PLAN_COLOR, lw=2.0, ls="--", marker="o", markersize=3, label="plan"),
        Line2D([], [], color="red", marker="x", lw=0, markersize=8, label="at-fault collision"),
    ]
    return boxes + lines


def _scale_bar(ax, cx: float, cy: float, radius: float) -> None:
    """A ``SCALE_BAR_M`` bar in the panel's lower left corner (data coordinates, so it is true to scale)."""
    x0, y0 = cx - 0.9 * radius, cy - 0.9 * radius
    ax.plot([x0, x0 + SCALE_BAR_M], [y0, y0], color="k", lw=2.5, solid_capstyle="butt", zorder=7)
    ax.text(x0 + SCALE_BAR_M / 2, y0 + 0.03 * radius, f"{SCALE_BAR_M:g} m", ha="center", va="bottom", fontsize=8)


def default_frames(episode: ClosedLoopEpisode) -> list[int]:
    """Steps at 0, 4, 8, 12 s that exist in the episode."""
    steps = [int(round(t / episode.dt)) for t in DEFAULT_FRAME_TIMES]
    return [s for s in steps if s < episode.num_steps] or [0]


def _draw(ax, episode: ClosedLoopEpisode, step: int, collision_steps: np.ndarray, radius: float) -> None:
    m = episode.map
    ax.clear()
    ax.add_collection(LineCollection(list(m.left_boundaries) + list(m.right_boundaries), colors="#bbbbbb", lw=0.8))
    ax.add_collection(LineCollection(list(m.centerlines), colors="#dddddd", lw=0.6, linestyles="dashed"))
    if len(m.crosswalks):
        ax.add_collection(PolyCollection(list(m.crosswalks), facecolors="#f0e0a0", edgecolors="none", alpha=0.6))
    ag = episode.agents
    live = ag.valid[:, step]
    size = ag.size[live, step]
    corners = box_corners(ag.position[live, step], ag.heading[live, step], size[:, 0], size[:, 1])
    colors = [AGENT_COLORS.get(int(t), "#888888") for t in ag.agent_type[live]]
    ax.add_collection(PolyCollection(list(corners), facecolors=colors, edgecolors="k", lw=0.5, alpha=0.8))
    so = episode.static_objects
    if len(so):
        sc = box_corners(so.position, so.heading, so.size[:, 0], so.size[:, 1])
        ax.add_collection(PolyCollection(list(sc), facecolors=STATIC_COLOR, edgecolors="k", lw=0.5))
    ax.plot(episode.expert_center[:, 0], episode.expert_center[:, 1], color=EXPERT_COLOR, lw=1.0, ls=":", zorder=2)
    driven = episode.ego_center[: step + 1]
    ax.plot(driven[:, 0], driven[:, 1], color=DRIVEN_COLOR, lw=1.5, zorder=3)
    if episode.planned is not None:
        plan = episode.planned[step]
        every = max(int(round(1.0 / episode.dt)), 1)  # a marker per second of the plan
        ax.plot(
            plan[:, 0],
            plan[:, 1],
            color=PLAN_COLOR,
            lw=2.0,
            ls="--",
            marker="o",
            markersize=3,
            markevery=every,
            zorder=6,
        )
    ego = box_corners(episode.ego_center[step], episode.ego_heading[step], episode.ego_length, episode.ego_width)
    ax.add_collection(PolyCollection([ego], facecolors=EGO_COLOR, edgecolors="k", lw=0.8, zorder=5))
    hit = collision_steps[collision_steps <= step]
    if len(hit):
        ax.scatter(episode.ego_center[hit, 0], episode.ego_center[hit, 1], marker="x", s=80, c="red", zorder=5)
    cx, cy = episode.ego_center[step]
    ax.set_xlim(cx - radius, cx + radius)
    ax.set_ylim(cy - radius, cy + radius)
    _scale_bar(ax, cx, cy, radius)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"t = {step * episode.dt:.0f} s")


def render_title(episode: ClosedLoopEpisode, score: float | None) -> str:
    """``"<scenario id> (<type>), CLS-NR 0.xx"`` (the score left out when None)."""
    title = f"{episode.scenario_id} ({episode.scenario_type})"
    return title if score is None else f"{title}, CLS-NR {score:.2f}"


def render_episode(
    episode: ClosedLoopEpisode,
    path: str | Path,
    frames: Sequence[int] | None = None,
    radius: float = 40.0,
    score: float | None = None,
) -> Path:
    """Draw ``frames`` (steps; default t = 0, 4, 8, 12 s) to ``path``: a row of panels (``.png``) or an
    animation of every step in ``frames`` (``.gif``). At-fault collisions are marked with red crosses; ``score``
    (the scenario's CLS-NR) goes into the title."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames = list(frames) if frames is not None else default_frames(episode)
    bad = [f for f in frames if not 0 <= f < episode.num_steps]
    if bad:
        raise ValueError(f"scenario {episode.scenario_id}: frames {bad} outside its {episode.num_steps} steps")
    col = ego_at_fault_collisions(episode)
    at_fault_steps = col.step[col.at_fault]
    if path.suffix.lower() == ".gif":
        fig, ax = plt.subplots(figsize=(5, 5.8))
        fig.suptitle(render_title(episode, score), fontsize=9)
        fig.legend(handles=legend_handles(), loc="lower center", ncol=5, fontsize=6, frameon=False)
        fig.subplots_adjust(bottom=0.16)
        anim = FuncAnimation(fig, lambda k: _draw(ax, episode, frames[k], at_fault_steps, radius), frames=len(frames))
        anim.save(path, writer=PillowWriter(fps=max(int(round(1.0 / episode.dt)), 1)))
    else:
        fig, axes = plt.subplots(1, len(frames), figsize=(4 * len(frames), 4.8), squeeze=False)
        for ax, f in zip(axes[0], frames, strict=True):
            _draw(ax, episode, f, at_fault_steps, radius)
        fig.suptitle(render_title(episode, score))
        fig.legend(handles=legend_handles(), loc="lower center", ncol=9, fontsize=8, frameon=False)
        fig.tight_layout(rect=(0, 0.07, 1, 1))
        fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
