"""The hand-built scene shared by the eligibility, candidate and command tests."""

from __future__ import annotations

import numpy as np

from surround_aug.datatypes import AgentType
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions

DT = 0.1
N = 31  # steps: a 21-step history and a 10-step future, current step 20
T = np.arange(N) * DT


def _line(x0: float, y: float, speed: float) -> np.ndarray:
    return np.stack([x0 + speed * T, np.full(N, y)], -1)


def build_hand_scene(scene_id: str = "hand"):
    """Row 0 expert; 1 eligible; 2 leaves the radius once; 3 invalid once in the future; 4 parked off road;
    5 pedestrian; 6 invalid once in the history; 7 tailgates the expert; 8 stopped in lane."""
    pos = np.stack(
        [
            _line(0.0, 0.0, 10.0),
            _line(10.0, 3.5, 10.0),
            _line(-20.0, 3.5, 10.0),
            _line(20.0, 3.5, 10.0),
            _line(5.0, 25.0, 0.0),
            _line(15.0, 5.5, 1.0),
            _line(30.0, 3.5, 10.0),
            _line(-7.8, 0.0, 10.0),
            _line(40.0, 0.0, 0.0),
        ]
    )
    pos[2, 7, 0] = -60.0  # 60 m behind the expert at step 7 only
    valid = np.ones(pos.shape[:2], bool)
    valid[3, 25] = False
    valid[6, 4] = False
    heading = np.zeros(pos.shape[:2])
    heading[1, 10:12] = [0.1, -0.05]  # h = 0.1 + 0.15 + 0.05 = 0.3 over the history
    tracks = tracks_from_positions(pos, DT, valid=valid, heading=heading)
    vel = tracks.velocity.copy()
    vel[7] = [20.0, 0.0]  # reported speed 20 m/s, 3 m gap to the expert at 10 m/s: ttc 0.3 s every step
    agent_type = np.full(len(pos), AgentType.VEHICLE, np.int8)
    agent_type[5] = AgentType.PEDESTRIAN
    tracks = tracks.replace(velocity=vel, agent_type=agent_type)
    return scene_from_tracks(
        tracks, straight_road(2, length=400.0, x0=-100.0), dt=DT, expert_index=0, scene_id=scene_id
    )
