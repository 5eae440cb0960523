"""Render a closed-loop episode in the style of the paper's Fig. 5: lanes, crosswalks, boxes, plan, driven path."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402
from matplotlib.collections import LineCollection, PolyCollection  # noqa: E402

from planners.metrics.episode import ClosedLoopEpisode  # noqa: E402
from planners.metrics.functional import ego_at_fault_collisions  # noqa: E402
from surround_aug.datatypes import AgentType  # noqa: E402
from surround_aug.geometry.boxes import box_corners  # noqa: E402

#: Fig. 5 shows t = 0, 4, 8, 12 s.
DEFAULT_FRAME_TIMES = (0.0, 4.0, 8.0, 12.0)
AGENT_COLORS = {AgentType.VEHICLE: "#4c72b0", AgentType.PEDESTRIAN: "#dd8452", AgentType.BICYCLE: "#55a868"}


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
        ax.add_collection(PolyCollection(list(sc), facecolors="#999999", edgecolors="k", lw=0.5))
    ax.plot(episode.expert_center[:, 0], episode.expert_center[:, 1], color="#aaaaaa", lw=1.0, ls=":", label="expert")
    driven = episode.ego_center[: step + 1]
    ax.plot(driven[:, 0], driven[:, 1], color="#c44e52", lw=1.5, label="driven")
    if episode.planned is not None:
        plan = episode.planned[step]
        ax.plot(plan[:, 0], plan[:, 1], color="#8172b2", lw=1.5, label="plan")
    ego = box_corners(episode.ego_center[step], episode.ego_heading[step], episode.ego_length, episode.ego_width)
    ax.add_collection(PolyCollection([ego], facecolors="#c44e52", edgecolors="k", lw=0.8))
    hit = collision_steps[collision_steps <= step]
    if len(hit):
        ax.scatter(episode.ego_center[hit, 0], episode.ego_center[hit, 1], marker="x", s=80, c="red", zorder=5)
    cx, cy = episode.ego_center[step]
    ax.set_xlim(cx - radius, cx + radius)
    ax.set_ylim(cy - radius, cy + radius)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    ax.set_title(f"t = {step * episode.dt:.0f} s")


def render_episode(
    episode: ClosedLoopEpisode, path: str | Path, frames: Sequence[int] | None = None, radius: float = 40.0
) -> Path:
    """Draw ``frames`` (steps; default t = 0, 4, 8, 12 s) to ``path``: a row of panels (``.png``) or an
    animation of every step in ``frames`` (``.gif``). At-fault collisions are marked with red crosses."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    frames = list(frames) if frames is not None else default_frames(episode)
    bad = [f for f in frames if not 0 <= f < episode.num_steps]
    if bad:
        raise ValueError(f"scenario {episode.scenario_id}: frames {bad} outside its {episode.num_steps} steps")
    col = ego_at_fault_collisions(episode)
    at_fault_steps = col.step[col.at_fault]
    if path.suffix.lower() == ".gif":
        fig, ax = plt.subplots(figsize=(5, 5))
        anim = FuncAnimation(fig, lambda k: _draw(ax, episode, frames[k], at_fault_steps, radius), frames=len(frames))
        anim.save(path, writer=PillowWriter(fps=max(int(round(1.0 / episode.dt)), 1)))
    else:
        fig, axes = plt.subplots(1, len(frames), figsize=(4 * len(frames), 4), squeeze=False)
        for ax, f in zip(axes[0], frames, strict=True):
            _draw(ax, episode, f, at_fault_steps, radius)
        fig.suptitle(f"{episode.scenario_id} ({episode.scenario_type})")
        fig.tight_layout()
        fig.savefig(path, dpi=100)
    plt.close(fig)
    return path
