"""Training samples: a window of a scene around a current step, with the ego in row 0."""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from surround_aug.datatypes.map import MapData
from surround_aug.datatypes.tracks import AgentTracks


@dataclass(frozen=True)
class SampleWindow:
    """History and future lengths in steps. PLUTO's default: 21 (2 s incl. current) + 80 (8 s)."""

    history_steps: int = 21
    future_steps: int = 80
    stride: int = 1  # steps between consecutive current steps of one scene

    def __post_init__(self) -> None:
        if self.history_steps < 2 or self.future_steps < 1 or self.stride < 1:
            raise ValueError(f"invalid window {self}: history >= 2, future >= 1 and stride >= 1 are needed")

    @property
    def num_steps(self) -> int:
        return self.history_steps + self.future_steps

    @property
    def current(self) -> int:
        """Index of the current step inside the window."""
        return self.history_steps - 1


@dataclass(frozen=True)
class Provenance:
    """Where a sample comes from. ``probability`` is the selection probability of the ego (1 for experts)."""

    scene_id: str
    current_step: int
    expert_track_id: str
    ego_track_id: str
    probability: float = 1.0
    augmented: bool = False


@dataclass(frozen=True, eq=False)
class Sample:
    """A window of a scene with the ego in row 0.

    Attributes:
        tracks: ``(A, T_w)`` tracks in the sample frame; row 0 is the ego.
        map: the map in the sample frame.
        traffic_lights: ``(L, T_w)`` int8.
        route_lanes: ``(R,)`` int64 lane indices of the ego's route.
        dt: s.
        window: the :class:`SampleWindow`.
        scene_from_sample: ``(3,)`` pose of the sample frame in the scene frame
            (zeros until the sample is reframed).
        expert_row: row of the scene's expert (0 unless the sample is augmented).
        provenance: :class:`Provenance`.
        source: adapter name of the scene.
        tags: scenario tags of the scene.
    """

    tracks: AgentTracks
    map: MapData
    traffic_lights: np.ndarray
    route_lanes: np.ndarray
    dt: float
    window: SampleWindow
    provenance: Provenance
    scene_from_sample: np.ndarray = field(default_factory=lambda: np.zeros(3))
    expert_row: int = 0
    source: str = ""
    tags: tuple[str, ...] = ()

    @property
    def current(self) -> int:
        return self.window.current

    def replace(self, **changes) -> Sample:
        return replace(self, **changes)
