"""The contrastive DataModule path end to end: procedural scenes -> augmentation -> contrastive_features ->
collate_contrastive -> a real ContrastiveBatch through PlutoModule.training_step."""

from __future__ import annotations

import lightning as L
import numpy as np
import torch
from pluto_synthetic import QUIET

from planners.collate import ContrastiveBatch
from planners.datamodule import ContrastiveTransform, DrivingDataModule, _sample_key
from planners.pluto.contrastive import ContrastiveAugmenter, contrastive_features
from planners.pluto.module import PlutoModule
from surround_aug.rng import generator_for

SIZES = dict(
    max_agents=8, max_polygons=16, points_per_polyline=6, ref_line_spacing=4.0, max_ref_points=30, max_ref_lines=2
)


def _datamodule(**kw) -> DrivingDataModule:
    return DrivingDataModule(
        num_scenes=8,
        seed=3,
        history_steps=21,
        future_steps=30,
        stride=20,
        batch_size=4,
        val_fraction=0.2,
        test_fraction=0.0,
        contrastive=True,
        **SIZES,
        **kw,
    )


class _Recorder(L.Callback):
    def __init__(self) -> None:
        self.batches: list = []

    def on_train_batch_start(self, trainer, pl_module, batch, batch_idx) -> None:
        self.batches.append(batch)


def test_contrastive_transform_is_contrastive_features_with_the_item_generator() -> None:
    dm = _datamodule()
    dm.setup("fit")
    base = dm.datasets["train"].base
    transform = dm.datasets["train"].transform
    assert isinstance(transform, ContrastiveTransform)
    transform.set_epoch(2)
    sample = base[1]
    got = transform(sample)
    rng = generator_for(3, 2, _sample_key(sample))
    want = contrastive_features(sample, dm.featurizer, ContrastiveAugmenter(), rng)
    assert got.negative_valid == want.negative_valid
    for part in ("anchor", "positive", "negative"):
        a, b = getattr(got, part), getattr(want, part)
        np.testing.assert_array_equal(a.ego_state, b.ego_state)
        np.testing.assert_array_equal(a.agent_position, b.agent_position)
    transform.set_epoch(3)  # another epoch, another draw of the positive's noise
    assert not np.array_equal(transform(sample).positive.ego_state, got.positive.ego_state)


def test_contrastive_datamodule_trains_through_training_step() -> None:
    torch.manual_seed(0)
    recorder = _Recorder()
    dm = _datamodule(augment=True)
    module = PlutoModule(preset="cpu", future_steps=30, max_epochs=1, warmup_epochs=1)
    trainer = L.Trainer(max_steps=2, limit_val_batches=0, callbacks=[recorder], **QUIET)
    trainer.fit(module, datamodule=dm)
    assert len(recorder.batches) == 2
    batch = recorder.batches[0]
    assert isinstance(batch, ContrastiveBatch)
    b = batch.batch_size
    assert b + batch.num_skipped == 4
    assert batch.positive.batch_size == batch.negative.batch_size == b
    # anchors and positives differ (noise on the ego state), and the loss terms are all finite
    assert not torch.equal(batch.anchor.ego_state, batch.positive.ego_state)
    metrics = trainer.callback_metrics
    for name in ("reg", "cls", "prediction", "contrastive"):
        assert torch.isfinite(metrics[f"train/{name}_loss"]), name
    last = recorder.batches[-1]
    assert last.negative_valid.dtype == torch.bool
    # the step value is of the last batch: positive iff it has a valid negative (InfoNCE > 0, else 0)
    assert (metrics["train/contrastive_loss_step"] > 0) == bool(last.negative_valid.any())


#: The map polygon geometry a CIL negative shares with its anchor (``PlutoNet.forward``'s ``map_rows``).
MAP_GEOMETRY = ("map_point_position", "map_point_vector", "map_point_orientation", "map_polygon_center", "map_valid")


def test_negatives_share_the_anchor_map_and_the_shared_encoding_is_exact_in_eval() -> None:
    """Every negative of real contrastive batches has its anchor's map geometry (so the PointNet may run on it once),
    and in eval mode the net's output with the shared map encoding equals the unshared one."""
    dm = _datamodule(num_workers=0)
    dm.setup("fit")
    batches = list(dm.train_dataloader())
    for batch in batches:
        for name in MAP_GEOMETRY:
            torch.testing.assert_close(getattr(batch.negative, name), getattr(batch.anchor, name), msg=name)
    torch.manual_seed(0)
    module = PlutoModule(preset="cpu", history_steps=21, future_steps=30, ref_length=SIZES["max_ref_points"] * 4.0)
    module.eval()
    batch = batches[0]
    b = batch.batch_size
    joint = batch.concatenated()
    rows = torch.cat([torch.arange(2 * b), torch.arange(b)])
    with torch.no_grad():
        shared = module.net(joint, num_decoded=2 * b, map_rows=rows)
        full = module.net(joint, num_decoded=2 * b)
    torch.testing.assert_close(shared.hidden, full.hidden)
    torch.testing.assert_close(shared.trajectory, full.trajectory)
    # a wrong sharing is visible: negatives reading the positives' map change their ego tokens
    with torch.no_grad():
        wrong = module.net(joint, num_decoded=2 * b, map_rows=torch.cat([torch.arange(2 * b), torch.arange(b, 2 * b)]))
    assert not torch.allclose(wrong.hidden[2 * b :], full.hidden[2 * b :])


def test_setup_logs_what_the_training_set_holds(caplog) -> None:
    import logging

    with caplog.at_level(logging.INFO):
        augmented = _datamodule(augment=True)
        augmented.setup("fit")
    report = augmented.datasets["train"].report()
    assert f"data: {report}" in caplog.text and "SurroundAugDataset:" in report
    caplog.clear()
    with caplog.at_level(logging.INFO):
        plain = _datamodule()
        plain.setup("fit")
    n = len(plain.datasets["train"])
    assert f"data: {n} training samples of {len(plain.split_scenes()['train'])} scenes, no augmentation" in caplog.text
