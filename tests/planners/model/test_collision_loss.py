"""Drivable-area SDF (cost map) and PLUTO's ESDF collision loss against hand-computed values."""

from __future__ import annotations

import dataclasses

import lightning as L
import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from pluto_synthetic import QUIET, make_batch
from torch.utils.data import DataLoader

from planners.collate import collate
from planners.datamodule import DrivingDataModule
from planners.features import PlutoFeatureConfig, PlutoFeaturizer
from planners.features.cost_map import drivable_sdf, pixel_centres
from planners.pluto.losses import collision_loss, footprint_circles
from planners.pluto.module import PlutoModule
from surround_aug.datatypes import SampleWindow
from surround_aug.datatypes.builders import (
    map_from_centerlines,
    scene_from_tracks,
    straight_road,
    tracks_from_positions,
)
from surround_aug.windows import make_sample

RADIUS = 1.2364  # sqrt(2.297^2 + (5.176 / 3)^2) / 2 - 0.2 = sqrt(8.252984) / 2 - 0.2


def _road(width: float, y: float = 0.0):
    xs = np.linspace(-100.0, 300.0, 41)
    return map_from_centerlines([np.stack([xs, np.full_like(xs, y)], -1)], width=width)


def test_footprint_circles_hand_values() -> None:
    offsets, radius = footprint_circles()
    assert offsets == pytest.approx((-1.725333, 0.0, 1.725333), abs=1e-6)
    assert radius == pytest.approx(RADIUS, abs=1e-4)


def test_sdf_of_a_straight_road_at_known_points() -> None:
    # lane y in [-2.5, 2.5] (edges on pixel boundaries of the 1 m grid): exact signed distances
    sdf = drivable_sdf(_road(5.0), 101, 1.0)
    axis = pixel_centres(101, 1.0)
    assert axis[50] == 0.0 and axis[0] == -50.0
    col = sdf[:, 50]  # x = 0, rows = y
    assert col[50] == 2.5  # centre: + half width
    assert col[52] == 0.5 and col[53] == -0.5 and col[47] == -0.5  # 0.5 m inside / outside the edge at 2.5
    assert col[60] == -7.5 and col[40] == -7.5  # y = +-10: 7.5 m off the road
    np.testing.assert_array_equal(sdf[50], np.full(101, 2.5, np.float32))  # the same all along the lane


@settings(max_examples=25, deadline=None)
@given(width=st.floats(2.5, 8.0), y0=st.floats(-3.0, 3.0), resolution=st.sampled_from([0.25, 0.5, 1.0]))
def test_sdf_is_within_half_a_pixel_of_the_true_distance(width: float, y0: float, resolution: float) -> None:
    sdf = drivable_sdf(_road(width, y0), 81, resolution)  # both edges inside the grid (|y| <= 7 m < 10 m)
    y = pixel_centres(81, resolution)
    true = width / 2 - np.abs(y - y0)
    err = np.abs(sdf[:, 40] - true)
    assert err.max() <= resolution / 2 + 1e-5
    assert ((sdf[:, 40] > 0) == (true > 0))[np.abs(true) > 1e-6].all()  # the sign is the drivable test


def test_featurizer_cost_map_is_in_the_ego_frame() -> None:
    # ego at (10, 1) heading +x on a 5 m lane centred at y = 0: in the ego frame the lane spans y in [-3.5, 1.5]
    t = np.arange(51)
    ego = np.stack([10.0 + 0.5 * (t - 20), np.full(51, 1.0)], -1)
    tracks = tracks_from_positions(ego[None], 0.1, heading=np.zeros((1, 51)))
    scene = scene_from_tracks(tracks, _road(5.0), 0.1, route_lanes=np.asarray([0], np.int64))
    sample = make_sample(scene, 20, SampleWindow(21, 30))
    cfg = PlutoFeatureConfig(cost_map_size=101, cost_map_resolution=1.0)
    features = PlutoFeaturizer(cfg)(sample)
    assert features.cost_map.shape == (101, 101) and features.cost_map.dtype == np.float32
    assert features.cost_map[50, 50] == 1.5 and features.cost_map[49, 50] == 2.5 and features.cost_map[52, 50] == -0.5
    batch = collate([features, features])
    assert batch.cost_map.shape == (2, 101, 101) and batch.cost_map_resolution.tolist() == [1.0, 1.0]
    assert batch.slice(0, 1).cost_map.shape == (1, 101, 101)
    assert PlutoFeaturizer(PlutoFeatureConfig())(sample).cost_map is None
    with pytest.raises(ValueError, match="cost map"):
        collate([features, PlutoFeaturizer(PlutoFeatureConfig())(sample)])


def _trajectory(x: torch.Tensor, y: torch.Tensor, cos: float = 1.0, sin: float = 0.0) -> torch.Tensor:
    f = len(x)
    return torch.stack([x, y, torch.full((f,), cos), torch.full((f,), sin), torch.zeros(f), torch.zeros(f)], -1)[None]


@pytest.fixture(scope="module")
def lane_map() -> tuple[torch.Tensor, torch.Tensor]:
    """A 3.5 m lane (y in [-1.75, 1.75]) on a 101 px, 0.5 m grid (+-25 m)."""
    return torch.from_numpy(drivable_sdf(straight_road(1), 101, 0.5))[None], torch.tensor([0.5])


def test_collision_loss_zero_on_the_lane_centre(lane_map) -> None:
    cost_map, res = lane_map
    assert float(cost_map[0, 50, 50]) == 1.75
    traj = _trajectory(torch.linspace(0.0, 20.0, 30), torch.zeros(30))
    assert collision_loss(traj, cost_map, res, torch.tensor([True])).item() == 0.0


def test_collision_loss_hand_values_and_gradient(lane_map) -> None:
    cost_map, res = lane_map
    valid = torch.tensor([True])
    # 1.25 m beyond the left edge: sdf = -1.25 at every circle -> cost = radius + 1.25 each
    y = torch.full((30,), 3.0, requires_grad=True)
    loss = collision_loss(_trajectory(torch.linspace(0.0, 20.0, 30), y), cost_map, res, valid)
    assert loss.item() == pytest.approx(RADIUS + 1.25, abs=1e-4)
    loss.backward()  # d loss / d y_t = 3 circles x (-d sdf / d y = 1) / (3 x 30 positive costs)
    torch.testing.assert_close(y.grad, torch.full((30,), 1 / 30))
    # inside the lane, 0.75 m from the edge: cost = radius - 0.75
    inner = collision_loss(_trajectory(torch.linspace(0.0, 20.0, 30), torch.ones(30)), cost_map, res, valid)
    assert inner.item() == pytest.approx(RADIUS - 0.75, abs=1e-4)
    # heading +y (unnormalized cos/sin): circles at y = -L/3, 0, L/3 (L/3 = 1.725333, inside the lane) ->
    # sdf 1.75 - L/3, 1.75, 1.75 - L/3 (linear across pixels 1.5 / 2.0); 2 positive costs of radius - (1.75 - L/3)
    across = collision_loss(_trajectory(torch.full((5,), 5.0), torch.zeros(5), 0.0, 2.0), cost_map, res, valid)
    assert across.item() == pytest.approx(RADIUS - (1.75 - 5.176 / 3), abs=1e-4)


def test_collision_loss_ignores_invalid_samples_far_points_and_off_road_origins(lane_map) -> None:
    cost_map, res = lane_map
    off = _trajectory(torch.linspace(0.0, 20.0, 30), torch.full((30,), 3.0))
    assert collision_loss(off, cost_map, res, torch.tensor([False])).item() == 0.0
    far = _trajectory(torch.full((4,), 10.0), torch.full((4,), 24.0))  # y = 24 m > 0.95 x 25 m
    assert collision_loss(far, cost_map, res, torch.tensor([True])).item() == 0.0
    shifted = torch.roll(cost_map, 10, dims=1)  # the lane moved to y = 5 m: the ego centre is off road
    assert float(shifted[0, 50, 50]) < 0
    assert collision_loss(off, shifted, res, torch.tensor([True])).item() == 0.0


def test_module_collision_term() -> None:
    torch.manual_seed(0)
    batch = make_batch(b=2, f=30, seed=3)
    module = PlutoModule(preset="cpu", future_steps=30, collision_weight=1.0)
    with pytest.raises(ValueError, match="cost_map_size"):
        module._supervised_losses(batch, module.net(batch))
    cost_map = torch.from_numpy(drivable_sdf(straight_road(1, width=3.5), 60, 1.0))
    with_map = dataclasses.replace(
        batch, cost_map=cost_map.expand(2, 60, 60).clone(), cost_map_resolution=torch.ones(2)
    )
    losses = module._supervised_losses(with_map, module.net(with_map))
    assert set(losses) == {"reg", "cls", "prediction", "collision"}
    assert torch.isfinite(losses["collision"]) and losses["collision"] > 0  # an untrained plan leaves the lane
    losses["collision"].backward()
    grads = [p.grad for p in module.net.decoder.trajectory_head.parameters() if p.grad is not None]
    assert grads and any(g.abs().sum() > 0 for g in grads)
    assert "collision" not in PlutoModule(preset="cpu", future_steps=30, collision_weight=0.0)._supervised_losses(
        batch, module.net(batch)
    )


def test_datamodule_cost_maps_train_with_the_collision_loss() -> None:
    torch.manual_seed(0)
    dm = DrivingDataModule(
        num_scenes=6,
        seed=1,
        future_steps=30,
        stride=20,
        batch_size=4,
        val_fraction=0.2,
        test_fraction=0.0,
        max_agents=8,
        max_polygons=16,
        points_per_polyline=6,
        ref_line_spacing=4.0,
        max_ref_points=30,
        max_ref_lines=2,
        cost_map_size=64,
        cost_map_resolution=1.0,
        contrastive=False,
    )
    module = PlutoModule(preset="cpu", future_steps=30, collision_weight=1.0, max_epochs=1, warmup_epochs=1)
    trainer = L.Trainer(max_steps=1, limit_val_batches=0, **QUIET)
    trainer.fit(module, datamodule=dm)
    assert torch.isfinite(trainer.callback_metrics["train/collision_loss"])
    batch = next(iter(DataLoader(dm.datasets["train"], batch_size=2, collate_fn=collate)))
    assert batch.cost_map.shape == (2, 64, 64)


def test_collision_loss_reaches_the_heading_only_when_asked(lane_map) -> None:
    """Heading ~17 deg to the left, 1 m left of the centre: every circle near the left edge (positive costs that
    move with the heading and the position): by
    default only the positions get a gradient; ``heading_gradient=True`` also reaches (cos, sin), and its size grows
    as 1 / |(cos, sin)| (the atan2 singularity that froze heading units at initialisation)."""
    cost_map, res = lane_map
    valid = torch.tensor([True])
    grads = {}
    for scale in (1.0, 0.01):
        for through in (False, True):
            traj = _trajectory(torch.full((5,), 5.0), torch.full((5,), 1.0), 1.0 * scale, 0.3 * scale)
            traj.requires_grad_(True)
            collision_loss(traj, cost_map, res, valid, heading_gradient=through).backward()
            grads[scale, through] = traj.grad
    for scale in (1.0, 0.01):
        assert grads[scale, False][..., 2:4].abs().max() == 0.0
        assert grads[scale, False][..., 1].abs().max() > 0.0
        assert grads[scale, True][..., 2:4].abs().max() > 0.0
        torch.testing.assert_close(grads[scale, False][..., :2], grads[scale, True][..., :2])
    ratio = grads[0.01, True][..., 2:4].abs().max() / grads[1.0, True][..., 2:4].abs().max()
    assert ratio == pytest.approx(100.0, rel=1e-3)
