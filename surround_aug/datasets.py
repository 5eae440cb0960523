"""Base map-style datasets of samples: one item per (scene, current step), expert in row 0, scene frame.

These are the raw side of the pipeline (trajdata-style): they know scenes and
files, not batches. :class:`~surround_aug.dataset.SurroundAugDataset` wraps any
of them (or any map-style dataset of scene-frame samples).
"""

from __future__ import annotations

import hashlib
import os
from collections import OrderedDict
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from torch.utils.data import Dataset

from surround_aug.datatypes.sample import Sample, SampleWindow
from surround_aug.datatypes.scene import Scene
from surround_aug.io.scene_cache import read_scene
from surround_aug.windows import make_sample, sample_steps

#: PLUTO's window: 21 history steps (current included) + 80 future steps.
DEFAULT_WINDOW = SampleWindow()


def _window_key(window: SampleWindow) -> str:
    return f"window={window.history_steps},{window.future_steps},{window.stride}"


def scene_digest(scene: Scene) -> str:
    """Content hash (hex) of a scene: id, source, dt, expert, route, tracks and map points."""
    h = hashlib.blake2b(digest_size=16)
    h.update(f"{scene.scene_id}|{scene.source}|{scene.dt!r}|{scene.expert_index}".encode())
    tr = scene.tracks
    for arr in (
        tr.position,
        tr.heading,
        tr.velocity,
        tr.size,
        tr.valid,
        tr.agent_type,
        scene.route_lanes,
        scene.map.centerlines.points,
        scene.map.centerlines.offsets,
        scene.traffic_lights,
    ):
        h.update(str(arr.shape).encode())
        h.update(np.ascontiguousarray(arr).tobytes())
    h.update("|".join(tr.track_id.tolist()).encode())
    return h.hexdigest()


def _index_steps(steps_per_scene: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """Flat ``(N,)`` scene indices and ``(N,)`` current steps from each scene's steps."""
    counts = np.asarray([len(s) for s in steps_per_scene], np.int64)
    scene = np.repeat(np.arange(len(steps_per_scene), dtype=np.int64), counts)
    steps = np.concatenate(list(steps_per_scene)).astype(np.int64) if len(steps_per_scene) else np.zeros(0, np.int64)
    return scene, steps


class SceneSampleDataset(Dataset):
    """Samples of in-memory scenes: item ``i`` is ``make_sample(scenes[s_i], step_i, window)``.

    The index lists every current step that :func:`sample_steps` accepts (window
    fits, expert observed over it); scenes without one add no item and are
    counted in :attr:`scenes_without_samples`.
    """

    def __init__(self, scenes: Sequence[Scene], window: SampleWindow = DEFAULT_WINDOW) -> None:
        self.scenes = list(scenes)
        self.window = window
        steps = [sample_steps(s, window) for s in self.scenes]
        self.scene_index, self.current_steps = _index_steps(steps)
        self.scenes_without_samples = int(sum(len(s) == 0 for s in steps))

    def __len__(self) -> int:
        return len(self.scene_index)

    def __getitem__(self, index: int) -> Sample:
        index = int(index)
        scene = self.scenes[self.scene_index[index]]
        return make_sample(scene, int(self.current_steps[index]), self.window)

    def scene_id_of(self, index: int) -> str:
        """Scene id of item ``index`` (for splitting by scene)."""
        return self.scenes[self.scene_index[int(index)]].scene_id

    def fingerprint(self) -> str:
        """Stable hash of the scenes' contents and the window (16 hex digits)."""
        h = hashlib.sha256(_window_key(self.window).encode())
        for scene in self.scenes:
            h.update(scene_digest(scene).encode())
        return h.hexdigest()[:16]


class CachedSceneDataset(Dataset):
    """Samples of ``.scene.npz`` files (:mod:`surround_aug.io.scene_cache`), read lazily.

    Each file is read once at construction to list its sample steps; items then
    read their scene on demand, keeping the ``cache_size`` most recently used
    scenes in memory (per process: each DataLoader worker has its own cache).
    """

    def __init__(
        self, paths: Sequence[str | os.PathLike], window: SampleWindow = DEFAULT_WINDOW, cache_size: int = 8
    ) -> None:
        if cache_size < 1:
            raise ValueError(f"cache_size must be >= 1, got {cache_size}")
        self.paths = [Path(p) for p in paths]
        self.window = window
        self.cache_size = int(cache_size)
        self._cache: OrderedDict[int, Scene] = OrderedDict()
        steps, ids = [], []
        for i, path in enumerate(self.paths):
            scene = read_scene(path)
            ids.append(scene.scene_id)
            steps.append(sample_steps(scene, window))
            self._remember(i, scene)
        self.scene_ids = ids
        self.scene_index, self.current_steps = _index_steps(steps)
        self.scenes_without_samples = int(sum(len(s) == 0 for s in steps))

    def _remember(self, i: int, scene: Scene) -> None:
        self._cache[i] = scene
        self._cache.move_to_end(i)
        while len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)

    def scene(self, i: int) -> Scene:
        """Scene of file ``i`` (from the LRU cache or read from disk)."""
        scene = self._cache.get(i)
        if scene is None:
            scene = read_scene(self.paths[i])
        self._remember(i, scene)
        return scene

    def __len__(self) -> int:
        return len(self.scene_index)

    def __getitem__(self, index: int) -> Sample:
        index = int(index)
        return make_sample(self.scene(int(self.scene_index[index])), int(self.current_steps[index]), self.window)

    def scene_id_of(self, index: int) -> str:
        """Scene id of item ``index`` (for splitting by scene)."""
        return self.scene_ids[self.scene_index[int(index)]]

    def fingerprint(self) -> str:
        """Stable hash of the files (resolved path, mtime, size) and the window (16 hex digits)."""
        h = hashlib.sha256(_window_key(self.window).encode())
        for p in self.paths:
            st = p.stat()
            h.update(f"{p.resolve()}|{st.st_mtime_ns}|{st.st_size}\n".encode())
        return h.hexdigest()[:16]
