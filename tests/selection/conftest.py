"""Fixtures of the selection tests."""

from __future__ import annotations

import pytest
from selection_scenes import build_hand_scene


@pytest.fixture(scope="session")
def hand_scene():
    return build_hand_scene()
