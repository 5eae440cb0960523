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
)
from surround_aug.windows import make_sample, sample_steps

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

# Augmentation: reframing, base datasets, the selection index, policies and the drop-in wrapper.
from surround_aug.dataset import SurroundAugDataset  # noqa: E402
from surround_aug.datasets import CachedSceneDataset, SceneSampleDataset  # noqa: E402
from surround_aug.ego_state import ego_current_state, ego_current_states  # noqa: E402
from surround_aug.index import SelectionIndex  # noqa: E402
from surround_aug.policies import Adaptive, DrawPlan, PerEgo, PerScene  # noqa: E402
from surround_aug.reframe import recenter_on, reframe, to_scene_frame  # noqa: E402
from surround_aug.rng import generator_for  # noqa: E402

__all__ += [
    "CachedSceneDataset",
    "DrawPlan",
    "Adaptive",
    "PerEgo",
    "PerScene",
    "SceneSampleDataset",
    "SelectionIndex",
    "SurroundAugDataset",
    "ego_current_state",
    "ego_current_states",
    "generator_for",
    "recenter_on",
    "reframe",
    "to_scene_frame",
]
