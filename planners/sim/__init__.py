"""Batched non-reactive closed-loop simulation: state, bicycle, LQR tracker, scenarios, rollout."""

from planners.sim.dynamics import bicycle_step
from planners.sim.rollout import PlannerInput, Policy, observation_samples, rollout, simulate
from planners.sim.scenarios import ClosedLoopScenario, ScenarioBatch, build_batch
from planners.sim.state import PACIFICA, SimState, VehicleParameters
from planners.sim.tracker import LQRConfig, lqr_commands, reference_profiles, track

__all__ = [
    "PACIFICA",
    "ClosedLoopScenario",
    "LQRConfig",
    "PlannerInput",
    "Policy",
    "ScenarioBatch",
    "SimState",
    "VehicleParameters",
    "bicycle_step",
    "build_batch",
    "lqr_commands",
    "observation_samples",
    "reference_profiles",
    "rollout",
    "simulate",
    "track",
]
