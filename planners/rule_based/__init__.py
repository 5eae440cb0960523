"""Rule-based and reference planners that run through the simulator's policy contract."""

from planners.rule_based.constant_velocity import ConstantVelocityPolicy
from planners.rule_based.idm import IDMConfig, idm_acceleration
from planners.rule_based.log_replay import LogReplayPolicy
from planners.rule_based.pdm_closed import IDMPolicy, PDMClosedPolicy, PDMConfig

__all__ = [
    "ConstantVelocityPolicy",
    "IDMConfig",
    "IDMPolicy",
    "LogReplayPolicy",
    "PDMClosedPolicy",
    "PDMConfig",
    "idm_acceleration",
]
