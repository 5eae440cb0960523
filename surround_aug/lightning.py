"""SurroundAugCallback: the per-epoch re-draw for any LightningModule.

Add it to a Trainer whose train dataloader reads a :class:`~surround_aug.dataset.SurroundAugDataset` (directly, or
inside ``Subset`` / ``ConcatDataset`` / a dataset with a ``.dataset`` or ``.base``), and every epoch draws its own
vehicles: at each train epoch start it calls ``set_epoch`` on every such dataset. Lightning calls ``set_epoch`` on
the sampler itself; with ``persistent_workers=True`` the workers keep their dataset copies, so the loader needs
:class:`~surround_aug.sampling.EpochSampler` (indices that carry the epoch); without it the callback raises instead
of letting every epoch silently repeat epoch 0's draw.
"""

from __future__ import annotations

from collections.abc import Iterator

import lightning as L
from torch.utils.data import ConcatDataset, DataLoader

from surround_aug.dataset import SurroundAugDataset
from surround_aug.sampling import EpochSampler


def find_datasets(dataset) -> Iterator[SurroundAugDataset]:
    """Every SurroundAugDataset inside ``dataset`` (itself, ``ConcatDataset.datasets``, ``.dataset``, ``.base``)."""
    if isinstance(dataset, SurroundAugDataset):
        yield dataset
    elif isinstance(dataset, ConcatDataset):
        for part in dataset.datasets:
            yield from find_datasets(part)
    else:
        for attr in ("dataset", "base"):
            inner = getattr(dataset, attr, None)
            if inner is not None and inner is not dataset:
                yield from find_datasets(inner)
                return


def _loaders(obj) -> Iterator[DataLoader]:
    """The DataLoaders in a train_dataloader (one, or a list / dict / Lightning CombinedLoader of them)."""
    if isinstance(obj, DataLoader):
        yield obj
    elif isinstance(obj, dict):
        for value in obj.values():
            yield from _loaders(value)
    elif isinstance(obj, (list, tuple)):
        for value in obj:
            yield from _loaders(value)
    elif hasattr(obj, "flattened"):  # lightning.pytorch.utilities.CombinedLoader
        yield from _loaders(list(obj.flattened))


class SurroundAugCallback(L.Callback):
    """Re-draw every SurroundAugDataset of the train dataloader at each train epoch start (module docstring)."""

    def on_train_epoch_start(self, trainer: L.Trainer, pl_module: L.LightningModule) -> None:
        for loader in _loaders(trainer.train_dataloader):
            datasets = list(find_datasets(loader.dataset))
            if not datasets:
                continue
            sampler = getattr(loader, "sampler", None)
            if loader.persistent_workers and loader.num_workers > 0 and not isinstance(sampler, EpochSampler):
                raise RuntimeError(
                    "SurroundAugCallback: this train DataLoader has persistent workers, which keep epoch 0's copy of "
                    "the SurroundAugDataset; give it sampler=surround_aug.sampling.EpochSampler(dataset) so each "
                    "index carries its epoch (or persistent_workers=False)"
                )
            for dataset in datasets:
                dataset.set_epoch(trainer.current_epoch)
