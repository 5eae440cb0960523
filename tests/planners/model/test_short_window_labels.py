"""Label assignment on short (NGSIM-like, 3 s) futures: the endpoint is a whole second the featurizer filled."""

from __future__ import annotations

import numpy as np
import pytest
import torch
from pluto_synthetic import QUIET

from planners.collate import collate
from planners.features import PlutoFeatureConfig, PlutoFeaturizer
from planners.pluto.losses import assign_labels, projection_endpoint
from surround_aug.datatypes import SampleWindow
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.windows import make_sample

DT = 0.1


def test_endpoint_is_the_last_whole_second_of_a_short_window() -> None:
    valid = torch.zeros(4, 30, dtype=torch.bool)
    valid[0] = True  # 30 valid steps: 3 s -> slot 2
    valid[1, :25] = True  # 25 -> 2 s -> slot 1
    valid[2, :9] = True  # under one second: no usable slot
    valid[3, :20] = True
    valid[3, 29] = True  # a gap: steps 19 and 29 valid -> slot 2
    valid[3, 19] = False  # ... now only step 29 -> slot 2 still (the last filled)
    assert projection_endpoint(valid, 10, 8).tolist() == [2, 1, -1, 2]
    # 80 steps: the formula clamp(n_valid // 10 - 1, 0, 7)
    full = torch.ones(1, 80, dtype=torch.bool)
    assert projection_endpoint(full, 10, 8).tolist() == [7]
    # 20 Hz data with 3 s: 60 steps, slots at steps 19, 39, 59
    assert projection_endpoint(torch.ones(1, 60, dtype=torch.bool), 20, 8).tolist() == [2]


def test_label_on_a_30_step_future_hand_computed() -> None:
    # Two lanes along +x at y = 0 (lane 0) and y = 3.5 (lane 1); the ego starts at (0, 0) heading +x at
    # 10 m/s and drifts left at 1.2 m/s: at 3 s it is at (30, 3.6), i.e. 0.1 m from lane 1 and 3.6 m from lane 0.
    # With 6 modes over 120 m (20 m bins), arc 30 m -> mode 1, on line "lane 1".
    # The old rule (n_valid // (30 / 8) - 1 = 7) read the zero-filled 8 s slot -> lateral 0 everywhere -> line 0,
    # mode 0.
    history, future = 21, 30
    t = (np.arange(history + future) - (history - 1)) * DT
    ego = np.stack([10.0 * t, np.where(t > 0, 1.2 * t, 0.0)], -1)
    tracks = tracks_from_positions(ego[None], DT, heading=np.zeros((1, len(t))))  # frame = scene frame
    scene = scene_from_tracks(tracks, straight_road(2), DT, route_lanes=np.asarray([0], np.int64))
    sample = make_sample(scene, history - 1, SampleWindow(history, future))
    features = PlutoFeaturizer(PlutoFeatureConfig(num_modes=6, ref_start_distance=4.0))(sample)
    assert features.reference_future_projection[:, 3:].max() == 0.0  # seconds 4..8 lie beyond the window
    batch = collate([features])
    lateral_3s = batch.reference_future_projection[0, :, 2, 1]
    target = int(lateral_3s.abs().argmin())
    line_y = batch.reference_position[0, :, 0, 1]
    assert abs(float(line_y[target]) - 3.5) < 1e-6  # the line along lane 1
    line, mode, valid = assign_labels(
        batch.reference_future_projection, batch.reference_mask, batch.ego_target_valid, 6, 20.0, 10
    )
    assert (int(line), int(mode), bool(valid)) == (target, 1, True)
    arc = float(batch.reference_future_projection[0, target, 2, 0])
    assert abs(arc - (30.0 - float(batch.reference_position[0, target, 0, 0]))) < 1e-3


def test_module_refuses_data_with_another_sampling_period() -> None:
    import lightning as L

    from planners.datamodule import DrivingDataModule
    from planners.pluto.module import PlutoModule

    dm = DrivingDataModule(
        num_scenes=4,
        future_steps=30,
        stride=40,
        batch_size=2,
        val_fraction=0.0,
        test_fraction=0.0,
        max_agents=4,
        max_polygons=8,
        points_per_polyline=5,
        max_ref_points=20,
    )
    assert dm.dt == 0.1
    module = PlutoModule(preset="cpu", future_steps=30, dt=0.05, collision_weight=0.0)
    assert module.steps_per_second == 20
    trainer = L.Trainer(max_steps=1, limit_val_batches=0, **QUIET)
    with pytest.raises(ValueError, match="model.dt = 0.05"):
        trainer.fit(module, datamodule=dm)
