"""EpochSampler: indices that carry their epoch, so augmentation draws are right in persistent workers.

With ``persistent_workers=True`` a DataLoader keeps its workers, and their copies of the dataset, across epochs:
``dataset.set_epoch`` in the main process never reaches them, and the draws would stay at epoch 0. This sampler runs
in the main process (where Lightning, or a plain loop, calls :meth:`EpochSampler.set_epoch` as for
``DistributedSampler``) and yields ``(epoch, item)``; :class:`~surround_aug.dataset.SurroundAugDataset` draws that
epoch's vehicles from ``(seed, epoch, index)`` alone, in any process.
"""

from __future__ import annotations

from collections.abc import Iterator

from torch.utils.data import Sampler

from surround_aug.rng import generator_for

#: ``index`` slot of the epoch permutation's generator (distinct from every item index and the dataset draw).
SHUFFLE_DRAW = 2**63 - 2


class EpochSampler(Sampler[tuple[int, int]]):
    """``(epoch, item)`` over a :class:`~surround_aug.dataset.SurroundAugDataset` for the epoch set last.

    Args:
        dataset: the SurroundAugDataset (anything with ``length_for(epoch)``).
        shuffle: a permutation per epoch from ``generator_for(seed, epoch, SHUFFLE_DRAW)`` (a function of (seed,
            epoch) only, so a resume sees the same order), else items in order.
        seed: the permutation's seed.
    """

    def __init__(self, dataset, shuffle: bool = True, seed: int = 0) -> None:
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        self.dataset, self.shuffle, self.seed, self.epoch = dataset, bool(shuffle), int(seed), 0

    def set_epoch(self, epoch: int) -> None:
        if epoch < 0:
            raise ValueError(f"epoch must be >= 0, got {epoch}")
        self.epoch = int(epoch)

    def __len__(self) -> int:
        return self.dataset.length_for(self.epoch)

    def __iter__(self) -> Iterator[tuple[int, int]]:
        n = len(self)
        order = generator_for(self.seed, self.epoch, SHUFFLE_DRAW).permutation(n) if self.shuffle else range(n)
        epoch = self.epoch
        return iter([(epoch, int(i)) for i in order])
