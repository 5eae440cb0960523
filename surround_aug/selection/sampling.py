"""Sampling without replacement (paper Eq. 4: SWR(p_tau, N_s)) with the Gumbel-top-k trick."""

from __future__ import annotations

import numpy as np


def sample_without_replacement(p: np.ndarray, k: int, rng: np.random.Generator) -> np.ndarray:
    """Draw ``min(k, #nonzero p)`` distinct indices into ``p`` without replacement.

    Gumbel-top-k: the indices of the ``k`` largest ``log p_i + G_i`` (``G_i`` i.i.d.
    standard Gumbel), in decreasing order, are distributed exactly as ``k`` successive
    draws without replacement (Plackett-Luce): first with ``p``, then renormalised over
    the rest. ``p`` need not be normalised; zero entries are never drawn.

    Args:
        p: ``(K,)`` non-negative, finite weights.
        k: number of draws, ``>= 0``.
        rng: the explicit generator (one random number per entry is consumed).

    Returns:
        ``(min(k, #nonzero p),)`` int64, in draw order.
    """
    p = np.asarray(p, float)
    if p.ndim != 1:
        raise ValueError(f"p must be (K,), got shape {p.shape}")
    if k < 0:
        raise ValueError(f"k must be >= 0, got {k}")
    if not np.isfinite(p).all() or (p < 0).any():
        raise ValueError("probabilities must be finite and non-negative")
    nonzero = np.flatnonzero(p > 0)
    n = min(int(k), len(nonzero))
    if n == 0:
        return np.zeros(0, np.int64)
    keys = np.log(p[nonzero]) + rng.gumbel(size=len(nonzero))
    top = np.argsort(-keys, kind="stable")[:n]
    return nonzero[top].astype(np.int64)
