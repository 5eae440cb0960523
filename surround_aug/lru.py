"""A bounded least-recently-used table: the scene caches of :class:`~surround_aug.datasets.CachedSceneDataset` and
the shared maps of :class:`~surround_aug.io.scene_cache.SharedMaps`."""

from __future__ import annotations

from collections import OrderedDict
from typing import Generic, TypeVar

K = TypeVar("K")
V = TypeVar("V")


class LRUCache(Generic[K, V]):
    """At most ``size`` entries; :meth:`get` marks a hit most recently used, :meth:`put` stores an entry and drops
    the least recently used beyond ``size``. Per process: nothing is shared between DataLoader workers."""

    def __init__(self, size: int, name: str = "LRUCache") -> None:
        if size < 1:
            raise ValueError(f"{name} size must be >= 1, got {size}")
        self.size = int(size)
        self._entries: OrderedDict[K, V] = OrderedDict()

    def __len__(self) -> int:
        return len(self._entries)

    def get(self, key: K) -> V | None:
        """The entry under ``key`` (marked most recently used), or None."""
        found = self._entries.get(key)
        if found is not None:
            self._entries.move_to_end(key)
        return found

    def put(self, key: K, value: V) -> None:
        """Store ``value`` under ``key`` as the most recently used entry, dropping the least recently used beyond
        :attr:`size`."""
        self._entries[key] = value
        self._entries.move_to_end(key)
        while len(self._entries) > self.size:
            self._entries.popitem(last=False)

    def clear(self) -> None:
        self._entries.clear()
