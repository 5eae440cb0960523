"""Scene: a recorded (or generated) log of tracks on a map, in the scene frame."""

from __future__ import annotations

from dataclasses import MISSING, dataclass, field, fields, replace

import numpy as np

from surround_aug.datatypes.map import MapData
from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.errors import SceneValidationError

#: Relative tolerance between ``dt`` and the timestamps' spacing.
DT_TOLERANCE = 1e-3


@dataclass(frozen=True, eq=False)
class Scene:
    """One log: ``A`` agents over ``T`` steps on a map, validated on construction.

    Attributes:
        scene_id: unique id (for example the CommonRoad benchmark id).
        source: adapter name: ``procedural``, ``commonroad``, ``argoverse2``, ``nuplan``, ...
        dt: step length, s.
        timestamps: ``(T,)`` float64, s.
        tracks: :class:`AgentTracks` ``(A, T)`` in the scene frame.
        map: :class:`MapData` in the scene frame.
        traffic_lights: ``(L, T)`` int8 :class:`~surround_aug.datatypes.enums.TrafficLight` per lane and step.
        expert_index: row of the recorded expert (the logging vehicle), or -1 where the
            source does not record it (CommonRoad NGSIM: see :func:`designate_expert`).
        route_lanes: ``(R,)`` int64 lane indices of the expert's mission route, empty if unknown.
        world_from_scene: ``(3,)`` pose of the scene frame in the source's world frame.
        source_file: the file it was read from ('' for generated scenes).
        tags: scenario tags from the source.
    """

    scene_id: str
    source: str
    dt: float
    timestamps: np.ndarray
    tracks: AgentTracks
    map: MapData
    traffic_lights: np.ndarray
    expert_index: int = -1
    route_lanes: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    world_from_scene: np.ndarray = field(default_factory=lambda: np.zeros(3))
    source_file: str = ""
    tags: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        self.validate()

    @classmethod
    def unvalidated(cls, **values) -> Scene:
        """The scene of these field values without :meth:`validate`: only for arrays already validated as this
        scene, such as a cache file read again unchanged since it was listed
        (:class:`~surround_aug.datasets.CachedSceneDataset`). Defaults and unknown names as the constructor."""
        unknown = set(values) - {f.name for f in fields(cls)}
        if unknown:
            raise TypeError(f"Scene has no field(s) {sorted(unknown)}")
        scene = object.__new__(cls)
        for f in fields(cls):
            if f.name in values:
                value = values[f.name]
            elif f.default is not MISSING:
                value = f.default
            elif f.default_factory is not MISSING:
                value = f.default_factory()
            else:
                raise TypeError(f"Scene needs the field '{f.name}'")
            object.__setattr__(scene, f.name, value)
        return scene

    @property
    def num_steps(self) -> int:
        return self.tracks.num_steps

    @property
    def num_agents(self) -> int:
        return self.tracks.num_agents

    def replace(self, **changes) -> Scene:
        return replace(self, **changes)

    def validate(self) -> None:
        sid, file = self.scene_id, self.source_file or None

        def fail(name: str, msg: str) -> None:
            raise SceneValidationError(sid, name, msg, file)

        self.tracks.validate(sid, file)
        self.map.validate(sid, file)
        t = self.tracks.num_steps
        if not (np.isfinite(self.dt) and self.dt > 0):
            fail("dt", f"must be a positive number of seconds, got {self.dt}")
        if self.timestamps.shape != (t,):
            fail("timestamps", f"shape mismatch: expected ({t},) from tracks, got {self.timestamps.shape}")
        if t > 1:
            steps = np.diff(self.timestamps)
            worst = float(np.abs(steps - self.dt).max())
            if worst > DT_TOLERANCE * self.dt + 1e-9:
                fail(
                    "dt",
                    f"dt={self.dt} s disagrees with the timestamps (spacing from {steps.min():.6g} to "
                    f"{steps.max():.6g} s): check the units (s, not ms or us)",
                )
        if self.traffic_lights.shape != (self.map.num_lanes, t):
            fail(
                "traffic_lights",
                f"shape mismatch: expected (L={self.map.num_lanes}, T={t}), got {self.traffic_lights.shape}",
            )
        if not (-1 <= self.expert_index < self.tracks.num_agents):
            fail("expert_index", f"{self.expert_index} is not a row of the {self.tracks.num_agents} agents")
        if ((self.route_lanes < 0) | (self.route_lanes >= self.map.num_lanes)).any():
            fail("route_lanes", "refers to a lane that does not exist")
