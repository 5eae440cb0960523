"""ClosedLoopEpisode: the contract between the closed-loop simulator and the closed-loop metrics."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surround_aug.datatypes import AgentTracks, MapData, StaticObjects, TrafficLight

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


#: Pacifica wheel base, m (for the steering angle implied by a yaw rate).
PACIFICA_WHEEL_BASE = 3.089


def empty_tracks(num_steps: int) -> AgentTracks:
    """No agents over ``num_steps`` steps."""
    t = num_steps
    return AgentTracks(
        position=np.zeros((0, t, 2)),
        heading=np.zeros((0, t)),
        velocity=np.zeros((0, t, 2)),
        size=np.zeros((0, t, 2)),
        valid=np.zeros((0, t), bool),
        agent_type=np.zeros(0, np.int8),
        track_id=np.zeros(0, str),
    )


def episode_from_path(
    rear_axle: np.ndarray,
    dt: float,
    map_data: MapData,
    *,
    agents: AgentTracks | None = None,
    static_objects: StaticObjects | None = None,
    expert_center: np.ndarray | None = None,
    expert_heading: np.ndarray | None = None,
    route_lanes: np.ndarray | None = None,
    acceleration: np.ndarray | None = None,
    scenario_id: str = "episode",
    scenario_type: str = "unknown",
    planned: np.ndarray | None = None,
) -> ClosedLoopEpisode:
    """An episode from the ego's rear-axle poses ``(T, 3)`` (m, rad, scene frame), derivatives by finite differences.

    Body-frame velocity is the rotated gradient of the path; longitudinal acceleration is the gradient of
    the longitudinal speed unless ``acceleration (T, 2)`` is given (lateral 0, as from the kinematic bicycle).
    The expert defaults to the ego itself (log replay); its route defaults to none.
    """
    rear_axle = np.asarray(rear_axle, float)
    t = len(rear_axle)
    heading = np.unwrap(rear_axle[:, 2])
    world_v = np.gradient(rear_axle[:, :2], dt, axis=0) if t > 1 else np.zeros((t, 2))
    c, s = np.cos(heading), np.sin(heading)
    velocity = np.stack([c * world_v[:, 0] + s * world_v[:, 1], -s * world_v[:, 0] + c * world_v[:, 1]], -1)
    if acceleration is None:
        lon_a = np.gradient(velocity[:, 0], dt) if t > 1 else np.zeros(t)
        acceleration = np.stack([lon_a, np.zeros(t)], -1)
    yaw_rate = np.gradient(heading, dt) if t > 1 else np.zeros(t)
    steering = np.arctan2(yaw_rate * PACIFICA_WHEEL_BASE, np.maximum(np.abs(velocity[:, 0]), 1e-6))
    center = rear_axle[:, :2] + PACIFICA_REAR_TO_CENTER * np.stack([c, s], -1)
    return ClosedLoopEpisode(
        scenario_id=scenario_id,
        scenario_type=scenario_type,
        dt=dt,
        ego_rear_axle=rear_axle,
        ego_velocity=velocity,
        ego_acceleration=np.asarray(acceleration, float),
        ego_steering=steering,
        ego_yaw_rate=yaw_rate,
        ego_length=PACIFICA_LENGTH,
        ego_width=PACIFICA_WIDTH,
        ego_rear_to_center=PACIFICA_REAR_TO_CENTER,
        agents=empty_tracks(t) if agents is None else agents,
        static_objects=StaticObjects.empty() if static_objects is None else static_objects,
        expert_center=center if expert_center is None else np.asarray(expert_center, float),
        expert_heading=rear_axle[:, 2] if expert_heading is None else np.asarray(expert_heading, float),
        map=map_data,
        traffic_lights=np.full((map_data.num_lanes, t), TrafficLight.UNKNOWN, np.int8),
        route_lanes=np.zeros(0, np.int64) if route_lanes is None else np.asarray(route_lanes, np.int64),
        planned=planned,
    )
