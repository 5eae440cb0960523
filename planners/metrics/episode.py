"""ClosedLoopEpisode: the contract between the closed-loop simulator and the closed-loop metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surround_aug.datatypes import AgentTracks, MapData, StaticObjects

#: Chrysler Pacifica (nuPlan's ego) box length, width and rear-axle-to-centre offset, m.
PACIFICA_LENGTH = 5.176
PACIFICA_WIDTH = 2.297
PACIFICA_REAR_TO_CENTER = 1.461


@dataclass(frozen=True, eq=False)
class ClosedLoopEpisode:
    """One simulated scenario, everything in the scene frame, T = simulated steps incl. the initial one."""

    scenario_id: str
    scenario_type: str  # from the scenario tagger, or "unknown"
    dt: float  # s
    ego_rear_axle: np.ndarray  # (T, 3) float64 [x, y, heading] of the ego's rear axle, m / rad
    ego_velocity: np.ndarray  # (T, 2) float64 rear-axle velocity in the ego's body frame (lon, lat), m/s
    ego_acceleration: np.ndarray  # (T, 2) float64 rear-axle acceleration in the body frame (lon, lat), m/s^2
    ego_steering: np.ndarray  # (T,) rad
    ego_yaw_rate: np.ndarray  # (T,) rad/s
    ego_length: float  # m (box), Pacifica default 5.176
    ego_width: float  # m, Pacifica default 2.297
    ego_rear_to_center: float  # m, Pacifica default 1.461
    agents: AgentTracks  # (A, T) the logged agents replayed (expert excluded), aligned with the sim steps
    static_objects: StaticObjects
    expert_center: np.ndarray  # (T, 2) the logged expert's box centre, m
    expert_heading: np.ndarray  # (T,) rad
    map: MapData
    traffic_lights: np.ndarray  # (L, T) int8
    route_lanes: np.ndarray  # (R,) int64 lane indices of the expert's route
    planned: np.ndarray | None = None  # (T, F, 3) the plan issued at each step, scene frame (for renders), optional

    @property
    def num_steps(self) -> int:
        return int(self.ego_rear_axle.shape[0])

    @property
    def ego_heading(self) -> np.ndarray:
        """``(T,)`` float64, rad, scene frame."""
        return self.ego_rear_axle[:, 2]

    @property
    def ego_center(self) -> np.ndarray:
        """``(T, 2)`` float64, m, scene frame: the box centre, ``ego_rear_to_center`` ahead of the rear axle."""
        h = self.ego_rear_axle[:, 2]
        offset = self.ego_rear_to_center * np.stack([np.cos(h), np.sin(h)], axis=-1)
        return self.ego_rear_axle[:, :2] + offset
