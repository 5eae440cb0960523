"""Integer codes shared by the scene format, the features and the metrics."""

from __future__ import annotations

from enum import IntEnum


class AgentType(IntEnum):
    """Dynamic agent categories. 0 is kept for the ego row of PLUTO's features."""

    EGO = 0
    VEHICLE = 1
    PEDESTRIAN = 2
    BICYCLE = 3


class StaticObjectType(IntEnum):
    """nuPlan's static object categories, in PLUTO's order."""

    CZONE_SIGN = 0
    BARRIER = 1
    TRAFFIC_CONE = 2
    GENERIC_OBJECT = 3


class TrafficLight(IntEnum):
    """nuPlan's traffic-light status enum."""

    GREEN = 0
    YELLOW = 1
    RED = 2
    UNKNOWN = 3


class PolygonType(IntEnum):
    """Map polygon layers, in PLUTO's order."""

    LANE = 0
    LANE_CONNECTOR = 1
    CROSSWALK = 2
