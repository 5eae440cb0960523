"""Seeded generators: every random draw is a pure function of (seed, epoch, index)."""

from __future__ import annotations

import numpy as np

#: The ``index`` slot of draws that concern the whole dataset rather than one item (per-ego sampling).
DATASET_DRAW = 2**63 - 1


def generator_for(seed: int, epoch: int, index: int) -> np.random.Generator:
    """A fresh ``np.random.Generator`` determined by ``(seed, epoch, index)`` (all non-negative ints)."""
    if seed < 0 or epoch < 0 or index < 0:
        raise ValueError(f"seed, epoch and index must be non-negative, got {(seed, epoch, index)}")
    return np.random.default_rng(np.random.SeedSequence([int(seed), int(epoch), int(index)]))
