"""surround-aug: learn to drive from the vehicles around the expert.

An on-the-fly torch Dataset wrapper that selects surrounding vehicles of each
logged scene (heading-deviation softmax, with displacement, comfort and TTC
filters) and reframes the scene so that the selected vehicle becomes the ego.
"""

from surround_aug.datatypes import (
    AgentTracks,
    AgentType,
    MapData,
    Polylines,
    Provenance,
    Sample,
    SampleWindow,
    Scene,
    StaticObjects,
    StaticObjectType,
    TrafficLight,
    make_sample,
    sample_steps,
)

__version__ = "0.1.0"

__all__ = [
    "AgentTracks",
    "AgentType",
    "MapData",
    "Polylines",
    "Provenance",
    "Sample",
    "SampleWindow",
    "Scene",
    "StaticObjectType",
    "StaticObjects",
    "TrafficLight",
    "make_sample",
    "sample_steps",
]
