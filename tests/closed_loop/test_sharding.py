"""Exact-once sharding of the closed-loop test set, for world sizes 1-3, without launching DDP."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from torch.utils.data import DistributedSampler

from planners.closed_loop.data import ExactShardSampler, ScenarioSet, scenario_loader, shard_indices


class _Items(list):
    """A stand-in dataset: item ``i`` is ``i``."""


@given(n=st.integers(0, 50), world=st.integers(1, 3))
def test_every_item_on_exactly_one_rank(n, world):
    shards = [shard_indices(n, world, r) for r in range(world)]
    joined = np.concatenate(shards)
    assert sorted(joined.tolist()) == list(range(n))  # all items, none repeated
    counts = [len(s) for s in shards]
    assert max(counts) - min(counts) <= (1 if n else 0)
    assert sum(counts) == n


@pytest.mark.parametrize("world", [1, 2, 3])
@pytest.mark.parametrize("n", [0, 1, 2, 5, 7])
def test_sampler_and_loader_cover_each_scenario_once(world, n):
    items = _Items(range(n))
    seen = []
    for rank in range(world):
        sampler = ExactShardSampler(items, num_replicas=world, rank=rank)
        assert isinstance(sampler, DistributedSampler)  # Lightning keeps it instead of injecting a padded one
        assert len(sampler) == len(list(sampler))
        loader = scenario_loader(ScenarioSet(tuple(items)), batch_size=2, num_replicas=world, rank=rank)
        seen += [x for batch in loader for x in batch]
        if n and rank >= n:  # an empty rank repeats scenario 0 (Lightning refuses an empty loader)
            assert list(sampler) == [0]
    assert sorted(set(seen)) == list(range(n))
    assert len(seen) == n + max(world - n, 0) * (n > 0)  # repeats only on the empty ranks


def test_hand_computed_shards_and_the_padding_they_avoid():
    assert shard_indices(7, 3, 0).tolist() == [0, 3, 6]
    assert shard_indices(7, 3, 1).tolist() == [1, 4]
    assert shard_indices(7, 3, 2).tolist() == [2, 5]
    # torch's default pads 7 items to 9 over 3 ranks: items 0 and 1 would be simulated twice.
    padded = [i for r in range(3) for i in DistributedSampler(_Items(range(7)), 3, r, shuffle=False)]
    assert len(padded) == 9 and sorted(padded) != list(range(7))


def test_bad_rank_raises():
    with pytest.raises(ValueError, match="rank 3"):
        shard_indices(5, 3, 3)
