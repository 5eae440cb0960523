"""The closed-loop simulator as the Lightning test loop: scenario test sets, exact-once sharding, the shared
``test_step`` logic and LightningModules around the reference planners."""

from planners.closed_loop.data import (
    ExactShardSampler,
    ScenarioSet,
    collate_scenarios,
    scenario_loader,
    scenarios_from_scenes,
    scenarios_from_split,
    shard_indices,
)
from planners.closed_loop.loop import ClosedLoopConfig, ClosedLoopTester

__all__ = [
    "ClosedLoopConfig",
    "ClosedLoopTester",
    "ExactShardSampler",
    "ScenarioSet",
    "collate_scenarios",
    "scenario_loader",
    "scenarios_from_scenes",
    "scenarios_from_split",
    "shard_indices",
]
