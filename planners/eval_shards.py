"""BatchShardSampler: validation under DDP that sees the single-process batches, so its metrics reduce to the
single-process values.

Lightning's default for an evaluation loader under DDP is ``DistributedSampler(shuffle=False)``: item ``i`` goes to
rank ``i % W`` and the last ranks are padded with repeats. The repeats are counted twice, and every rank's batches
hold other items than one process's batches do, so a per-batch mean (every loss term) changes with the world size.
This sampler cuts the dataset into consecutive chunks of ``batch_size`` items, the batches of one process, and gives
rank ``r`` the chunks ``r, r + W, ...`` without padding. A DataLoader with the same ``batch_size`` then forms exactly
those batches on each rank; torchmetrics states (sums and counts, weighted by batch size) gathered over the ranks
equal one process's to float summation order (docs/scaling.md).
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from collections.abc import Iterator

import numpy as np
import torch.distributed as dist
from torch.utils.data import Dataset, DistributedSampler


def world_and_rank(num_replicas: int | None, rank: int | None) -> tuple[int, int]:
    """``(num_replicas, rank)``, each defaulting to the initialised process group's (1 and 0 without one)."""
    ready = dist.is_available() and dist.is_initialized()
    num_replicas = num_replicas if num_replicas is not None else (dist.get_world_size() if ready else 1)
    return num_replicas, rank if rank is not None else (dist.get_rank() if ready else 0)


def batch_shard_indices(num_items: int, batch_size: int, world_size: int, rank: int) -> tuple[np.ndarray, bool]:
    """``((n_rank,) int64 items of rank, exact)``: the items of chunks ``rank, rank + W, ...`` of ``batch_size``
    consecutive items, in order. ``exact`` is False where there are fewer chunks than ranks: the chunks are then
    ``ceil(num_items / W)`` items (every rank one batch, not one process's batches), and a rank past the last item
    takes item 0 (counted twice)."""
    if batch_size < 1:
        raise ValueError(f"batch_size must be >= 1, got {batch_size}")
    if world_size < 1 or not 0 <= rank < world_size:
        raise ValueError(f"rank {rank} is not in [0, world_size={world_size})")
    chunk, exact = batch_size, True
    if world_size > 1 and -(-num_items // batch_size) < world_size:
        chunk, exact = max(1, -(-num_items // world_size)), False
    items = np.arange(num_items, dtype=np.int64)
    mine = items[(items // chunk) % world_size == rank]
    if not len(mine) and num_items:
        mine = np.zeros(1, np.int64)
    return mine, exact


class FixedShardSampler(DistributedSampler, ABC):
    """A rank's fixed item list, in order, without ``DistributedSampler``'s padding; a ``DistributedSampler``, so
    Lightning keeps it instead of injecting its own. Subclasses give ``shard(num_items, world_size, rank)``; an
    empty rank of a non-empty dataset takes item 0 (Lightning refuses an empty loader). ``num_replicas`` / ``rank``
    default to the initialised process group (1 / 0 without one)."""

    def __init__(self, dataset: Dataset, num_replicas: int | None = None, rank: int | None = None) -> None:
        num_replicas, rank = world_and_rank(num_replicas, rank)
        super().__init__(dataset, num_replicas=num_replicas, rank=rank, shuffle=False, drop_last=False)
        self.indices = self.shard(len(dataset), num_replicas, rank)
        if not len(self.indices) and len(dataset):
            self.indices = np.zeros(1, np.int64)
        self.num_samples = len(self.indices)
        self.total_size = len(dataset)

    @abstractmethod
    def shard(self, num_items: int, world_size: int, rank: int) -> np.ndarray:
        """``(n,) int64`` the items of ``rank`` among ``world_size`` ranks, in order."""

    def __iter__(self) -> Iterator[int]:
        return iter(self.indices.tolist())

    def __len__(self) -> int:
        return self.num_samples


class BatchShardSampler(FixedShardSampler):
    """This rank's :func:`batch_shard_indices` (module docstring): every item in order without a process group.
    ``exact`` says whether the batches are one process's."""

    def __init__(
        self, dataset: Dataset, batch_size: int, num_replicas: int | None = None, rank: int | None = None
    ) -> None:
        self.batch_size = int(batch_size)
        super().__init__(dataset, num_replicas, rank)

    def shard(self, num_items: int, world_size: int, rank: int) -> np.ndarray:
        indices, self.exact = batch_shard_indices(num_items, self.batch_size, world_size, rank)
        return indices
