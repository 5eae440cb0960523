"""Fixtures of the augmentation tests (the scene builders live in augment_scenes.py)."""

from __future__ import annotations

import pytest
from augment_scenes import road_scene

from surround_aug.datatypes.scene import Scene


@pytest.fixture(scope="session")
def road_scenes() -> list[Scene]:
    return [road_scene(s) for s in range(4)] + [road_scene(9, "lonely", eligible=False)]
