"""Rule-based and reference planners that run through the simulator's policy contract, and the PDM-style scorer
shared by PDM-Closed and PLUTO's post-processing."""

from planners.rule_based.constant_velocity import ConstantVelocityPolicy
from planners.rule_based.idm import IDMConfig, idm_acceleration
from planners.rule_based.log_replay import LogReplayPolicy
from planners.rule_based.pdm_closed import IDMPolicy, PDMClosedPolicy, PDMConfig
from planners.rule_based.scoring import PDM_SCORING, PLUTO_SCORING, Obstacles, ScoringConfig, score_rollouts

__all__ = [
    "PDM_SCORING",
    "PLUTO_SCORING",
    "ConstantVelocityPolicy",
    "IDMConfig",
    "IDMPolicy",
    "LogReplayPolicy",
    "Obstacles",
    "PDMClosedPolicy",
    "PDMConfig",
    "ScoringConfig",
    "idm_acceleration",
    "score_rollouts",
]
