"""The batched non-reactive closed loop: one policy call per step for all scenarios, LQR + bicycle for the ego.

Policy contract: ``policy(observation: PlannerInput) -> (B, N, 3)`` float64 planned REAR-AXLE poses
``[x, y, heading]`` in the scene frame, pose ``i`` at ``t_now + i * 0.1 s`` (pose 0 = the reference at the current
time, ``N >= 2``; PLUTO-style planners prepend the current pose to their 80 future poses).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import torch

from planners.metrics.episode import ClosedLoopEpisode
from planners.sim.dynamics import bicycle_step
from planners.sim.scenarios import (
    HISTORY_STEPS,
    ClosedLoopScenario,
    ScenarioBatch,
    build_batch,
    unknown_lights,
)
from planners.sim.state import PACIFICA, STATE_COLUMNS, SimState, VehicleParameters
from planners.sim.tracker import DEFAULT_LQR, LQRConfig, lqr_commands, reference_profiles
from surround_aug.datatypes import AgentTracks, Provenance, Sample, SampleWindow, Scene


@dataclass(frozen=True, eq=False)
class PlannerInput:
    """What a policy sees at sim step ``step``, batched over ``B`` scenarios.

    Attributes:
        step: sim step index (0 = initial state).
        state: ``(B,)`` current ego rear-axle state.
        history: ``(B, HISTORY_STEPS, 7)`` float64 ego states (:data:`STATE_COLUMNS`), oldest first, last = current:
            the logged expert before the start, the simulated ego after.
        history_valid: ``(B, HISTORY_STEPS)`` bool, False where the log has no history (NaN rows).
        active: ``(B,)`` bool, False once a scenario has ended (its rows are still computed, then masked).
        batch: the scenarios and their log tensors (agents at step ``k`` are ``batch.agent_*[:, :, k]``).
        vehicle: ego parameters.
    """

    step: int
    state: SimState
    history: torch.Tensor
    history_valid: torch.Tensor
    active: torch.Tensor
    batch: ScenarioBatch
    vehicle: VehicleParameters = PACIFICA

    @property
    def log_steps(self) -> np.ndarray:
        """``(B,)`` scene step of each scenario now."""
        return self.batch.log_steps(self.step)

    @property
    def agent_step(self) -> int:
        """Column of ``batch.agent_*`` for now (clipped to the batch length)."""
        return min(self.step, self.batch.max_steps)


Policy = Callable[[PlannerInput], torch.Tensor]


def ego_rows(observation: PlannerInput) -> dict[str, np.ndarray]:
    """The simulated ego's history as box-centre track arrays, vectorized over the batch.

    Returns numpy ``position (B, H, 2)`` m box centre, ``heading (B, H)``, ``velocity (B, H, 2)`` m/s box-centre
    velocity in the scene frame (rear-axle speed along the heading plus ``yaw_rate x rear_to_center``), ``valid``.
    """
    h = observation.history.detach().cpu().numpy()
    d = observation.vehicle.rear_to_center
    x, y, psi, v, omega = h[..., 0], h[..., 1], h[..., 2], h[..., 3], h[..., 6]
    c, s = np.cos(psi), np.sin(psi)
    valid = observation.history_valid.cpu().numpy()
    position = np.nan_to_num(np.stack([x + d * c, y + d * s], -1))
    velocity = np.nan_to_num(np.stack([v * c - omega * d * s, v * s + omega * d * c], -1))
    return {"position": position, "heading": np.nan_to_num(psi), "velocity": velocity, "valid": valid}


def observation_samples(observation: PlannerInput, future_steps: int = 80) -> list[Sample]:
    """One :class:`Sample` per scenario of the current sim state, scene frame, window ``(HISTORY_STEPS, future_steps)``.

    Row 0 is the simulated ego (Pacifica box, its simulated history); the other rows are the logged agents observed
    in the history window (expert removed). The future is unknown in closed loop: future columns are invalid
    (zeros) and future traffic lights UNKNOWN. The route is the expert's.
    """
    batch = observation.batch
    window = SampleWindow(history_steps=HISTORY_STEPS, future_steps=future_steps)
    ego = ego_rows(observation)
    veh = observation.vehicle
    samples = []
    for i, (spec, rows, now) in enumerate(zip(batch.scenarios, batch.agent_rows, observation.log_steps, strict=True)):
        scene = spec.scene
        tr = scene.tracks
        lo = now - HISTORY_STEPS + 1
        cols = np.arange(lo, now + 1)
        inside = cols >= 0
        colc = np.clip(cols, 0, None)
        valid = tr.valid[np.ix_(rows, colc)] & inside
        keep = rows[valid.any(1)]
        valid = valid[valid.any(1)]
        hist = tr.take(keep, colc)
        n = len(keep) + 1
        pad2 = np.zeros((n, future_steps, 2))
        size_now = np.concatenate([[[veh.length, veh.width]], hist.size[:, -1]])
        tracks = AgentTracks(
            position=np.concatenate([np.concatenate([ego["position"][i][None], hist.position]), pad2], 1),
            heading=np.concatenate([np.concatenate([ego["heading"][i][None], hist.heading]), pad2[..., 0]], 1),
            velocity=np.concatenate([np.concatenate([ego["velocity"][i][None], hist.velocity]), pad2], 1),
            size=np.concatenate(
                [
                    np.concatenate([np.broadcast_to([veh.length, veh.width], (1, HISTORY_STEPS, 2)), hist.size]),
                    np.broadcast_to(size_now[:, None], (n, future_steps, 2)),
                ],
                1,
            ),
            valid=np.concatenate(
                [np.concatenate([ego["valid"][i][None], valid]), np.zeros((n, future_steps), bool)], 1
            ),
            agent_type=np.concatenate([tr.agent_type[[spec.expert_row]], tr.agent_type[keep]]),
            track_id=np.concatenate([tr.track_id[[spec.expert_row]], tr.track_id[keep]]),
        )
        lights = scene.traffic_lights[:, colc].copy()
        lights[:, ~inside] = unknown_lights(scene.map.num_lanes, 1)
        samples.append(
            Sample(
                tracks=tracks,
                map=scene.map,
                traffic_lights=np.concatenate([lights, unknown_lights(scene.map.num_lanes, future_steps)], 1),
                route_lanes=batch.route_lanes[i],
                dt=scene.dt,
                window=window,
                provenance=Provenance(
                    scene_id=scene.scene_id,
                    current_step=int(now),
                    expert_track_id=str(tr.track_id[spec.expert_row]),
                    ego_track_id=str(tr.track_id[spec.expert_row]),
                ),
                expert_row=0,
                source=scene.source,
                tags=scene.tags,
            )
        )
    return samples


def _check_plan(plan: torch.Tensor, batch: ScenarioBatch, step: int) -> torch.Tensor:
    b = batch.batch_size
    if plan.ndim != 3 or plan.shape[0] != b or plan.shape[2] != 3 or plan.shape[1] < 2:
        raise ValueError(f"policy returned {tuple(plan.shape)} at step {step}; expected (B={b}, N >= 2, 3)")
    plan = plan.to(dtype=torch.float64, device=batch.device)
    bad = ~torch.isfinite(plan).all(-1).all(-1)
    if bad.any():
        ids = [batch.scenarios[i].scenario_id for i in torch.nonzero(bad).flatten().tolist()[:5]]
        raise ValueError(f"policy returned non-finite poses at step {step} for scenarios {ids}")
    return plan


def simulate(
    policy: Policy,
    batch: ScenarioBatch,
    *,
    replan_interval_steps: int = 1,
    keep_plans: bool = False,
    tracker: LQRConfig = DEFAULT_LQR,
    vehicle: VehicleParameters = PACIFICA,
) -> tuple[torch.Tensor, torch.Tensor | None]:
    """Run the closed loop on a built batch.

    Returns ``trace (B, max_steps + 1, 8)`` float64 states (:data:`STATE_COLUMNS` + steering rate; an ended scenario
    holds its last state) and, if ``keep_plans``, ``plans (B, max_steps + 1, N, 3)`` (NaN at the last state, where
    no plan is issued).
    """
    if replan_interval_steps < 1:
        raise ValueError(f"replan_interval_steps must be >= 1, got {replan_interval_steps}")
    b, t_max, dt = batch.batch_size, batch.max_steps, batch.dt
    state = batch.initial_state
    hist = torch.cat([batch.initial_history, torch.zeros(b, t_max, 7, dtype=torch.float64, device=batch.device)], 1)
    hist_valid = torch.cat(
        [torch.isfinite(batch.initial_history).all(-1), torch.ones(b, t_max, dtype=torch.bool, device=batch.device)], 1
    )
    trace = [torch.cat([state.as_tensor(), state.steering_rate[:, None]], -1)]
    plans: list[torch.Tensor] = []
    plan = profiles = None
    plan_step = 0
    for k in range(t_max):
        active = k < batch.num_steps
        if k % replan_interval_steps == 0:
            obs = PlannerInput(
                step=k,
                state=state,
                history=torch.nan_to_num(hist[:, k : k + HISTORY_STEPS]).clone(),
                history_valid=hist_valid[:, k : k + HISTORY_STEPS].clone(),
                active=active,
                batch=batch,
                vehicle=vehicle,
            )
            plan = _check_plan(policy(obs), batch, k)
            profiles = reference_profiles(plan, tracker)
            plan_step = k
        if keep_plans:
            plans.append(plan)
        accel, rate = lqr_commands(state, plan, profiles, k - plan_step, tracker, vehicle)
        state = bicycle_step(state, accel, rate, dt, vehicle).where(active, state)
        row = torch.cat([state.as_tensor(), state.steering_rate[:, None]], -1)
        trace.append(row)
        hist[:, k + HISTORY_STEPS] = row[:, :7]
    plan_tensor = None
    if keep_plans:
        plans.append(torch.full_like(plan, float("nan")))
        plan_tensor = torch.stack(plans, 1)
    return torch.stack(trace, 1), plan_tensor


def episodes_from_trace(
    batch: ScenarioBatch, trace: torch.Tensor, plans: torch.Tensor | None = None, vehicle: VehicleParameters = PACIFICA
) -> list[ClosedLoopEpisode]:
    """Cut the batch trace into one :class:`ClosedLoopEpisode` per scenario (its own length, scene frame)."""
    tr = trace.detach().cpu().numpy()
    pl = plans.detach().cpu().numpy() if plans is not None else None
    out = []
    for i, (spec, rows) in enumerate(zip(batch.scenarios, batch.agent_rows, strict=True)):
        n = int(batch.num_steps[i])
        scene, k0 = spec.scene, spec.start_step
        cols = slice(k0, k0 + n + 1)
        s = tr[i, : n + 1]
        agents = scene.tracks.take(rows, cols)
        seen = agents.valid.any(1)
        ex = scene.tracks
        zeros = np.zeros(n + 1)
        out.append(
            ClosedLoopEpisode(
                scenario_id=spec.scenario_id,
                scenario_type=spec.scenario_type,
                dt=batch.dt,
                ego_rear_axle=s[:, :3].copy(),
                ego_velocity=np.stack([s[:, STATE_COLUMNS.index("velocity")], zeros], -1),
                ego_acceleration=np.stack([s[:, STATE_COLUMNS.index("acceleration")], zeros], -1),
                ego_steering=s[:, STATE_COLUMNS.index("steering")].copy(),
                ego_yaw_rate=s[:, STATE_COLUMNS.index("yaw_rate")].copy(),
                ego_length=vehicle.length,
                ego_width=vehicle.width,
                ego_rear_to_center=vehicle.rear_to_center,
                agents=agents.take(np.flatnonzero(seen)),
                static_objects=scene.map.static_objects,
                expert_center=ex.position[spec.expert_row, cols].copy(),
                expert_heading=ex.heading[spec.expert_row, cols].copy(),
                map=scene.map,
                traffic_lights=scene.traffic_lights[:, cols].copy(),
                route_lanes=batch.route_lanes[i],
                planned=pl[i, : n + 1].copy() if pl is not None else None,
            )
        )
    return out


def rollout(
    policy: Policy,
    scenarios: Sequence[ClosedLoopScenario | Scene],
    *,
    horizon_s: float = 15.0,
    replan_interval_steps: int = 1,
    device: str | torch.device = "cpu",
    keep_plans: bool = False,
    tracker: LQRConfig = DEFAULT_LQR,
    vehicle: VehicleParameters = PACIFICA,
) -> list[ClosedLoopEpisode]:
    """Simulate all ``scenarios`` in lock-step as one batch and return one episode each (input order).

    ``horizon_s`` (nuPlan: 15 s = 150 steps at 10 Hz) is clipped per scenario to its log; the policy is called every
    ``replan_interval_steps`` steps (the last plan is tracked in between).
    """
    batch = build_batch(scenarios, horizon_s, device, vehicle)
    trace, plans = simulate(
        policy,
        batch,
        replan_interval_steps=replan_interval_steps,
        keep_plans=keep_plans,
        tracker=tracker,
        vehicle=vehicle,
    )
    return episodes_from_trace(batch, trace, plans, vehicle)
