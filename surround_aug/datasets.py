"""Base map-style datasets of samples: one item per (scene, current step), expert in row 0, scene frame.

These are the raw side of the pipeline (trajdata-style): they know scenes and
files, not batches. :class:`~surround_aug.dataset.SurroundAugDataset` wraps any
of them (or any map-style dataset of scene-frame samples).
"""

from __future__ import annotations

import hashlib
import os
import warnings
from collections.abc import Sequence
from pathlib import Path

import numpy as np
from torch.utils.data import Dataset

from surround_aug.atomic import write_npz_atomic
from surround_aug.datatypes.sample import Sample, SampleWindow
from surround_aug.datatypes.scene import Scene
from surround_aug.io.scene_cache import SharedMaps, read_scene
from surround_aug.lru import LRUCache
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


def _file_stat(path: Path) -> tuple[int, int]:
    """``(size, mtime_ns)`` of a file: what a listing's fingerprint keys it by."""
    st = path.stat()
    return st.st_size, st.st_mtime_ns


def _write_listing(path: Path, ids: list[str], sources: list[str], dts: list[float], steps: list[np.ndarray]) -> None:
    """A scene listing (scene id, source file, step length and sample steps of each file) as ``.npz``,
    atomically."""
    lengths = np.asarray([len(s) for s in steps], np.int64)
    flat = np.concatenate([np.asarray(s, np.int64) for s in steps]) if steps else np.zeros(0, np.int64)
    write_npz_atomic(path, {"scene_ids": np.asarray(ids, str), "source_files": np.asarray(sources, str),
                            "dts": np.asarray(dts, np.float64), "lengths": lengths, "steps": flat})  # fmt: skip


def _read_listing(path: Path, num_files: int) -> tuple[list[str], list[str], list[float], list[np.ndarray]] | None:
    """The listing at ``path``, or None where there is none; an unreadable one is reported and rebuilt."""
    if not path.exists():
        return None
    try:
        with np.load(path, allow_pickle=False) as z:
            ids, sources, dts = z["scene_ids"].tolist(), z["source_files"].tolist(), z["dts"].tolist()
            lengths, flat = z["lengths"], z["steps"]
        if len(ids) != num_files or len(lengths) != num_files or int(lengths.sum()) != len(flat):
            raise ValueError(f"{len(ids)} files listed for {num_files}")
    except Exception as exc:  # a corrupt listing is reported and rebuilt, as the selection index is
        warnings.warn(f"scene listing '{path}' is unreadable ({exc}); rebuilding it", stacklevel=3)
        return None
    return ids, sources, dts, (np.split(flat, np.cumsum(lengths)[:-1]) if num_files else [])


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

    Each file is read once at construction to list its sample steps (with ``listing_cache_dir``, once per (files,
    window): the listing is kept on disk and read back); items then read their scene on demand, keeping the
    ``cache_size`` most recently used scenes in memory (per process: each DataLoader worker has its own cache).
    :meth:`subset` gives the dataset of some of the files without reading them again.

    Listing validates every scene; an item reads its file again without :meth:`Scene.validate` and the members'
    CRC-32 checks (both ran when it was listed) where the file's size and modification time are still those of
    the listing, and with both where the file changed since, so a file rewritten under a running job is reported as
    any other. (A listing read back from ``listing_cache_dir`` is keyed by the same size and time of every file.)
    Scenes whose files store the same map share one map object (:class:`~surround_aug.io.scene_cache.SharedMaps`,
    the ``map_cache_size`` most recently read maps per process), so its lane index, roadblocks and drivable-area
    union are computed once per map, not once per read.

    Attributes:
        scene_ids: ``(F,)`` the scene id in each file.
        source_files: ``(F,)`` the file each scene was first read from (``Scene.source_file``: a nuPlan log, a
            CommonRoad XML; '' for generated scenes).
        dts: ``(F,)`` each scene's step length, s.
    """

    def __init__(
        self,
        paths: Sequence[str | os.PathLike],
        window: SampleWindow = DEFAULT_WINDOW,
        cache_size: int = 8,
        listing_cache_dir: str | os.PathLike | None = None,
        map_cache_size: int = 16,
    ) -> None:
        if cache_size < 1:
            raise ValueError(f"cache_size must be >= 1, got {cache_size}")
        self.paths = [Path(p) for p in paths]
        self.window = window
        self.cache_size = int(cache_size)
        self._cache: LRUCache[int, Scene] = LRUCache(self.cache_size, "cache")
        self._maps = SharedMaps(map_cache_size)  # ValueError for a size < 1
        self._file_stats = [_file_stat(p) for p in self.paths]  # once, before the listing reads (or is keyed by) them
        listing = None
        if listing_cache_dir is not None:
            listing_path = Path(listing_cache_dir) / f"scene-listing-{self.fingerprint()}.npz"
            listing = _read_listing(listing_path, len(self.paths))
        if listing is None:
            ids, sources, dts, steps = [], [], [], []
            for i, path in enumerate(self.paths):
                scene = read_scene(path, maps=self._maps)
                ids.append(scene.scene_id)
                sources.append(scene.source_file)
                dts.append(float(scene.dt))
                steps.append(sample_steps(scene, window))
                self._cache.put(i, scene)
            listing = (ids, sources, dts, steps)
            if listing_cache_dir is not None:
                _write_listing(listing_path, *listing)
        ids, sources, dts, steps = listing
        self.scene_ids, self.source_files, self.dts = list(ids), list(sources), [float(d) for d in dts]
        self._steps = [np.asarray(s, np.int64) for s in steps]
        self.scene_index, self.current_steps = _index_steps(self._steps)
        self.scenes_without_samples = int(sum(len(s) == 0 for s in self._steps))

    def subset(self, files: Sequence[int]) -> CachedSceneDataset:
        """The dataset of files ``files`` (indices into :attr:`paths`), from this listing (nothing is read)."""
        files = [int(i) for i in files]
        out = CachedSceneDataset.__new__(CachedSceneDataset)
        out.paths = [self.paths[i] for i in files]
        out.window, out.cache_size = self.window, self.cache_size
        out._cache = LRUCache(self.cache_size, "cache")
        out._maps = SharedMaps(self._maps.size)
        out._file_stats = [self._file_stats[i] for i in files]
        out.scene_ids = [self.scene_ids[i] for i in files]
        out.source_files = [self.source_files[i] for i in files]
        out.dts = [self.dts[i] for i in files]
        out._steps = [self._steps[i] for i in files]
        out.scene_index, out.current_steps = _index_steps(out._steps)
        out.scenes_without_samples = int(sum(len(s) == 0 for s in out._steps))
        return out

    def scene(self, i: int) -> Scene:
        """Scene of file ``i`` (from the LRU cache or read from disk)."""
        scene = self._cache.get(i)
        if scene is None:
            path = self.paths[i]
            changed = _file_stat(path) != self._file_stats[i]  # else validated when listed
            scene = read_scene(path, validate=changed, maps=self._maps)
            self._cache.put(i, scene)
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
        """Stable hash of the files (resolved path, and the mtime and size recorded when they were listed: the
        listing and the selection index are keyed by the files as this dataset read them) and the window (16 hex
        digits)."""
        h = hashlib.sha256(_window_key(self.window).encode())
        for p, (size, mtime_ns) in zip(self.paths, self._file_stats, strict=True):
            h.update(f"{p.resolve()}|{mtime_ns}|{size}\n".encode())
        return h.hexdigest()[:16]
