"""BatchShardSampler: each rank takes whole single-process batches, every item exactly once."""

from __future__ import annotations

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from planners.eval_shards import BatchShardSampler, batch_shard_indices


def test_ranks_take_alternate_batches_of_one_process() -> None:
    # 10 items in batches of 4: [0-3] [4-7] [8-9]; rank 0 takes batches 0 and 2, rank 1 batch 1
    assert batch_shard_indices(10, 4, 2, 0)[0].tolist() == [0, 1, 2, 3, 8, 9]
    assert batch_shard_indices(10, 4, 2, 1)[0].tolist() == [4, 5, 6, 7]
    assert batch_shard_indices(10, 4, 1, 0)[0].tolist() == list(range(10))


def test_fewer_batches_than_ranks_is_flagged_not_exact() -> None:
    assert [batch_shard_indices(3, 4, 2, r)[0].tolist() for r in (0, 1)] == [[0, 1], [2]]
    assert not batch_shard_indices(3, 4, 2, 0)[1]
    assert batch_shard_indices(1, 4, 2, 1)[0].tolist() == [0]  # an empty rank repeats item 0 (Lightning needs a batch)


@given(st.integers(0, 60), st.integers(1, 9), st.integers(1, 5))
def test_every_item_once_and_every_batch_whole(n: int, batch: int, world: int) -> None:
    shards = [batch_shard_indices(n, batch, world, r) for r in range(world)]
    exact = shards[0][1]
    if exact:
        items = np.concatenate([s for s, _ in shards])
        assert sorted(items.tolist()) == list(range(n))
        for shard, _ in shards:  # a DataLoader of `batch` over the shard forms one process's batches
            for start in range(0, len(shard), batch):
                chunk = shard[start : start + batch]
                assert chunk[0] % batch == 0 and np.array_equal(chunk, np.arange(chunk[0], chunk[0] + len(chunk)))
    assert exact == (world == 1 or -(-n // batch) >= world)


def test_the_sampler_is_a_distributed_sampler_lightning_keeps() -> None:
    from torch.utils.data import DistributedSampler

    sampler = BatchShardSampler(list(range(10)), 4, num_replicas=2, rank=1)
    assert isinstance(sampler, DistributedSampler) and list(sampler) == [4, 5, 6, 7] and len(sampler) == 4
