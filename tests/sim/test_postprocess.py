"""PLUTO's rule-based post-processing in LearnedPlannerPolicy: a colliding candidate loses to a safe one despite a
higher logit; without post-processing the argmax is taken; the emergency brake; retiming along a path."""

from __future__ import annotations

import numpy as np
import pytest
import torch

from planners.sim import rollout
from planners.sim.learned import LearnedPlannerPolicy, Plan, PostProcessConfig, retime_along
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions

DT = 0.1
F = 80
#: The logged agents at constant velocity (the test module predicts no agents).
CV = PostProcessConfig(agent_forecast="constant_velocity")
D = 1.461  # rear axle to box centre


def _scene(speed: float, gap: float):
    """Expert at constant ``speed`` on lane 0 (row 0); a stopped car whose centre is ``gap`` m ahead of the expert's
    centre at the start step 20."""
    t = np.arange(171) * DT
    x_exp = speed * (t - 2.0)
    x_car = np.full_like(t, gap)
    pos = np.stack([np.stack([x_exp, np.zeros_like(t)], -1), np.stack([x_car, np.zeros_like(t)], -1)])
    tracks = tracks_from_positions(pos, DT, heading=np.zeros((2, len(t))))
    return scene_from_tracks(tracks, straight_road(2), route_lanes=np.array([0]))


def _straight(v0: float) -> np.ndarray:
    """Constant speed, box centre, ego frame: ``(F,)`` x."""
    return v0 * np.arange(1, F + 1) * DT


def _braking(v0: float, decel: float) -> np.ndarray:
    t = np.arange(1, F + 1) * DT
    t_stop = v0 / decel
    tt = np.minimum(t, t_stop)
    return v0 * tt - 0.5 * decel * tt**2


class _CandidateModule(torch.nn.Module):
    """R = 1 line, K = 2 modes: straight on at the current speed (logit 5) and braking at 3 m/s^2 (logit 0)."""

    def __init__(self, logits=(5.0, 0.0)) -> None:
        super().__init__()
        self.logits = logits

    def plan(self, batch):
        speeds = batch["speed"].tolist()
        cands = []
        for v in speeds:
            xs = [_straight(v), _braking(v, 3.0)]
            cands.append([np.stack([x, np.zeros(F), np.zeros(F)], -1) for x in xs])
        cand = torch.as_tensor(np.asarray(cands), dtype=torch.float64)[:, None]  # (B, 1, 2, F, 3)
        scores = torch.tensor(self.logits, dtype=torch.float64).expand(len(speeds), 1, 2).clone()
        best = scores.reshape(len(speeds), -1).argmax(-1)
        return cand[torch.arange(len(speeds)), 0, best], cand, scores


class _PredictingModule(_CandidateModule):
    """The same two candidates, and a forecast of one car standing ``ahead`` m in front of the ego's centre."""

    def __init__(self, ahead: float) -> None:
        super().__init__()
        self.ahead = ahead

    def plan(self, batch):
        trajectory, cand, scores = super().plan(batch)
        b = len(trajectory)
        poses = torch.zeros(b, 1, F + 1, 3, dtype=torch.float64)
        poses[..., 0] = self.ahead
        size = torch.tensor([4.8, 2.0], dtype=torch.float64).expand(b, 1, 2)
        return Plan(trajectory, cand, scores, poses, size, torch.ones(b, 1, dtype=torch.bool))


def _featurize(sample):
    return float(np.linalg.norm(sample.tracks.velocity[0, sample.window.current]))


def _collate(items):
    return {"speed": torch.as_tensor(items, dtype=torch.float64)}


def _first_plan_x(policy, scene) -> np.ndarray:
    ep = rollout(policy, [scene], horizon_s=0.5, keep_plans=True)[0]
    plan = ep.planned[0]
    assert np.abs(plan[:, 1]).max() < 1e-9 and np.abs(plan[:, 2]).max() < 1e-9  # straight along +x
    return plan[:, 0] - plan[0, 0]  # rear-axle displacement == box-centre displacement (heading 0)


def test_post_processing_rejects_the_colliding_candidate():
    v0 = 10.0
    scene = _scene(v0, gap=30.0)  # bumper gap 30 - 2.4 - 2.588 = 25 m: straight on hits the car at ~2.5 s
    plain = LearnedPlannerPolicy(_CandidateModule(), _featurize, _collate)
    refined = LearnedPlannerPolicy(_CandidateModule(), _featurize, _collate, post_process=CV)
    x_plain = _first_plan_x(plain, scene)
    x_refined = _first_plan_x(refined, scene)
    np.testing.assert_allclose(x_plain[1:], _straight(v0), atol=1e-9)  # argmax (logit 5) without refinement
    np.testing.assert_allclose(x_refined[1:], _braking(v0, 3.0), atol=1e-9)  # the safe one (logit 0) with it
    assert refined.num_emergency_brakes == 0


def test_post_processing_keeps_the_argmax_when_it_is_safe():
    v0 = 10.0
    scene = _scene(v0, gap=200.0)  # the car is far: both safe, straight on makes more progress and has logit 5
    refined = LearnedPlannerPolicy(_CandidateModule(), _featurize, _collate, post_process=CV)
    np.testing.assert_allclose(_first_plan_x(refined, scene)[1:], _straight(v0), atol=1e-9)
    # Progress beats a higher logit: the slower candidate is chosen only if the learned term outweighs it.
    slow_first = LearnedPlannerPolicy(_CandidateModule(logits=(0.0, 5.0)), _featurize, _collate, post_process=CV)
    np.testing.assert_allclose(_first_plan_x(slow_first, scene)[1:], _straight(v0), atol=1e-9)


def test_emergency_brake_when_only_colliding_candidates_remain():
    v0 = 6.0
    scene = _scene(v0, gap=16.0)  # bumper gap 11 m: straight on at 6 m/s hits at ~1.8 s (<= max(6/2.4+.5, 3) s)
    policy = LearnedPlannerPolicy(
        _CandidateModule(),
        _featurize,
        _collate,
        post_process=PostProcessConfig(top_k=1, agent_forecast="constant_velocity"),
    )
    x = _first_plan_x(policy, scene)
    assert policy.num_emergency_brakes >= 1
    # 1.8 s <= 6 / 4.05 + 0.5 = 1.98 s: the hard brake, constant 4.5 m/s^2 from 6 m/s -> stops after 4 m.
    v = np.diff(x) / DT
    want = np.maximum(v0 - 4.5 * DT * np.arange(1, F + 1), 0.0)
    np.testing.assert_allclose(v, want, atol=1e-9)
    assert x[-1] == pytest.approx(np.sum(want) * DT)


def test_retime_along_a_polyline():
    poses = torch.tensor([[[0.0, 0.0, 0.0], [10.0, 0.0, 0.0], [10.0, 10.0, np.pi / 2]]], dtype=torch.float64)
    arc = torch.tensor([[0.0, 5.0, 10.0, 15.0, 25.0]], dtype=torch.float64)
    out = retime_along(poses, arc)[0].numpy()
    np.testing.assert_allclose(out[:, :2], [[0, 0], [5, 0], [10, 0], [10, 5], [10, 10]], atol=1e-12)
    np.testing.assert_allclose(out[:, 2], [0, 0, 0, np.pi / 4, np.pi / 2], atol=1e-12)


def test_post_processing_scores_against_the_models_own_agent_predictions():
    v0 = 10.0
    scene = _scene(v0, gap=200.0)  # the logged car is far away: against the log both candidates are safe
    module = _PredictingModule(ahead=30.0)  # but the model forecasts a car standing 30 m ahead (25 m bumper gap)
    own = LearnedPlannerPolicy(module, _featurize, _collate, post_process=PostProcessConfig())
    np.testing.assert_allclose(_first_plan_x(own, scene)[1:], _braking(v0, 3.0), atol=1e-9)
    logged = LearnedPlannerPolicy(module, _featurize, _collate, post_process=CV)
    np.testing.assert_allclose(_first_plan_x(logged, scene)[1:], _straight(v0), atol=1e-9)


def test_model_forecasts_need_a_plan_with_agents():
    refined = LearnedPlannerPolicy(_CandidateModule(), _featurize, _collate, post_process=PostProcessConfig())
    with pytest.raises(ValueError, match="agent_forecast='constant_velocity'"):
        _first_plan_x(refined, _scene(10.0, gap=200.0))
