"""Sampling policies: (selection index, seed, epoch) -> a deterministic draw plan.

:class:`PerScene` draws ``N_s`` vehicles without replacement from each
sample's own softmax (paper Eq. 4); :class:`PerEgo` draws ``N_e`` vehicles
without replacement from one softmax pooled over every filter-passing vehicle
of the dataset. A plan is three flat arrays; it is a pure function of
``(seed, epoch)`` and the index, and each per-scene draw depends only on
``(seed, epoch, base index)``. :class:`Adaptive` (beyond the paper) is per-scene
with ``N_s`` raised for samples whose expert behaviour is rare in the dataset.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from surround_aug.index import SelectionIndex
from surround_aug.rng import DATASET_DRAW, generator_for
from surround_aug.selection.sampling import sample_without_replacement
from surround_aug.selection.weights import selection_probabilities


@dataclass(frozen=True, eq=False)
class DrawPlan:
    """``M`` augmented items, sorted by base index (then draw order).

    Attributes:
        base_index: ``(M,)`` int64 base dataset item of each draw.
        row: ``(M,)`` int64 sample row of the selected vehicle.
        probability: ``(M,)`` float64 its selection probability under the policy.
    """

    base_index: np.ndarray
    row: np.ndarray
    probability: np.ndarray

    def __len__(self) -> int:
        return len(self.base_index)


def _check_tau(tau: float) -> None:
    if not (tau > 0 or math.isinf(tau)):
        raise ValueError(f"tau must be > 0 (math.inf for uniform), got {tau}")


def passing_counts(index: SelectionIndex) -> np.ndarray:
    """``(N,)`` int64 number of filter-passing candidates of each sample."""
    c = np.concatenate([[0], np.cumsum(index.passes_filters, dtype=np.int64)])
    return c[index.offsets[1:]] - c[index.offsets[:-1]]


@dataclass(frozen=True)
class PerScene:
    """``n_s`` vehicles per sample, without replacement, softmax of ``h / tau`` over its passing pool."""

    n_s: int = 1
    tau: float = 0.5

    def __post_init__(self) -> None:
        if self.n_s < 0:
            raise ValueError(f"n_s must be >= 0, got {self.n_s}")
        _check_tau(self.tau)

    def plan(self, index: SelectionIndex, seed: int, epoch: int) -> DrawPlan:
        """Each sample ``i`` with a non-empty passing pool: ``SWR(p_tau, n_s)``, ``generator_for(seed, epoch, i)``."""
        return _per_sample_plan(index, np.full(len(index), self.n_s, np.int64), self.tau, seed, epoch)


def _per_sample_plan(index: SelectionIndex, counts: np.ndarray, tau: float, seed: int, epoch: int) -> DrawPlan:
    """Draw ``counts[i]`` vehicles from sample ``i``'s passing pool (softmax of the weight / tau), without
    replacement, with ``generator_for(seed, epoch, i)``; samples with an empty pool or a zero count add nothing."""
    todo = np.flatnonzero((passing_counts(index) > 0) & (counts > 0))
    base, rows, probs = [], [], []
    for i in todo.tolist():
        a, b = index.offsets[i], index.offsets[i + 1]
        keep = index.passes_filters[a:b]
        p = selection_probabilities(index.selection_weight[a:b][keep], tau)
        picks = sample_without_replacement(p, int(counts[i]), generator_for(seed, epoch, i))
        rows.append(index.rows[a:b][keep][picks])
        probs.append(p[picks])
        base.append(np.full(len(picks), i, np.int64))
    if not base:
        return DrawPlan(np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0))
    return DrawPlan(np.concatenate(base), np.concatenate(rows).astype(np.int64), np.concatenate(probs))


@dataclass(frozen=True)
class Adaptive:
    """Beyond the paper: ``N_s`` rises where the experts' data is scarce.

    The dataset's expert heading deviations are binned ``bin_width`` (rad) wide; a sample whose expert's ``h`` falls in
    a bin holding a share ``f`` of the samples gets ``N_s = n_min + round((n_max - n_min)
    * (1 - f / f_max))``: routine behaviour (the most common bin) gets ``n_min``
    augmentations, the rarest behaviour up to ``n_max``. The paper found ``N_s = 2``
    best at 1K scenarios and ``N_s = 1`` at 10K; this spends the extra draws where
    the expert data is thinnest. Draws are then per-scene (paper Eq. 4).
    """

    n_min: int = 1
    n_max: int = 2
    tau: float = 0.5
    bin_width: float = 0.1

    def __post_init__(self) -> None:
        if not 0 <= self.n_min <= self.n_max:
            raise ValueError(f"need 0 <= n_min <= n_max, got {self.n_min}, {self.n_max}")
        if not self.bin_width > 0:
            raise ValueError(f"bin_width must be > 0 rad, got {self.bin_width}")
        _check_tau(self.tau)

    def counts(self, index: SelectionIndex) -> np.ndarray:
        """``(N,)`` int64 ``N_s`` of each sample."""
        if len(index) == 0:
            return np.zeros(0, np.int64)
        bins = np.floor(np.asarray(index.expert_heading_deviation) / self.bin_width).astype(np.int64)
        _, inverse, freq = np.unique(bins, return_inverse=True, return_counts=True)
        share = freq[inverse] / freq.max()
        return (self.n_min + np.round((self.n_max - self.n_min) * (1.0 - share))).astype(np.int64)

    def plan(self, index: SelectionIndex, seed: int, epoch: int) -> DrawPlan:
        return _per_sample_plan(index, self.counts(index), self.tau, seed, epoch)


@dataclass(frozen=True)
class PerEgo:
    """``n_e`` vehicles from the whole dataset (default: one per expert sample), without replacement,
    softmax of ``h / tau`` pooled over every filter-passing vehicle of every sample."""

    n_e: int | None = None
    tau: float = 0.5

    def __post_init__(self) -> None:
        if self.n_e is not None and self.n_e < 0:
            raise ValueError(f"n_e must be >= 0 or None, got {self.n_e}")
        _check_tau(self.tau)

    def plan(self, index: SelectionIndex, seed: int, epoch: int) -> DrawPlan:
        """One Gumbel-top-k draw over the pooled softmax with ``generator_for(seed, epoch, DATASET_DRAW)``."""
        pool = np.flatnonzero(index.passes_filters)
        p = selection_probabilities(index.selection_weight[pool], self.tau) if len(pool) else np.zeros(0)
        n_e = len(index) if self.n_e is None else self.n_e
        picks = sample_without_replacement(p, n_e, generator_for(seed, epoch, DATASET_DRAW))
        cand = pool[picks]
        base = index.candidate_sample[cand]
        order = np.argsort(base, kind="stable")
        return DrawPlan(base[order], index.rows[cand][order], p[picks][order])
