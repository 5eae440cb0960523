"""The per-scene pool of eligible vehicles (paper Eq. 1)."""

from __future__ import annotations

from typing import Literal

import numpy as np

from surround_aug.datatypes.enums import AgentType
from surround_aug.datatypes.sample import Sample


def observed_steps(sample: Sample, observed: Literal["history", "window"]) -> slice:
    """Steps of the sample over which Eq. 1 is checked: the history ``[0, T_H)`` or the whole window."""
    if observed == "history":
        return slice(0, sample.window.history_steps)
    if observed == "window":
        return slice(0, sample.tracks.num_steps)
    raise ValueError(f"observed must be 'history' or 'window', got {observed!r}")


def eligible_mask(
    sample: Sample,
    *,
    radius: float = 50.0,
    observed: Literal["history", "window"] = "window",
    drivable_tolerance: float = 0.5,
) -> np.ndarray:
    """``(A,)`` bool over the sample's rows: the vehicles of Eq. 1.

    A row is eligible when it is a vehicle (``AgentType.VEHICLE``), not the expert
    (``sample.expert_row``), and at every step of ``observed`` (the history or the whole
    window) it is valid, within ``radius`` (m) of the expert, and on the drivable area
    (``sample.map.drivable_mask(points, drivable_tolerance)``). The "window" default also
    guarantees the future a selected vehicle is trained to imitate is fully logged.
    """
    if sample.expert_row < 0:
        raise ValueError(
            f"scene '{sample.provenance.scene_id}', step {sample.provenance.current_step}: "
            "the sample has no expert row, so Eq. 1 (distance to the expert) is undefined"
        )
    if not radius > 0:
        raise ValueError(f"radius must be > 0 m, got {radius}")
    steps = observed_steps(sample, observed)
    tr = sample.tracks
    valid = tr.valid[:, steps]
    pos = tr.position[:, steps]
    mask = (tr.agent_type == AgentType.VEHICLE) & valid.all(axis=1)
    mask[sample.expert_row] = False
    if not valid[sample.expert_row].all():
        raise ValueError(
            f"scene '{sample.provenance.scene_id}', step {sample.provenance.current_step}: "
            f"the expert is not observed at every step of the {observed}"
        )
    rows = np.flatnonzero(mask)
    near = (np.linalg.norm(pos[rows] - pos[sample.expert_row][None], axis=-1) <= radius).all(axis=1)
    rows = rows[near]
    if len(rows):
        on_road = sample.map.drivable_mask(pos[rows], drivable_tolerance).all(axis=1)
        rows = rows[on_road]
    out = np.zeros(tr.num_agents, bool)
    out[rows] = True
    return out
