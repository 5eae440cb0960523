"""Procedural traffic: nuPlan-like scenes generated on the fly (the embedded default data).

``generate_scene(seed, index, config)`` is deterministic; ``generate_scenes`` streams;
``cache_scenes`` writes ``.scene.npz`` files (:mod:`surround_aug.io.scene_cache`).
"""

from surround_aug.io.procedural.generator import (
    NoiseConfig,
    ProceduralConfig,
    arm_length,
    cache_scenes,
    generate_scene,
    generate_scenes,
    parked_rows,
)
from surround_aug.io.procedural.maps import KINDS, RoadNetwork, build_network

__all__ = [
    "KINDS",
    "NoiseConfig",
    "ProceduralConfig",
    "RoadNetwork",
    "arm_length",
    "build_network",
    "cache_scenes",
    "generate_scene",
    "generate_scenes",
    "parked_rows",
]
