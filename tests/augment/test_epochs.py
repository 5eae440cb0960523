"""Per-epoch draws everywhere: (epoch, item) addressing with EpochSampler is right with persistent workers (where a
plain set_epoch never reaches the workers), and SurroundAugCallback re-draws for any LightningModule."""

from __future__ import annotations

import lightning as L
import pytest
import torch
from augment_scenes import WINDOW
from test_determinism import sample_digest
from torch.utils.data import DataLoader

from surround_aug.dataset import SurroundAugDataset
from surround_aug.datasets import SceneSampleDataset
from surround_aug.lightning import SurroundAugCallback
from surround_aug.policies import PerScene
from surround_aug.sampling import EpochSampler


def _digests(batch):
    return [sample_digest(x) for x in batch]


@pytest.fixture(scope="module")
def dataset(road_scenes):
    return SurroundAugDataset(SceneSampleDataset(road_scenes, WINDOW), PerScene(n_s=2), seed=7, progress=False)


def reference(dataset, epoch: int, order) -> list:
    """The epoch's items drawn in this process, after set_epoch: what every loader must give."""
    fresh = SurroundAugDataset(dataset.base, dataset.policy, seed=dataset.seed, progress=False)
    fresh.set_epoch(epoch)
    return [sample_digest(fresh[i]) for i in order]


def test_epoch_addressing_is_the_draw_of_that_epoch_in_any_state(dataset):
    dataset.set_epoch(0)
    n = dataset.length_for(2)
    assert [sample_digest(dataset[(2, i)]) for i in range(n)] == reference(dataset, 2, range(n))
    assert dataset.epoch == 0 and [sample_digest(dataset[i]) for i in range(n)] != reference(dataset, 2, range(n))


def test_two_persistent_workers_over_three_epochs_see_each_epochs_draw(dataset):
    sampler = EpochSampler(dataset, shuffle=True, seed=5)
    loader = DataLoader(
        dataset, sampler=sampler, batch_size=3, num_workers=2, persistent_workers=True, collate_fn=_digests
    )
    seen = []
    for epoch in range(3):
        sampler.set_epoch(epoch)
        order = [i for _, i in sampler]
        got = [x for batch in loader for x in batch]
        assert got == reference(dataset, epoch, order)
        seen.append(sorted(got))
    assert seen[0] != seen[1] != seen[2]
    # Without the sampler, the persistent workers keep epoch 0's draw: what the sampler prevents (the test can fail).
    dataset.set_epoch(0)
    plain = DataLoader(dataset, batch_size=3, num_workers=2, persistent_workers=True, collate_fn=_digests)
    first = [x for batch in plain for x in batch]
    dataset.set_epoch(1)
    stale = [x for batch in plain for x in batch]
    assert stale == first != reference(dataset, 1, range(len(first)))
    dataset.set_epoch(0)


class _Recorder(L.LightningModule):
    """Any LightningModule: it knows nothing of surround-aug; it records what each epoch trained on."""

    def __init__(self, loader_kwargs: dict, dataset) -> None:
        super().__init__()
        self.weight = torch.nn.Parameter(torch.zeros(1))
        self.loader_kwargs, self.dataset, self.seen = loader_kwargs, dataset, {}

    def train_dataloader(self):
        return DataLoader(self.dataset, batch_size=4, collate_fn=_digests, **self.loader_kwargs)

    def training_step(self, batch, batch_idx):
        self.seen.setdefault(self.current_epoch, []).extend(batch)
        return (self.weight**2).sum()

    def configure_optimizers(self):
        return torch.optim.SGD(self.parameters(), lr=0.1)


def _fit(module, tmp_path) -> None:
    trainer = L.Trainer(
        max_epochs=3,
        callbacks=[SurroundAugCallback()],
        accelerator="cpu",
        logger=False,
        enable_checkpointing=False,
        enable_progress_bar=False,
        enable_model_summary=False,
        default_root_dir=tmp_path,
    )
    trainer.fit(module)


@pytest.mark.parametrize("persistent", [False, True], ids=["workers", "persistent_workers_with_epoch_sampler"])
def test_the_callback_redraws_every_epoch_for_any_lightning_module(dataset, tmp_path, persistent):
    kwargs = {"num_workers": 2, "shuffle": False}
    if persistent:
        kwargs = {"num_workers": 2, "persistent_workers": True, "sampler": EpochSampler(dataset, shuffle=False)}
    module = _Recorder(kwargs, dataset)
    _fit(module, tmp_path)
    for epoch in range(3):
        assert module.seen[epoch] == reference(dataset, epoch, range(dataset.length_for(epoch))), epoch
    assert module.seen[0] != module.seen[1]
    dataset.set_epoch(0)


def test_the_callback_refuses_persistent_workers_without_the_epoch_sampler(dataset, tmp_path):
    module = _Recorder({"num_workers": 1, "persistent_workers": True}, dataset)
    with pytest.raises(RuntimeError, match="EpochSampler"):
        _fit(module, tmp_path)
