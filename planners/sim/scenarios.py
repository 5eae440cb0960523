"""Closed-loop scenarios: where a simulation starts in a logged scene, and their batched log tensors.

A scenario is ``(scene, start step, expert row, horizon)``. The ego starts from the expert's logged state (its box
centre moved back ``rear_to_center`` along the heading to the rear axle; the ego box is always the Pacifica's) and
the expert's logged history. Every other agent is replayed from the log (non-reactive). The horizon is clipped to
the recording and to the expert's contiguous observed span, so short logs (NGSIM, about 7 s) give short scenarios,
which the batch masks.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import torch

from planners.sim.state import PACIFICA, SimState, VehicleParameters
from surround_aug.datatypes import AgentTracks, AgentType, Scene, TrafficLight
from surround_aug.errors import SceneValidationError
from surround_aug.route import match_route

#: The simulator's step, s (nuPlan's 10 Hz); scenes must be recorded at this rate.
SIM_DT = 0.1
#: Steps of ego history given to the planner (2 s incl. the current step, nuPlan's buffer).
HISTORY_STEPS = 21
#: Steps of logged expert future kept for log replay (8 s), extrapolated at constant velocity past the log.
EXPERT_FUTURE_STEPS = 80


@dataclass(frozen=True, eq=False)
class ClosedLoopScenario:
    """One simulation spec.

    Attributes:
        scene: the logged scene (scene frame).
        start_step: scene step of the initial state.
        expert_row: row of the expert (the vehicle the ego replaces) in ``scene.tracks``.
        horizon_s: requested length, s (None: the rollout's ``horizon_s``); clipped to the log.
        scenario_type: from the scenario tagger, or ``"unknown"``.
    """

    scene: Scene
    start_step: int
    expert_row: int
    horizon_s: float | None = None
    scenario_type: str = "unknown"

    def __post_init__(self) -> None:
        sid, file = self.scene.scene_id, self.scene.source_file or None
        if abs(self.scene.dt - SIM_DT) > 1e-6:
            raise SceneValidationError(
                sid, "dt", f"closed-loop simulation runs at {SIM_DT} s, the scene has {self.scene.dt} s", file
            )
        if not 0 <= self.expert_row < self.scene.num_agents:
            raise SceneValidationError(sid, "expert_index", f"expert row {self.expert_row} is not an agent row", file)
        if not 0 <= self.start_step < self.scene.num_steps - 1:
            raise SceneValidationError(
                sid,
                "timestamps",
                f"start step {self.start_step} leaves no step to simulate (T={self.scene.num_steps})",
                file,
            )
        if not self.scene.tracks.valid[self.expert_row, self.start_step]:
            raise SceneValidationError(
                sid,
                "tracks.valid",
                f"expert row {self.expert_row} is not observed at start step {self.start_step}",
                file,
            )

    @classmethod
    def from_scene(
        cls,
        scene: Scene,
        start_step: int | None = None,
        expert_row: int | None = None,
        horizon_s: float | None = None,
        scenario_type: str = "unknown",
    ) -> ClosedLoopScenario:
        """Defaults: start at step ``HISTORY_STEPS - 1`` (a full 2 s history), or 0 for logs shorter than 3 s;
        the expert is the recorded one, else the vehicle observed at the start step nearest the scene origin
        (where CommonRoad NGSIM's removed ego started)."""
        if start_step is None:
            start_step = HISTORY_STEPS - 1 if scene.num_steps > HISTORY_STEPS + 10 else 0
        if expert_row is None:
            expert_row = scene.expert_index
            if expert_row < 0:
                cand = scene.tracks.valid[:, start_step] & (scene.tracks.agent_type == AgentType.VEHICLE)
                if not cand.any():
                    raise SceneValidationError(
                        scene.scene_id,
                        "tracks",
                        f"no vehicle observed at step {start_step} to act as the ego",
                        scene.source_file or None,
                    )
                dist = np.linalg.norm(scene.tracks.position[:, start_step], axis=-1)
                expert_row = int(np.argmin(np.where(cand, dist, np.inf)))
        return cls(scene, int(start_step), int(expert_row), horizon_s, scenario_type)

    @property
    def scenario_id(self) -> str:
        return f"{self.scene.scene_id}@{self.start_step}"

    def expert_last_step(self) -> int:
        """Last scene step of the expert's contiguous observed run from the start step."""
        valid = self.scene.tracks.valid[self.expert_row, self.start_step :]
        gaps = np.flatnonzero(~valid)
        return self.start_step + (int(gaps[0]) - 1 if len(gaps) else len(valid) - 1)

    def num_steps(self, horizon_s: float) -> int:
        """Simulated steps: ``horizon_s`` (or the scenario's own) clipped to the log and the expert's span."""
        h = self.horizon_s if self.horizon_s is not None else horizon_s
        return max(min(int(round(h / SIM_DT)), self.expert_last_step() - self.start_step), 0)


def expert_states(tracks: AgentTracks, row: int, dt: float, vehicle: VehicleParameters = PACIFICA) -> np.ndarray:
    """``(T, 7)`` rear-axle states (:data:`~planners.sim.state.STATE_COLUMNS`) of one logged track.

    Rear axle = centre - ``rear_to_center`` along the heading; speed = velocity along the heading; acceleration by
    central differences of that speed; yaw rate by differences of the unwrapped heading; steering from the yaw rate
    (``atan(yaw_rate L / v)``, 0 below 0.2 m/s, clipped to the steering limit). Invalid steps are NaN.
    """
    pos, h, vel, valid = tracks.position[row], tracks.heading[row], tracks.velocity[row], tracks.valid[row]
    c, s = np.cos(h), np.sin(h)
    speed = vel[:, 0] * c + vel[:, 1] * s
    t = len(h)
    accel = np.gradient(speed, dt) if t > 1 else np.zeros(t)
    yaw_rate = np.gradient(np.unwrap(h), dt) if t > 1 else np.zeros(t)
    with np.errstate(divide="ignore", invalid="ignore"):
        steer = np.arctan(yaw_rate * vehicle.wheel_base / np.abs(speed))
    steer = np.where(np.abs(speed) < 0.2, 0.0, np.clip(steer, -vehicle.max_steering, vehicle.max_steering))
    out = np.stack(
        [
            pos[:, 0] - vehicle.rear_to_center * c,
            pos[:, 1] - vehicle.rear_to_center * s,
            h,
            speed,
            accel,
            steer,
            yaw_rate,
        ],
        -1,
    )
    out[~valid] = np.nan
    return out


def _extrapolate(poses: np.ndarray, speed: float, count: int, dt: float) -> np.ndarray:
    """``count`` rear-axle poses continuing ``poses[-1]`` at constant ``speed`` along its heading."""
    last = poses[-1]
    d = speed * dt * np.arange(1, count + 1)
    return np.stack([last[0] + d * np.cos(last[2]), last[1] + d * np.sin(last[2]), np.full(count, last[2])], -1)


@dataclass(frozen=True, eq=False)
class ScenarioBatch:
    """``B`` scenarios in lock-step, with padded log tensors. Sim step ``k`` is scene step ``start + k``.

    Attributes:
        scenarios: the ``B`` specs.
        num_steps: ``(B,)`` int64 simulated steps of each (the episode has ``num_steps + 1`` states).
        max_steps: ``max(num_steps)``; the batch runs this many steps, ended scenarios are masked.
        initial_state: ``(B,)`` the expert's logged state at the start step.
        initial_history: ``(B, HISTORY_STEPS, 7)`` float64 logged rear-axle states up to the start step (NaN rows
            where not logged), oldest first.
        expert_plan: ``(B, max_steps + 1 + EXPERT_FUTURE_STEPS, 3)`` float64 logged expert rear-axle poses from the
            start step, extrapolated at constant velocity past its observed span.
        agent_position: ``(B, A, max_steps + 1, 2)`` float64, m, replayed agents' box centres (A = most agents).
        agent_heading: ``(B, A, max_steps + 1)`` float64, rad.
        agent_velocity: ``(B, A, max_steps + 1, 2)`` float64, m/s.
        agent_size: ``(B, A, max_steps + 1, 2)`` float64, m (length, width).
        agent_valid: ``(B, A, max_steps + 1)`` bool, False for padding and past each scenario's end.
        agent_type: ``(B, A)`` int64 AgentType (-1 padding).
        agent_rows: per scenario, ``(A_b,)`` scene rows of the replayed agents (every agent but the expert).
        route_lanes: per scenario, ``(R,)`` int64 route of the expert (recorded, or map-matched from its log).
        dt: s.
    """

    scenarios: tuple[ClosedLoopScenario, ...]
    num_steps: torch.Tensor
    max_steps: int
    initial_state: SimState
    initial_history: torch.Tensor
    expert_plan: torch.Tensor
    agent_position: torch.Tensor
    agent_heading: torch.Tensor
    agent_velocity: torch.Tensor
    agent_size: torch.Tensor
    agent_valid: torch.Tensor
    agent_type: torch.Tensor
    agent_rows: tuple[np.ndarray, ...]
    route_lanes: tuple[np.ndarray, ...]
    dt: float = SIM_DT

    @property
    def batch_size(self) -> int:
        return len(self.scenarios)

    @property
    def device(self) -> torch.device:
        return self.num_steps.device

    def log_steps(self, step: int) -> np.ndarray:
        """``(B,)`` scene step of each scenario at sim step ``step`` (held at each scenario's last step)."""
        n = self.num_steps.cpu().numpy()
        return np.asarray([s.start_step for s in self.scenarios]) + np.minimum(step, n)


def build_batch(
    scenarios: Sequence[ClosedLoopScenario | Scene],
    horizon_s: float = 15.0,
    device: str | torch.device = "cpu",
    vehicle: VehicleParameters = PACIFICA,
) -> ScenarioBatch:
    """Stack scenarios (Scenes become :meth:`ClosedLoopScenario.from_scene`) into one :class:`ScenarioBatch`."""
    specs = tuple(s if isinstance(s, ClosedLoopScenario) else ClosedLoopScenario.from_scene(s) for s in scenarios)
    if not specs:
        raise ValueError("build_batch needs at least one scenario")
    steps = np.asarray([s.num_steps(horizon_s) for s in specs], np.int64)
    empty = np.flatnonzero(steps < 1)
    if len(empty):
        s = specs[empty[0]]
        raise SceneValidationError(
            s.scene.scene_id,
            "tracks.valid",
            f"expert row {s.expert_row} is observed only at start step {s.start_step}",
            s.scene.source_file or None,
        )
    t_max = int(steps.max())
    rows = tuple(np.setdiff1d(np.arange(s.scene.num_agents), [s.expert_row]) for s in specs)
    a_max = max(1, max(len(r) for r in rows))
    b = len(specs)
    pos = np.zeros((b, a_max, t_max + 1, 2))
    head = np.zeros((b, a_max, t_max + 1))
    vel = np.zeros((b, a_max, t_max + 1, 2))
    size = np.ones((b, a_max, t_max + 1, 2))
    valid = np.zeros((b, a_max, t_max + 1), bool)
    atype = np.full((b, a_max), -1, np.int64)
    init = np.zeros((b, 7))
    hist = np.full((b, HISTORY_STEPS, 7), np.nan)
    plan = np.zeros((b, t_max + 1 + EXPERT_FUTURE_STEPS, 3))
    routes = []
    for i, (spec, r, n) in enumerate(zip(specs, rows, steps, strict=True)):
        scene, k0 = spec.scene, spec.start_step
        tr = scene.tracks
        cols = slice(k0, k0 + n + 1)
        na = len(r)
        pos[i, :na, : n + 1] = tr.position[r, cols]
        head[i, :na, : n + 1] = tr.heading[r, cols]
        vel[i, :na, : n + 1] = tr.velocity[r, cols]
        size[i, :na, : n + 1] = tr.size[r, cols]
        valid[i, :na, : n + 1] = tr.valid[r, cols]
        atype[i, :na] = tr.agent_type[r]
        states = expert_states(tr, spec.expert_row, scene.dt, vehicle)
        init[i] = states[k0]
        lo = max(0, k0 - HISTORY_STEPS + 1)
        hist[i, HISTORY_STEPS - (k0 + 1 - lo) :] = states[lo : k0 + 1]
        last = spec.expert_last_step()
        logged = states[k0 : last + 1, :3]
        extra = t_max + 1 + EXPERT_FUTURE_STEPS - len(logged)
        if extra > 0:
            logged = np.concatenate([logged, _extrapolate(logged, float(states[last, 3]), extra, scene.dt)])
        plan[i] = logged[: t_max + 1 + EXPERT_FUTURE_STEPS]
        if spec.expert_row == scene.expert_index and len(scene.route_lanes):
            routes.append(scene.route_lanes)
        else:
            routes.append(
                match_route(
                    scene.map, tr.position[spec.expert_row, k0 : last + 1], tr.heading[spec.expert_row, k0 : last + 1]
                )
            )

    def t(x, dtype=torch.float64):
        return torch.as_tensor(x, dtype=dtype, device=device)

    return ScenarioBatch(
        scenarios=specs,
        num_steps=t(steps, torch.int64),
        max_steps=t_max,
        initial_state=SimState.from_tensor(t(init)),
        initial_history=t(hist),
        expert_plan=t(plan),
        agent_position=t(pos),
        agent_heading=t(head),
        agent_velocity=t(vel),
        agent_size=t(size),
        agent_valid=t(valid, torch.bool),
        agent_type=t(atype, torch.int64),
        agent_rows=rows,
        route_lanes=tuple(routes),
    )


def unknown_lights(num_lanes: int, num_steps: int) -> np.ndarray:
    """``(L, T)`` int8 all UNKNOWN (the unseen future of an observation)."""
    return np.full((num_lanes, num_steps), TrafficLight.UNKNOWN, np.int8)
