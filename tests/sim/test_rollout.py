"""Closed loop on hand-built road scenes: log replay, batching, masking, observations."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from planners.rule_based.constant_velocity import ConstantVelocityPolicy
from planners.rule_based.log_replay import LogReplayPolicy
from planners.sim import ClosedLoopScenario, PlannerInput, build_batch, observation_samples, rollout
from planners.sim.scenarios import HISTORY_STEPS
from planners.sim.synthetic import road_scene
from surround_aug.errors import SceneValidationError


@pytest.fixture(scope="module")
def scenes():
    rng = np.random.default_rng(7)
    return [road_scene(rng, radius=np.inf, scene_id="straight"), road_scene(rng, radius=150.0, scene_id="arc")]


def test_log_replay_follows_expert(scenes):
    eps = rollout(LogReplayPolicy(), scenes)
    straight, arc = (np.linalg.norm(e.ego_center - e.expert_center, axis=-1) for e in eps)
    assert eps[0].num_steps == 151  # 15 s at 10 Hz + the initial state
    assert straight.max() < 1e-6  # constant speed on a straight line: exact
    assert arc.max() < 0.15  # radius 150 m at 6-14 m/s: the LQR's steady-state lag
    np.testing.assert_allclose(eps[0].ego_rear_axle[0, :2], eps[0].expert_center[0] - [1.461, 0.0], atol=1e-9)


def test_episode_contract(scenes):
    ep = rollout(ConstantVelocityPolicy(), scenes[:1], horizon_s=2.0, keep_plans=True)[0]
    t = ep.num_steps
    assert t == 21
    assert ep.ego_velocity.shape == (t, 2) and ep.ego_acceleration.shape == (t, 2)
    assert ep.agents.num_steps == t and ep.agents.num_agents == scenes[0].num_agents - 1
    assert "0" not in ep.agents.track_id.tolist() and "v0" not in ep.agents.track_id.tolist()  # expert removed
    assert ep.traffic_lights.shape == (scenes[0].map.num_lanes, t)
    assert ep.planned.shape == (t, 81, 3) and np.isnan(ep.planned[-1]).all() and np.isfinite(ep.planned[:-1]).all()
    np.testing.assert_allclose(ep.agents.position, scenes[0].tracks.position[1:, 20:41])


def test_batch_equals_one_at_a_time(scenes):
    rng = np.random.default_rng(3)
    more = scenes + [road_scene(rng, radius=80.0, scene_id="tight")]
    batched = rollout(LogReplayPolicy(), more, horizon_s=5.0)
    for scene, ep in zip(more, batched, strict=True):
        single = rollout(LogReplayPolicy(), [scene], horizon_s=5.0)[0]
        np.testing.assert_allclose(ep.ego_rear_axle, single.ego_rear_axle, atol=1e-9)
        np.testing.assert_allclose(ep.ego_velocity, single.ego_velocity, atol=1e-9)


def test_early_ending_scenarios_are_masked():
    rng = np.random.default_rng(1)
    long = road_scene(rng, num_steps=171, scene_id="long")
    short = road_scene(rng, num_steps=71, scene_id="short")  # 7 s log: 50 steps after a 2 s history
    seen_active = []

    def policy(obs: PlannerInput) -> torch.Tensor:
        seen_active.append(obs.active.clone())
        return LogReplayPolicy()(obs)

    batch = build_batch([long, short])
    assert batch.num_steps.tolist() == [150, 50] and batch.max_steps == 150
    eps = rollout(policy, [long, short])
    assert [e.num_steps for e in eps] == [151, 51]
    assert seen_active[49].tolist() == [True, True] and seen_active[50].tolist() == [True, False]
    alone = rollout(LogReplayPolicy(), [short])[0]
    np.testing.assert_allclose(eps[1].ego_rear_axle, alone.ego_rear_axle, atol=1e-9)
    assert not batch.agent_valid[1, :, 51:].any()


def test_observation_samples_hide_the_future_and_put_the_ego_first(scenes):
    captured = {}

    def policy(obs: PlannerInput) -> torch.Tensor:
        if obs.step == 5:
            captured["samples"] = observation_samples(obs)
            captured["state"] = obs.state
        return ConstantVelocityPolicy()(obs)

    rollout(policy, scenes, horizon_s=1.0)
    samples, state = captured["samples"], captured["state"]
    assert len(samples) == 2
    s = samples[0]
    cur = s.window.current
    assert s.tracks.num_steps == HISTORY_STEPS + 80 and s.tracks.valid[:, cur].any()
    assert not s.tracks.valid[:, cur + 1 :].any()  # no peeking at the log's future
    centre = state.center()[0].numpy()
    np.testing.assert_allclose(s.tracks.position[0, cur], centre, atol=1e-9)
    np.testing.assert_allclose(s.tracks.size[0, cur], [5.176, 2.297])
    assert s.provenance.current_step == 25 and s.tracks.track_id[0] == "v0"
    # Logged agents are the log at the current step.
    row = list(scenes[0].tracks.track_id).index(s.tracks.track_id[1])
    np.testing.assert_allclose(s.tracks.position[1, cur], scenes[0].tracks.position[row, 25])


def test_bad_scenarios_raise_naming_the_scene(scenes):
    with pytest.raises(SceneValidationError, match="straight"):
        ClosedLoopScenario(scenes[0], start_step=20, expert_row=99)
    with pytest.raises(ValueError, match="policy returned"):
        rollout(lambda obs: torch.zeros(1, 1, 3), scenes[:1], horizon_s=1.0)
