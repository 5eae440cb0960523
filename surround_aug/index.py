"""The selection index: one pass over a base dataset recording every sample's candidate statistics.

Per sample ``i`` the eligible pool (Eq. 1) and its ``h``, ``d``, ``V_comf``,
``V_ttc`` and filter verdicts are stored back to back in flat arrays
(CSR-style: pool ``i`` is ``[offsets[i], offsets[i + 1])``), so drawing a plan
never touches a Python object per item. The pass runs in ``num_workers``
processes over index chunks (results identical for any worker count), shows a
progress bar, and is cached on disk under a key made of the base dataset's
fingerprint and :meth:`SelectionConfig.fingerprint`.
"""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import warnings
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from tqdm.auto import tqdm

from surround_aug.atomic import write_npz_atomic
from surround_aug.selection.candidates import CandidateStats, SelectionConfig, candidate_stats

#: Bumped when the cached layout changes.
INDEX_VERSION = 2

_POOL_FIELDS = (
    "rows",
    "heading_deviation",
    "displacement",
    "comfort_violations",
    "ttc_violations",
    "passes_filters",
    "selection_weight",
)
_POOL_DTYPES = (np.int64, np.float64, np.float64, np.int64, np.int64, bool, np.float64)
_EXPERT_FIELDS = (
    "expert_heading_deviation",
    "expert_displacement",
    "expert_comfort_violations",
    "expert_ttc_violations",
)
_EXPERT_DTYPES = (np.float64, np.float64, np.int64, np.int64)
_ARRAYS = (
    "offsets",
    *_POOL_FIELDS,
    "scene_ids",
    "current_steps",
    *_EXPERT_FIELDS,
    "observed_offsets",
    "observed_heading_deviation",
)


def _describe(base, i: int) -> str:
    sid = base.scene_id_of(i) if hasattr(base, "scene_id_of") else "?"
    return f"base item {i} (scene '{sid}')"


def _compute_range(base, config: SelectionConfig, start: int, stop: int, progress: tqdm | None = None) -> dict:
    """Statistics of items ``[start, stop)`` as flat arrays (pool sizes, not offsets, in ``counts``)."""
    pools: list[list[np.ndarray]] = [[] for _ in _POOL_FIELDS]
    experts: list[list[float]] = [[] for _ in _EXPERT_FIELDS]
    observed, counts, ocounts, sids, steps = [], [], [], [], []
    for i in range(start, stop):
        try:
            sample = base[i]
            if sample.expert_row != 0:
                raise ValueError(f"the base sample has its expert in row {sample.expert_row}, not 0")
            st: CandidateStats = candidate_stats(sample, config)
        except Exception as exc:
            raise RuntimeError(f"selection index: {_describe(base, i)}: {type(exc).__name__}: {exc}") from exc
        for acc, name in zip(pools, _POOL_FIELDS, strict=True):
            acc.append(getattr(st, name))
        for acc, name in zip(experts, _EXPERT_FIELDS, strict=True):
            acc.append(getattr(st, name))
        observed.append(st.observed_heading_deviation)
        counts.append(st.num_candidates)
        ocounts.append(len(st.observed_heading_deviation))
        sids.append(sample.provenance.scene_id)
        steps.append(sample.provenance.current_step)
        if progress is not None:
            progress.update(1)
    out = {
        name: (np.concatenate(acc).astype(dt) if acc else np.zeros(0, dt))
        for name, acc, dt in zip(_POOL_FIELDS, pools, _POOL_DTYPES, strict=True)
    }
    for name, acc, dt in zip(_EXPERT_FIELDS, experts, _EXPERT_DTYPES, strict=True):
        out[name] = np.asarray(acc, dt)
    out["observed_heading_deviation"] = np.concatenate(observed).astype(np.float64) if observed else np.zeros(0)
    out["counts"] = np.asarray(counts, np.int64)
    out["observed_counts"] = np.asarray(ocounts, np.int64)
    out["scene_ids"] = np.asarray(sids, dtype=str)
    out["current_steps"] = np.asarray(steps, np.int64)
    return out


_WORKER_STATE: tuple | None = None  # (base, config) of this pool worker process


def _init_worker(base, config: SelectionConfig) -> None:
    global _WORKER_STATE
    os.environ["OMP_NUM_THREADS"] = "1"
    _WORKER_STATE = (base, config)


def _worker_range(bounds: tuple[int, int]) -> dict:
    base, config = _WORKER_STATE
    return _compute_range(base, config, bounds[0], bounds[1])


def _merge(parts: list[dict]) -> dict[str, np.ndarray]:
    merged = {k: np.concatenate([p[k] for p in parts]) for k in parts[0]}
    merged["offsets"] = np.concatenate([[0], np.cumsum(merged.pop("counts"))]).astype(np.int64)
    merged["observed_offsets"] = np.concatenate([[0], np.cumsum(merged.pop("observed_counts"))]).astype(np.int64)
    if merged["scene_ids"].dtype.kind != "U":
        merged["scene_ids"] = merged["scene_ids"].astype(str)
    return merged


_DEFAULT_CONFIG = SelectionConfig()


def cache_key(base_fingerprint: str, config: SelectionConfig) -> str:
    """The index cache key: a hash of the base dataset's fingerprint, the selection config and the layout version."""
    text = f"{base_fingerprint}|{config.fingerprint()}|v{INDEX_VERSION}"
    return hashlib.sha256(text.encode()).hexdigest()[:20]


@dataclass(frozen=True, eq=False)
class SelectionIndex:
    """Candidate statistics of ``N`` base samples, ``K`` candidates in all (CSR layout).

    Attributes:
        offsets: ``(N + 1,)`` int64; sample ``i``'s pool is ``[offsets[i], offsets[i + 1])``.
        rows: ``(K,)`` int64 sample rows of the eligible vehicles.
        heading_deviation: ``(K,)`` float64, rad. displacement: ``(K,)`` float64, m.
        comfort_violations, ttc_violations: ``(K,)`` int64. passes_filters: ``(K,)`` bool.
        selection_weight: ``(K,)`` float64, the configured softmax score (``h`` by default).
        scene_ids: ``(N,)`` str. current_steps: ``(N,)`` int64 (scene step of each sample).
        expert_heading_deviation, expert_displacement: ``(N,)`` float64 (rad, m).
        expert_comfort_violations, expert_ttc_violations: ``(N,)`` int64.
        observed_offsets: ``(N + 1,)`` int64 into observed_heading_deviation ``(V,)`` float64, rad
            (every non-expert vehicle observed over the whole history; the paper's Fig. 3).
        config: the :class:`SelectionConfig` it was built with.
        from_cache: whether it was read from the disk cache rather than computed.
    """

    offsets: np.ndarray
    rows: np.ndarray
    heading_deviation: np.ndarray
    displacement: np.ndarray
    comfort_violations: np.ndarray
    ttc_violations: np.ndarray
    passes_filters: np.ndarray
    selection_weight: np.ndarray
    scene_ids: np.ndarray
    current_steps: np.ndarray
    expert_heading_deviation: np.ndarray
    expert_displacement: np.ndarray
    expert_comfort_violations: np.ndarray
    expert_ttc_violations: np.ndarray
    observed_offsets: np.ndarray
    observed_heading_deviation: np.ndarray
    config: SelectionConfig
    from_cache: bool = False

    def __len__(self) -> int:
        return len(self.offsets) - 1

    @property
    def pool_sizes(self) -> np.ndarray:
        """``(N,)`` int64 number of eligible vehicles of each sample."""
        return np.diff(self.offsets)

    @property
    def candidate_sample(self) -> np.ndarray:
        """``(K,)`` int64 base index of each candidate."""
        return np.repeat(np.arange(len(self), dtype=np.int64), self.pool_sizes)

    def stats_of(self, i: int) -> CandidateStats:
        """Sample ``i``'s statistics as a :class:`CandidateStats` (views into the flat arrays)."""
        a, b = int(self.offsets[i]), int(self.offsets[i + 1])
        oa, ob = int(self.observed_offsets[i]), int(self.observed_offsets[i + 1])
        return CandidateStats(
            **{name: getattr(self, name)[a:b] for name in _POOL_FIELDS},
            **{name: getattr(self, name)[i].item() for name in _EXPERT_FIELDS},
            observed_heading_deviation=self.observed_heading_deviation[oa:ob],
        )

    # ---- building -------------------------------------------------------------------------------------------------

    @classmethod
    def build(
        cls,
        base,
        config: SelectionConfig = _DEFAULT_CONFIG,
        *,
        num_workers: int = 0,
        cache_dir: str | os.PathLike | None = None,
        progress: bool = True,
        chunk_size: int | None = None,
    ) -> SelectionIndex:
        """Index of ``base`` (a map-style dataset of scene-frame samples, expert in row 0).

        With ``cache_dir`` the result is read from / written to
        ``<cache_dir>/selection-index-<key>.npz`` (``base`` then needs a
        ``fingerprint()``); an unreadable cache file is reported with a warning
        and rebuilt. ``num_workers > 0`` runs the pass in that many processes.
        """
        path = None
        if cache_dir is not None:
            if not hasattr(base, "fingerprint"):
                raise TypeError(f"cache_dir needs a base dataset with fingerprint(); {type(base).__name__} has none")
            path = Path(cache_dir) / f"selection-index-{cache_key(base.fingerprint(), config)}.npz"
            if path.exists():
                try:
                    return cls.load(path, config)
                except Exception as exc:  # a corrupt cache is reported and rebuilt
                    warnings.warn(f"selection index cache '{path}' is unreadable ({exc}); rebuilding it", stacklevel=2)
        arrays = cls._compute(base, config, num_workers, progress, chunk_size)
        index = cls(**arrays, config=config)
        if path is not None:
            index.save(path)
        return index

    @staticmethod
    def _compute(base, config: SelectionConfig, num_workers: int, progress: bool, chunk_size: int | None) -> dict:
        n = len(base)
        bar = tqdm(total=n, desc="selection index", unit="sample", disable=not progress or n == 0)
        try:
            if num_workers <= 0 or n == 0:
                parts = [_compute_range(base, config, 0, n, bar)]
            else:
                size = chunk_size or max(1, min(256, -(-n // (4 * num_workers))))
                bounds = [(s, min(n, s + size)) for s in range(0, n, size)]
                methods = multiprocessing.get_all_start_methods()
                ctx = multiprocessing.get_context("fork" if "fork" in methods else None)
                parts = []
                with ProcessPoolExecutor(
                    num_workers, mp_context=ctx, initializer=_init_worker, initargs=(base, config)
                ) as pool:
                    for part in pool.map(_worker_range, bounds):
                        parts.append(part)
                        bar.update(len(part["counts"]))
        finally:
            bar.close()
        return _merge(parts)

    # ---- disk cache -----------------------------------------------------------------------------------------------

    def save(self, path: str | os.PathLike) -> Path:
        """Write the index to ``path`` (``.npz``) atomically."""
        header = json.dumps({"version": INDEX_VERSION, "config": self.config.fingerprint()})
        payload = {name: getattr(self, name) for name in _ARRAYS}
        payload["__header__"] = np.frombuffer(header.encode(), np.uint8)
        return write_npz_atomic(path, payload)

    @classmethod
    def load(cls, path: str | os.PathLike, config: SelectionConfig) -> SelectionIndex:
        """Read an index written by :meth:`save`; raises ``ValueError`` naming the file if it is corrupt or stale."""
        with np.load(path, allow_pickle=False) as npz:
            header = json.loads(bytes(npz["__header__"]).decode())
            if header.get("version") != INDEX_VERSION or header.get("config") != config.fingerprint():
                raise ValueError(f"'{path}': index version/config {header} does not match this build")
            arrays = {name: npz[name] for name in _ARRAYS}
        n, k = len(arrays["offsets"]) - 1, len(arrays["rows"])
        ok = (
            n >= 0
            and arrays["offsets"][0] == 0
            and arrays["offsets"][-1] == k
            and all(len(arrays[f]) == k for f in _POOL_FIELDS)
            and all(len(arrays[f]) == n for f in ("scene_ids", "current_steps", *_EXPERT_FIELDS))
            and len(arrays["observed_offsets"]) == n + 1
            and arrays["observed_offsets"][-1] == len(arrays["observed_heading_deviation"])
        )
        if not ok:
            raise ValueError(f"'{path}': inconsistent array lengths")
        return cls(**arrays, config=config, from_cache=True)
