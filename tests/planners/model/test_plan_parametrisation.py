"""The plan's output parametrisation (cumulative per-step displacements, Frenet frame of the reference line), the
WTA label on hand cases, and that the ``cpu`` preset learns to beat constant velocity on procedural scenes."""

from __future__ import annotations

import math

import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.collate import collate
from planners.datamodule import DrivingDataModule
from planners.metrics.open_loop import top_k_displacements
from planners.pluto.decoder import TrajectoryHead, along_reference, knot_steps, spline_basis
from planners.pluto.losses import assign_labels
from planners.pluto.model import PRESETS, PlutoNet, preset_config
from planners.pluto.module import PlutoModule


def _l_line() -> tuple[torch.Tensor, torch.Tensor]:
    """(0, 0) -> (10, 0) -> (10, 10), one padded point."""
    pos = torch.tensor([[[[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 0.0]]]])
    return pos, torch.tensor([[[True, True, True, False]]])


def test_along_reference_hand_case() -> None:
    pos, valid = _l_line()
    local = torch.zeros(1, 1, 1, 4, 6)
    local[..., 0] = torch.tensor([5.0, 15.0, 25.0, -2.0])  # arc: first leg, second leg, past the end, before start
    local[..., 1] = 1.0  # 1 m to the left
    local[..., 2] = 1.0  # heading along the tangent
    local[..., 4] = 3.0  # 3 m/s along the tangent
    out = along_reference(local, pos, valid)[0, 0, 0]
    expected = torch.tensor(
        [
            [5.0, 1.0, 1.0, 0.0, 3.0, 0.0],
            [9.0, 5.0, 0.0, 1.0, 0.0, 3.0],  # second leg points +y, its left normal is -x
            [9.0, 15.0, 0.0, 1.0, 0.0, 3.0],  # extrapolated along the last segment
            [-2.0, 1.0, 1.0, 0.0, 3.0, 0.0],  # extrapolated backwards along the first
        ]
    )
    torch.testing.assert_close(out, expected)


def test_along_reference_padded_line_runs_along_x() -> None:
    pos, valid = torch.zeros(1, 1, 3, 2), torch.zeros(1, 1, 3, dtype=torch.bool)
    local = torch.zeros(1, 1, 1, 2, 6)
    local[..., 0] = torch.tensor([2.0, 4.0])
    out = along_reference(local, pos, valid)
    assert torch.isfinite(out).all()
    torch.testing.assert_close(out[0, 0, 0, :, :2], torch.tensor([[2.0, 0.0], [4.0, 0.0]]))


@settings(max_examples=30, deadline=None)
@given(
    radius=st.floats(10.0, 200.0),
    arc=st.floats(0.0, 1.0),
    lateral=st.floats(-3.0, 3.0),
)
def test_along_reference_on_a_circle(radius: float, arc: float, lateral: float) -> None:
    """On a finely sampled left-turning arc, (s, d) maps to distance ``radius - d`` from the centre (to chord error)."""
    theta = torch.linspace(0, math.pi / 2, 200, dtype=torch.float64)
    pos = torch.stack([radius * theta.sin(), radius * (1 - theta.cos())], -1)[None, None]
    valid = torch.ones(1, 1, 200, dtype=torch.bool)
    local = torch.zeros(1, 1, 1, 1, 6, dtype=torch.float64)
    local[..., 0] = arc * radius * math.pi / 2 * 0.999
    local[..., 1] = lateral
    out = along_reference(local, pos, valid)[0, 0, 0, 0]
    dist = torch.linalg.norm(out[:2] - torch.tensor([0.0, radius], dtype=torch.float64))
    chord_error = radius * (1 - math.cos(math.pi / 2 / 199 / 2)) + 1e-6
    assert abs(float(dist) - (radius - lateral)) <= chord_error + abs(lateral) * 1e-3


def test_cumulative_head_is_the_running_sum_of_the_location_outputs() -> None:
    torch.manual_seed(0)
    head = TrajectoryHead(8, 5, cumulative=True)
    x = torch.randn(3, 8)
    loc = head.loc(x).view(3, 5, 2)
    out = head(x)
    torch.testing.assert_close(out[..., :2], loc.cumsum(-2))
    torch.testing.assert_close(out[..., 2:4], head.yaw(x).view(3, 5, 2))


def test_speed_prior_head_drives_on_at_the_current_speed() -> None:
    """Zero location outputs with a step prior of v dt: step t (0-based) is at (v dt (t + 1), 0)."""
    head = TrajectoryHead(8, 5, cumulative=True)
    torch.nn.init.zeros_(head.loc[-1].weight)
    torch.nn.init.zeros_(head.loc[-1].bias)
    out = head(torch.randn(2, 8), torch.tensor([1.0, 0.5]))
    want = torch.stack([torch.arange(1, 6) * 1.0, torch.arange(1, 6) * 0.5])
    torch.testing.assert_close(out[..., 0], want)
    torch.testing.assert_close(out[..., 1], torch.zeros(2, 5))
    with pytest.raises(ValueError, match="cumulative"):
        TrajectoryHead(8, 5)(torch.randn(2, 8), torch.tensor([1.0, 0.5]))


def test_speed_prior_plans_follow_the_line_at_the_ego_speed(procedural_batches) -> None:
    """With ``speed_prior`` and zero location outputs every Frenet candidate runs along its line at the ego's speed:
    its arc length after t steps is v dt t from the line's first point (lateral offset 0), whatever the state
    dropout hides from the encoder."""
    config = preset_config("cpu", speed_prior=True)
    net = PlutoNet(config).train()  # state dropout active: the prior still reads the true speed
    torch.nn.init.zeros_(net.decoder.trajectory_head.loc[-1].weight)
    torch.nn.init.zeros_(net.decoder.trajectory_head.loc[-1].bias)
    batch = procedural_batches
    trajectory = net(batch).trajectory[..., :2]  # (B, R, K, F, 2) ego frame
    first = batch.reference_position[:, :, :1]  # (B, R, 1, 2)
    steps = torch.linalg.norm(trajectory.diff(dim=-2), dim=-1)  # on the polyline: chord lengths of v dt
    speed = batch.ego_state[:, 3].clamp(min=0.0)
    lines = batch.reference_mask
    want = (speed * config.step_seconds)[:, None, None, None].expand_as(steps)
    # chords of a polyline are at most the arc: equal on straight stretches, shorter across a vertex
    assert (steps[lines] <= want[lines] + 1e-4).all()
    assert torch.isclose(steps[lines], want[lines], atol=1e-3).float().mean() > 0.9
    start = torch.linalg.norm(trajectory[..., 0, :] - first[:, :, None, 0], dim=-1)  # (B, R, K)
    torch.testing.assert_close(
        start[lines], (speed * config.step_seconds)[:, None, None].expand_as(start)[lines], atol=1e-3, rtol=0
    )


@pytest.mark.parametrize("knots", [2, 5, 16, 80])
def test_spline_basis_interpolates_and_reproduces_lines(knots: int) -> None:
    """A natural cubic spline passes through its knots and reproduces any straight line exactly, so the basis
    rows sum to 1 and ``basis @ (a + b t_k) = a + b t`` at every step ``t``."""
    basis = spline_basis(80, knots).double()
    steps = torch.arange(1, 81, dtype=torch.float64)
    times = torch.as_tensor(knot_steps(80, knots))
    torch.testing.assert_close(basis.sum(1), torch.ones(80, dtype=torch.float64), atol=1e-6, rtol=0)
    torch.testing.assert_close(basis @ (3.0 - 0.25 * times), 3.0 - 0.25 * steps, atol=1e-5, rtol=0)
    integer = torch.isclose(times, times.round())  # knots that fall on a step are hit exactly
    torch.testing.assert_close(
        basis[times[integer].long() - 1][:, integer], torch.eye(int(integer.sum())).double(), atol=1e-6, rtol=0
    )
    with pytest.raises(ValueError, match="knots"):
        spline_basis(80, 1)


def test_knot_head_with_the_speed_prior_drives_on_at_the_current_speed_and_cannot_zigzag() -> None:
    """Zero location outputs with knots: step t at (v dt t, 0), the constant-speed line, exactly. Random outputs:
    every channel lies on a spline of 15 cubic pieces, whose derivative (a quadratic per piece) changes sign at most
    twice per piece, so the step-to-step differences flip sign at most 30 times; a free per-step head flips far
    more often (zig-zag)."""
    torch.manual_seed(0)
    head = TrajectoryHead(8, 80, cumulative=True, knots=16)
    torch.nn.init.zeros_(head.loc[-1].weight)
    torch.nn.init.zeros_(head.loc[-1].bias)
    out = head(torch.randn(2, 8), torch.tensor([1.0, 0.5]))
    steps = torch.arange(1, 81, dtype=torch.float32)
    torch.testing.assert_close(out[..., 0], torch.stack([steps, 0.5 * steps]), atol=1e-4, rtol=0)
    torch.testing.assert_close(out[..., 1], torch.zeros(2, 80), atol=1e-6, rtol=0)
    free, knotted = TrajectoryHead(8, 80), TrajectoryHead(8, 80, knots=16)
    x = torch.randn(64, 8)
    with torch.no_grad():
        flips = [
            torch.diff(torch.sign(torch.diff(h(x)[..., 1], dim=-1)), dim=-1).ne(0).sum(-1) for h in (free, knotted)
        ]
    assert flips[1].max() <= 2 * 15 and flips[0].float().mean() > 3 * flips[1].float().mean()


def test_zero_init_heads_start_every_candidate_at_its_line_start(procedural_batches) -> None:
    """``zero_init_heads``: at initialisation every (line, mode) candidate of the Frenet plan sits at its line's first
    point at every step (arc 0, offset 0: all steps equal, nothing random per step), heading along the line's first
    segment; every agent forecast is its current pose (zero displacement). Without it the per-step outputs differ."""
    batch = procedural_batches
    lines = batch.reference_mask
    for zero in (True, False):
        torch.manual_seed(0)
        net = PlutoNet(preset_config("cpu", zero_init_heads=zero)).eval()
        with torch.no_grad():
            out = net(batch)
        xy = out.trajectory[..., :2]  # (B, R, K, F, 2)
        start = batch.reference_position[:, :, None, None, 0].expand_as(xy)
        if zero:
            torch.testing.assert_close(xy[lines], start[lines], atol=1e-5, rtol=0)
            torch.testing.assert_close(out.prediction, torch.zeros_like(out.prediction))
        else:
            assert (xy[lines] - start[lines]).abs().max() > 0.1


def test_assign_labels_two_lines_hand_case() -> None:
    """GT 8 s endpoint at (arc 45, lateral 3.4) on line 0 and (45, 0.1) on line 1; bins of 20 m -> line 1, mode 2."""
    projection = torch.zeros(1, 2, 8, 2)
    projection[0, 0, -1] = torch.tensor([45.0, 3.4])
    projection[0, 1, -1] = torch.tensor([45.0, -0.1])
    line, mode, valid = assign_labels(
        projection, torch.tensor([[True, True]]), torch.ones(1, 80, dtype=torch.bool), 6, 20.0
    )
    assert (line.item(), mode.item(), valid.item()) == (1, 2, True)


def test_cpu_preset_parametrisation() -> None:
    cpu, pluto = PRESETS["cpu"], PRESETS["pluto"]
    assert cpu.cumulative_positions and cpu.plan_along_reference and cpu.state_dropout == 0.75
    assert cpu.zero_init_heads and not cpu.speed_prior and cpu.trajectory_knots == 0
    assert not pluto.cumulative_positions and not pluto.plan_along_reference and pluto.state_dropout == 0.75
    assert not pluto.zero_init_heads


@pytest.fixture(scope="module")
def procedural_batches():
    data = DrivingDataModule(
        contrastive=False,
        num_scenes=60,
        seed=3,
        stride=100,
        val_fraction=0.0,
        test_fraction=0.0,
        max_agents=8,
        max_polygons=16,
        points_per_polyline=11,
        ref_line_spacing=2.0,
        max_ref_points=60,
        max_ref_lines=4,
    )
    data.setup("fit")
    items = [x for x in (data.datasets["train"][i] for i in range(len(data.datasets["train"]))) if x is not None]
    return collate(items)


def _min_ade(net: PlutoNet, batch) -> float:
    net.eval()
    with torch.no_grad():
        out = net(batch)
    b = out.score.shape[0]
    cand = out.trajectory[..., :2].reshape(b, -1, out.trajectory.shape[-2], 2)
    ade, _, _ = top_k_displacements(
        cand, out.score.reshape(b, -1), batch.ego_target[..., :2], batch.ego_target_valid, 6
    )
    return float(ade.mean())


def _fit(config_overrides: dict, batch, steps: int) -> PlutoNet:
    torch.manual_seed(0)
    net = PlutoNet(preset_config("cpu", **config_overrides))
    module = PlutoModule(net=net, collision_weight=0.0)
    optimizer = torch.optim.AdamW(net.parameters(), lr=1e-3)
    for _ in range(steps):
        losses = module._supervised_losses(batch, net(batch))
        optimizer.zero_grad()
        sum(losses.values()).backward()
        optimizer.step()
    return net


def test_cpu_preset_beats_constant_velocity_after_few_steps(procedural_batches) -> None:
    """60 procedural scenes, 40 full-batch steps: the cpu preset's minADE falls below constant velocity's, while
    PLUTO's direct position regression (the former cpu preset) stays far above it after the same steps."""
    batch = procedural_batches
    t = torch.arange(1, 81) * 0.1
    cv = torch.zeros(batch.batch_size, 1, 80, 2)
    cv[:, 0, :, 0] = batch.ego_state[:, 3:4] * t
    cv_ade = float(
        top_k_displacements(cv, torch.zeros(batch.batch_size, 1), batch.ego_target[..., :2], batch.ego_target_valid, 1)[
            0
        ].mean()
    )
    assert cv_ade > 3.0  # the scenes brake and accelerate: constant velocity is not a trivial bound
    learned = _min_ade(_fit({}, batch, 40), batch)
    direct = _min_ade(_fit({"cumulative_positions": False, "plan_along_reference": False}, batch, 40), batch)
    assert learned < cv_ade
    assert direct > 2 * cv_ade
