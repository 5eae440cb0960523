"""The selection on one real CommonRoad NGSIM scene (skips when ../shared/data is absent)."""

from __future__ import annotations

import numpy as np
import pytest

from surround_aug.datatypes import AgentType, SampleWindow
from surround_aug.selection import SelectionConfig, candidate_stats, filtered_probabilities
from surround_aug.windows import make_sample, sample_steps

pytestmark = pytest.mark.data


def test_ngsim_scene_pool_invariants(shared_data):
    from surround_aug.io.load import load_scenes

    files = sorted((shared_data / "commonroad_ngsim" / "us101").glob("*.xml.gz"))
    scene = next(load_scenes([files[0]]))
    window = SampleWindow(history_steps=21, future_steps=30, stride=10)
    steps = sample_steps(scene, window)
    assert len(steps) > 0
    sample = make_sample(scene, int(steps[0]), window)
    stats = candidate_stats(sample, SelectionConfig())
    tr = sample.tracks
    assert len(stats.rows) > 0 and sample.expert_row not in stats.rows
    assert (tr.agent_type[stats.rows] == AgentType.VEHICLE).all() and tr.valid[stats.rows].all()
    dist = np.linalg.norm(tr.position[stats.rows] - tr.position[sample.expert_row], axis=-1)
    assert (dist <= 50.0).all()
    assert (stats.ttc_violations <= 21).all() and (stats.comfort_violations <= 21).all()
    assert len(stats.observed_heading_deviation) >= len(stats.rows)
    assert filtered_probabilities(stats, 0.5).sum() == pytest.approx(1.0)
