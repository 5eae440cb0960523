"""Seed statistics and the paired bootstrap CI of a variant's gain over its baseline."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class PairedDifference:
    """Mean difference (variant - baseline) and its bootstrap CI, in the scores' units; ``per_seed`` holds
    each shared seed's mean difference (seed order), the training-run spread the CI does not resample."""

    mean: float
    low: float
    high: float
    num_seeds: int
    num_scenarios: int
    per_seed: tuple[float, ...] = ()

    @property
    def verdict(self) -> str:
        """``better`` / ``worse`` when the CI excludes 0, else ``inconclusive``."""
        if self.low > 0:
            return "better"
        if self.high < 0:
            return "worse"
        return "inconclusive"


def mean_std(values: np.ndarray) -> tuple[float, float]:
    """Mean and sample standard deviation (ddof=1; 0 for a single value) of ``(S,)`` seed results."""
    values = np.asarray(values, float)
    if len(values) == 0:
        return float("nan"), float("nan")
    return float(values.mean()), float(values.std(ddof=1)) if len(values) > 1 else 0.0


def paired_bootstrap(
    variant: Mapping[int, Mapping[str, float]],
    baseline: Mapping[int, Mapping[str, float]],
    *,
    num_resamples: int = 20_000,
    confidence: float = 0.95,
    rng: np.random.Generator,
) -> PairedDifference:
    """Paired bootstrap of the mean per-scenario score difference, variant minus baseline.

    ``variant[seed][scenario_id]`` and ``baseline[seed][scenario_id]`` hold per-scenario
    scores of the same seed. Scenarios are paired within each seed (the same test
    scenarios are scored by both); each resample draws scenarios with replacement
    within every seed and averages the per-seed mean differences over seeds. 20,000 resamples keep the
    Monte Carlo error of the 2.5 % / 97.5 % quantiles near 0.1 score points at this project's test-set sizes
    (``benchmarks/bootstrap_precision.py``).
    """
    seeds = sorted(set(variant) & set(baseline))
    if not seeds:
        raise ValueError("no seed is shared by the variant and its baseline")
    diffs = []
    for seed in seeds:
        ids = sorted(set(variant[seed]) & set(baseline[seed]))
        if not ids:
            raise ValueError(f"seed {seed}: no test scenario is shared by the variant and its baseline")
        diffs.append(np.asarray([variant[seed][i] - baseline[seed][i] for i in ids], float))
    point = float(np.mean([d.mean() for d in diffs]))
    boot = np.zeros(num_resamples)
    for d in diffs:
        picks = rng.integers(0, len(d), size=(num_resamples, len(d)))
        boot += d[picks].mean(axis=1)
    boot /= len(diffs)
    alpha = (1.0 - confidence) / 2.0
    low, high = np.quantile(boot, [alpha, 1.0 - alpha])
    per_seed = tuple(float(d.mean()) for d in diffs)
    return PairedDifference(point, float(low), float(high), len(seeds), int(sum(len(d) for d in diffs)), per_seed)
