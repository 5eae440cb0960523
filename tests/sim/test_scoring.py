"""The fast kernels of PDM / PLUTO scoring against brute-force references: the tridiagonal curvature fit, path
projection, the pre-filtered collision / TTC checks, the turn-rate forecast; PDM on a tight curve."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.rule_based.paths import build_route_paths, project_on_path
from planners.rule_based.pdm_closed import PDMClosedPolicy
from planners.rule_based.scoring import (
    PDM_SCORING,
    PLUTO_SCORING,
    Obstacles,
    _collisions,
    forecast_agents,
    score_rollouts,
)
from planners.sim import build_batch, rollout
from planners.sim.state import PACIFICA
from planners.sim.synthetic import road_scene
from planners.sim.tracker import DEFAULT_LQR, _integration_matrix, reference_profiles
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.geometry.boxes import box_corners, boxes_overlap
from surround_aug.geometry.se2_torch import wrap_angle


def _dense_curvature(poses: torch.Tensor) -> torch.Tensor:
    """nuPlan's formulation: solve (A^T A + Q) x = A^T dpsi with A = diag(v) C densely, curvature = C x / dt."""
    cfg = DEFAULT_LQR
    dt, m = cfg.discretization_time, poses.shape[1] - 1
    velocity = reference_profiles(poses).velocity
    c = torch.as_tensor(_integration_matrix(m, dt))
    a = velocity.unsqueeze(-1) * c
    q = torch.full((m,), cfg.curvature_rate_penalty, dtype=torch.float64)
    q[0] = cfg.initial_curvature_penalty
    lhs = a.transpose(1, 2) @ a + torch.diag(q)
    rhs = a.transpose(1, 2) @ wrap_angle(poses[:, 1:, 2] - poses[:, :-1, 2]).unsqueeze(-1)
    return torch.linalg.solve(lhs, rhs).squeeze(-1) @ (c / dt).T


@pytest.mark.parametrize("m", [2, 7, 40, 80])
def test_tridiagonal_curvature_fit_equals_dense_solve(m):
    g = torch.Generator().manual_seed(m)
    t = torch.arange(m + 1, dtype=torch.float64) * 0.1
    v = 0.5 + 14 * torch.rand(32, 1, generator=g, dtype=torch.float64)
    kappa = 0.05 * torch.randn(32, 1, generator=g, dtype=torch.float64)
    h = v * t * kappa + 0.02 * torch.randn(32, m + 1, generator=g, dtype=torch.float64)
    poses = torch.stack([torch.cumsum(v * 0.1 * torch.cos(h), 1), torch.cumsum(v * 0.1 * torch.sin(h), 1), h], -1)
    want = _dense_curvature(poses)
    got = reference_profiles(poses).curvature
    assert want.abs().max() > 1e-3
    torch.testing.assert_close(got, want, rtol=0, atol=1e-10)


def _brute_projection(points: np.ndarray, path: np.ndarray, spacing: float):
    a, ab = path[:-1], np.diff(path, axis=0)
    ap = points[:, None] - a[None]
    u = np.clip((ap * ab).sum(-1) / (ab**2).sum(-1), 0, 1)
    d2 = ((ap - u[..., None] * ab) ** 2).sum(-1)
    k = d2.argmin(-1)
    cross = ab[k, 0] * ap[np.arange(len(k)), k, 1] - ab[k, 1] * ap[np.arange(len(k)), k, 0]
    return (k + u[np.arange(len(k)), k]) * spacing, np.sign(cross) * np.sqrt(d2[np.arange(len(k)), k])


def test_projection_matches_brute_force_and_window_avoids_far_loops():
    rng = np.random.default_rng(0)
    s = np.arange(200) * 1.0
    path = np.stack([40 * np.sin(s / 40), 40 - 40 * np.cos(s / 40)], -1)  # 200 m of a 40 m circle: wraps
    pts = path[rng.integers(0, 150, 64)] + rng.normal(0, 2.0, (64, 2))
    pts_open = path[rng.integers(0, 100, 64)] + rng.normal(0, 2.0, (64, 2))
    open_path = path[:120]  # under one turn (2 pi 40 = 251 m): no ambiguity
    got_s, got_l = project_on_path(torch.as_tensor(pts_open)[None], torch.as_tensor(open_path)[None], 1.0)
    want_s, want_l = _brute_projection(pts_open, open_path, 1.0)
    np.testing.assert_allclose(got_s[0].numpy(), want_s, atol=1e-9)
    np.testing.assert_allclose(got_l[0].numpy(), want_l, atol=1e-9)
    # A point at s = 10 m also lies 251 m further on; the window [0, 60] m keeps the near one.
    pt = torch.as_tensor(path[10] + [0.0, 0.5])[None, None]
    s_win, _ = project_on_path(pt, torch.as_tensor(path)[None], 1.0, torch.tensor([0.0], dtype=torch.float64), 60)
    assert s_win.item() == pytest.approx(10.0, abs=0.6)
    assert len(pts) == 64


def test_projection_past_the_end_of_a_window_and_rows_independent_of_the_batch():
    """A window that runs past the path's end stops at the end (s = 10 m, the distance to the end point), and a
    row gives the same answer alone as beside a row with a longer window (PDM-Closed's scores moved with the
    batch when the padding of a batch-wide window was searched: ``benchmarks/pdm_batching.py``)."""
    x = torch.arange(11, dtype=torch.float64)
    straight = torch.stack([x, torch.zeros_like(x)], -1)  # 10 m along +x, a vertex every 1 m
    pt = torch.tensor([[[12.0, 1.0]]], dtype=torch.float64)  # 2 m past the end, 1 m to the left
    s, lat = project_on_path(pt, straight[None], 1.0, torch.tensor([8.0], dtype=torch.float64), 40)
    assert s.item() == pytest.approx(10.0, abs=1e-12)
    assert lat.item() == pytest.approx(math.sqrt(5.0), abs=1e-12)
    # The same row beside one whose window is 80 segments: its answer must not move (per-row windows).
    loop = torch.as_tensor(np.stack([40 * np.sin(np.arange(200) / 40), 40 - 40 * np.cos(np.arange(200) / 40)], -1))
    rng = np.random.default_rng(1)
    pts = torch.as_tensor(loop.numpy()[rng.integers(0, 190, 16)] + rng.normal(0, 2.0, (16, 2)))
    starts = torch.tensor([5.0, 0.0], dtype=torch.float64)
    alone = project_on_path(pts[None], loop[None], 1.0, starts[:1], 6)
    both = project_on_path(torch.stack([pts, pts]), torch.stack([loop, loop]), 1.0, starts, torch.tensor([6, 80]))
    for got, want in zip(both, alone, strict=True):
        torch.testing.assert_close(got[:1], want, rtol=0, atol=0)
    assert 5.0 <= float(both[0][0].min()) and float(both[0][0].max()) <= 11.0 + 1e-12  # inside [5, 5 + 6] m
    with pytest.raises(ValueError, match="window"):
        project_on_path(pts[None], loop[None], 1.0, starts[:1], torch.tensor([0]))


def _brute_collisions(centre, heading, speed, rear, obs: Obstacles, dt: float):
    """Every step, every obstacle, corner-based SAT (surround_aug.geometry.boxes): first fault time, TTC flags."""
    b, q, n = heading.shape
    ego_l, ego_w = PACIFICA.length, PACIFICA.width
    first = np.full((b, q), np.inf)
    ttc = np.zeros((b, q), bool)
    for i in range(b):
        for j in range(q):
            for o in range(obs.position.shape[1]):
                sz = obs.size[i, o].numpy()
                ob0 = box_corners(obs.position[i, o, 0].numpy(), float(obs.heading[i, o, 0]), *sz)
                eg0 = box_corners(centre[i, j, 0].numpy(), float(heading[i, j, 0]), ego_l, ego_w)
                if obs.valid[i, o, 0] and boxes_overlap(eg0, ob0):
                    continue
                for k in range(1, n):
                    v = float(speed[i, j, k])
                    if not obs.valid[i, o, k] or v <= 0.05:
                        continue
                    h = float(heading[i, j, k])
                    ob = box_corners(obs.position[i, o, k].numpy(), float(obs.heading[i, o, k]), *sz)
                    rel = obs.position[i, o, k].numpy() - rear[i, j, k].numpy()
                    ang = abs((math.atan2(rel[1], rel[0]) - h + math.pi) % (2 * math.pi) - math.pi)
                    for shift in (0.0, *PDM_SCORING.ttc_shifts):
                        if shift and (k - 1) % PDM_SCORING.ttc_every:
                            continue
                        c = centre[i, j, k].numpy() + v * shift * np.array([math.cos(h), math.sin(h)])
                        if not boxes_overlap(box_corners(c, h, ego_l, ego_w), ob):
                            continue
                        if shift == 0.0 and ang <= math.radians(150):
                            first[i, j] = min(first[i, j], k * dt)
                        if shift > 0 and ang <= math.radians(30):
                            ttc[i, j] = True
    return first, ttc


@settings(max_examples=15, deadline=None)
@given(st.integers(0, 10_000))
def test_prefiltered_collisions_equal_brute_force(seed):
    rng = np.random.default_rng(seed)
    b, q, n, o = 2, 3, 9, 4
    t = np.arange(n) * 0.1
    v0 = rng.uniform(0, 12, (b, q, 1))
    h = rng.uniform(-0.3, 0.3, (b, q, 1)) + rng.normal(0, 0.05, (b, q, n)).cumsum(-1)
    x = (v0 * t * np.cos(h)) + rng.uniform(-2, 2, (b, q, 1))
    y = (v0 * t * np.sin(h)) + rng.uniform(-2, 2, (b, q, 1))
    centre = torch.as_tensor(np.stack([x, y], -1))
    heading, speed = torch.as_tensor(h), torch.as_tensor(np.broadcast_to(v0, (b, q, n)).copy())
    rear = centre - PACIFICA.rear_to_center * torch.stack([torch.cos(heading), torch.sin(heading)], -1)
    opos = rng.uniform([-2, -6], [20, 6], (b, o, 1, 2)) + rng.uniform(-6, 6, (b, o, 1, 2)) * t[:, None]
    obs = Obstacles(
        position=torch.as_tensor(opos),
        heading=torch.as_tensor(np.broadcast_to(rng.uniform(-np.pi, np.pi, (b, o, 1)), (b, o, n)).copy()),
        size=torch.as_tensor(rng.uniform([3, 1.5], [6, 2.5], (b, o, 2))),
        valid=torch.as_tensor(rng.random((b, o, n)) < 0.9),
        static=torch.zeros(b, o, dtype=torch.bool),
    )
    first, static_hit, ttc = _collisions(centre, heading, speed, rear, obs, PDM_SCORING, PACIFICA, 0.1)
    want_first, want_ttc = _brute_collisions(centre, heading, speed, rear, obs, 0.1)
    np.testing.assert_allclose(first.numpy(), want_first)
    np.testing.assert_array_equal(ttc.numpy(), want_ttc)
    assert not static_hit.any()


def test_turn_rate_forecast_stays_on_the_lane_arc():
    rng = np.random.default_rng(4)
    radius = 80.0
    scene = road_scene(rng, radius=radius, vehicles_per_lane=2, expert_speed=10.0)
    batch = build_batch([scene], horizon_s=6.0)
    fc = forecast_agents(batch, step=10, num_steps=41)
    k = 10
    pos_log = batch.agent_position[0, :, k : k + 41]
    valid = batch.agent_valid[0, :, k : k + 41].all(-1)
    err = torch.linalg.norm(fc.position[0] - pos_log, dim=-1)[valid]
    assert valid.sum() >= 3
    assert err.max() < 0.05  # the log drives the arcs exactly; a straight line would be off by metres
    # A straight-line forecast: up to v^2 t^2 / (2 R) ~ 6 m off at 14 m/s after 4 s.
    straight = (
        batch.agent_position[0, :, k, None]
        + batch.agent_velocity[0, :, k, None] * (torch.arange(41, dtype=torch.float64) * 0.1)[:, None]
    )
    assert torch.linalg.norm(straight - pos_log, dim=-1)[valid].max() > 1.0


def test_pdm_keeps_pace_on_a_tight_curve():
    """The former slowdown to 3 m/s on a 60 m-radius curve: the synthetic road wrapped around its circle (900 m of
    lane on a 377 m circumference: self-intersecting lanes, ambiguous projections), and straight-line forecasts of
    the neighbouring lanes' cars crossed the ego's lane."""
    rng = np.random.default_rng(0)
    free = road_scene(rng, radius=60.0, vehicles_per_lane=0, expert_speed=10.0)
    traffic = road_scene(rng, radius=60.0, vehicles_per_lane=4, expert_speed=10.0)
    ep_free, ep_traffic = rollout(PDMClosedPolicy(), [free, traffic], horizon_s=8.0)
    assert ep_free.ego_velocity[-1, 0] > 12.0  # accelerates towards the 15 m/s limit
    assert ep_traffic.ego_velocity[:, 0].min() > 7.0  # follows its 10 m/s leader, no phantom braking
    for ep in (ep_free, ep_traffic):
        r = np.hypot(ep.ego_center[:, 0], ep.ego_center[:, 1] - 60.0)
        assert np.abs(r - (60.0 - 3.5)).max() < 1.3  # stays in its lane (lane 1, radius 56.5 m)


def _scored(config, speeds, spike_acceleration):
    """Scores ``(Q,)`` of constant-speed rollouts (m/s) along lane 0 of an empty straight road (speed limit: the
    15 m/s fallback), 4 s; ``spike_acceleration[q]`` puts a 3 m/s^2 acceleration at step 20 of rollout q."""
    t = np.arange(60) * 0.1
    tracks = tracks_from_positions(np.stack([10.0 * t, np.zeros_like(t)], -1)[None], 0.1, heading=np.zeros((1, 60)))
    batch = build_batch([scene_from_tracks(tracks, straight_road(1), route_lanes=np.array([0]))], horizon_s=4.0)
    paths = build_route_paths(batch)
    n = 41
    tt = torch.arange(n, dtype=torch.float64) * 0.1
    rows = []
    for v, spike in zip(speeds, spike_acceleration, strict=True):
        state = torch.zeros(n, 7, dtype=torch.float64)
        state[:, 0] = batch.initial_state.pose[0, 0] + v * tt
        state[:, 3] = v
        state[20, 4] = 3.0 if spike else 0.0
        rows.append(state)
    sim = torch.stack(rows)[None]
    obstacles = forecast_agents(batch, 0, n)
    centre = batch.initial_state.center(PACIFICA.rear_to_center)[:, None]
    s_start, _ = project_on_path(centre, paths.points, paths.spacing)
    maps = [batch.scenarios[0].scene.map]
    return score_rollouts(sim, obstacles, paths, s_start[:, 0], maps, config)[0][0]


def test_plutos_extra_multipliers_halve_uncomfortable_and_speeding_rollouts():
    """Three rollouts: 10 m/s, 10 m/s with an acceleration spike (uncomfortable), 20 m/s (5 m/s over the limit at
    every step: speed-limit score 0). PLUTO's x0.5 multipliers also halve the progress that the best rollout's
    normalises, so the comfortable one within the limit wins; without them the speeding one would."""
    speeds, spikes = [10.0, 10.0, 20.0], [False, True, False]
    pluto = _scored(PLUTO_SCORING, speeds, spikes)
    # progress (normalised by the best of 40 x 1, 40 x 0.5, 80 x 0.5 m): 1, 0.5, 1
    expected = [1.0, 0.5 * (5 * 0.5 + 5 + 2 + 0) / 14, 0.5 * (5 + 5 + 0 + 2) / 14]
    assert pluto.tolist() == pytest.approx(expected, abs=1e-9)
    assert int(pluto.argmax()) == 0
    plain = replace(PLUTO_SCORING, uncomfortable_factor=1.0, low_speed_limit_factor=1.0)
    without = _scored(plain, speeds, spikes)
    # progress normalised by 80 m: 0.5, 0.5, 1
    assert without.tolist() == pytest.approx([11.5 / 14, 9.5 / 14, 12 / 14], abs=1e-9)
    assert int(without.argmax()) == 2
    assert PDM_SCORING.uncomfortable_factor == PDM_SCORING.low_speed_limit_factor == 1.0


@pytest.mark.parametrize("field", ["uncomfortable_factor", "low_speed_limit_factor"])
def test_multipliers_outside_the_unit_interval_are_refused(field):
    with pytest.raises(ValueError, match=field):
        replace(PLUTO_SCORING, **{field: 1.5})
