"""The scene format: immutable dataclasses of numpy arrays."""

from surround_aug.datatypes.enums import AgentType, PolygonType, StaticObjectType, TrafficLight
from surround_aug.datatypes.map import MapData, Polylines, StaticObjects
from surround_aug.datatypes.sample import Provenance, Sample, SampleWindow
from surround_aug.datatypes.scene import Scene
from surround_aug.datatypes.tracks import AgentTracks

__all__ = [
    "AgentTracks",
    "AgentType",
    "MapData",
    "PolygonType",
    "Polylines",
    "Provenance",
    "Sample",
    "SampleWindow",
    "Scene",
    "StaticObjectType",
    "StaticObjects",
    "TrafficLight",
]
