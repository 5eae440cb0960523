"""LRUCache: the bound, the order of eviction, a hit refreshes."""

from __future__ import annotations

import pytest

from surround_aug.lru import LRUCache


def test_the_least_recently_used_entry_goes_first_and_a_hit_refreshes() -> None:
    cache: LRUCache[str, int] = LRUCache(2)
    cache.put("a", 1)
    cache.put("b", 2)
    assert cache.get("a") == 1  # "a" is now the most recently used
    cache.put("c", 3)  # drops "b"
    assert (cache.get("b"), cache.get("a"), cache.get("c"), len(cache)) == (None, 1, 3, 2)
    cache.put("a", 10)  # a new value for a present key: no eviction
    assert (cache.get("a"), cache.get("c"), len(cache)) == (10, 3, 2)
    cache.clear()
    assert len(cache) == 0 and cache.get("a") is None
    with pytest.raises(ValueError, match="scenes size must be >= 1, got 0"):
        LRUCache(0, "scenes")
