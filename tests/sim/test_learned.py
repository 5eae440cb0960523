"""LearnedPlannerPolicy: frames (ego box-centre frame -> scene rear axle), fallbacks, through the loop."""

from __future__ import annotations

import numpy as np
import torch

from planners.sim import rollout
from planners.sim.learned import LearnedPlannerPolicy
from planners.sim.synthetic import road_scene


class _StraightModule(torch.nn.Module):
    """Plans the ego box centre straight ahead at the sample's current speed (ego frame)."""

    def plan(self, batch):
        speed = batch["speed"]
        t = torch.arange(1, 81, dtype=torch.float64) * 0.1
        x = speed[:, None] * t
        traj = torch.stack([x, torch.zeros_like(x), torch.zeros_like(x)], -1)
        return traj, None, None


def _featurize(sample):
    if sample.provenance.scene_id == "reject":
        return None
    cur = sample.window.current
    return float(np.linalg.norm(sample.tracks.velocity[0, cur]))


def _collate(items):
    return {"speed": torch.as_tensor(items, dtype=torch.float64)}


def test_learned_policy_drives_straight_and_counts_fallbacks():
    rng = np.random.default_rng(0)
    scenes = [road_scene(rng, scene_id="ok", expert_speed=10.0), road_scene(rng, scene_id="reject", expert_speed=8.0)]
    policy = LearnedPlannerPolicy(_StraightModule(), _featurize, _collate)
    eps = rollout(policy, scenes, horizon_s=3.0)
    assert policy.num_fallbacks == 30  # the rejected scene, every step
    for ep, v in zip(eps, (10.0, 8.0), strict=True):
        np.testing.assert_allclose(ep.ego_velocity[:, 0], v, atol=1e-6)
        np.testing.assert_allclose(ep.ego_rear_axle[:, 1], ep.ego_rear_axle[0, 1], atol=1e-6)
        np.testing.assert_allclose(ep.ego_rear_axle[-1, 0] - ep.ego_rear_axle[0, 0], v * 3.0, atol=1e-6)
