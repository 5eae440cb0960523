"""One pass over a sample: the eligible pool and every statistic the selection needs."""

from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, field
from typing import Literal

import numpy as np

from surround_aug.datatypes.enums import AgentType
from surround_aug.datatypes.sample import Sample
from surround_aug.selection.criteria import WEIGHTS, WeightName, selection_weight
from surround_aug.selection.eligibility import eligible_mask
from surround_aug.selection.filters import FilterConfig, comfort_violations, displacement, ttc_violations
from surround_aug.selection.sampling import sample_without_replacement
from surround_aug.selection.weights import heading_deviation, selection_probabilities


@dataclass(frozen=True)
class SelectionConfig:
    """Eq. 1 parameters, the filters and the selection weight. ``fingerprint()`` keys the index cache.

    ``weight`` is the softmax's score: the paper's ``heading_deviation`` (rad), or, beyond
    the paper, ``jerk`` (m/s^2) or ``interaction`` (s); see :mod:`surround_aug.selection.criteria`.
    """

    radius: float = 50.0
    observed: Literal["history", "window"] = "window"
    drivable_tolerance: float = 0.5
    filters: FilterConfig = field(default_factory=FilterConfig)
    weight: WeightName = "heading_deviation"

    def __post_init__(self) -> None:
        if self.weight not in WEIGHTS:
            raise ValueError(f"weight must be one of {WEIGHTS}, got {self.weight!r}")
        if self.observed not in ("history", "window"):
            raise ValueError(f"observed must be 'history' or 'window', got {self.observed!r}")
        if not self.radius > 0:
            raise ValueError(f"radius must be > 0 m, got {self.radius}")
        if not self.drivable_tolerance >= 0:
            raise ValueError(f"drivable_tolerance must be >= 0 m, got {self.drivable_tolerance}")

    def to_dict(self) -> dict:
        """Plain JSON-able fields (``filters.enabled`` as a sorted list)."""
        d = asdict(self)
        d["filters"]["enabled"] = sorted(self.filters.enabled)
        return d

    def fingerprint(self) -> str:
        """Stable 16-hex-digit hash of every field (same on every run and machine)."""
        text = json.dumps(self.to_dict(), sort_keys=True, separators=(",", ":"))
        return hashlib.sha256(text.encode()).hexdigest()[:16]


@dataclass(frozen=True, eq=False)
class CandidateStats:
    """The eligible pool of one sample and its history statistics (``t in 0..T_H-1``).

    Attributes:
        rows: ``(K,)`` int64 sample rows of the Eq.-1-eligible vehicles.
        heading_deviation: ``(K,)`` float64, rad, ``h_i``.
        displacement: ``(K,)`` float64, m, ``d_i``.
        comfort_violations: ``(K,)`` int64, ``V_comf``.
        ttc_violations: ``(K,)`` int64, ``V_ttc``.
        passes_filters: ``(K,)`` bool, kept by the enabled filters (all True if none).
        expert_heading_deviation, expert_displacement: the expert's ``h`` (rad), ``d`` (m).
        expert_comfort_violations, expert_ttc_violations: the expert's ``V_comf``, ``V_ttc``.
        observed_heading_deviation: ``(V,)`` float64, rad, ``h`` of every non-expert vehicle
            observed over the whole history (eligible or not; the paper's Fig. 3).
        selection_weight: ``(K,)`` float64, the softmax score of the configured weight
            (equal to ``heading_deviation`` for the paper's default).
    """

    rows: np.ndarray
    heading_deviation: np.ndarray
    displacement: np.ndarray
    comfort_violations: np.ndarray
    ttc_violations: np.ndarray
    passes_filters: np.ndarray
    expert_heading_deviation: float
    expert_displacement: float
    expert_comfort_violations: int
    expert_ttc_violations: int
    observed_heading_deviation: np.ndarray
    selection_weight: np.ndarray

    @property
    def num_candidates(self) -> int:
        return len(self.rows)


def candidate_stats(sample: Sample, config: SelectionConfig) -> CandidateStats:
    """Eligible pool (Eq. 1) and ``h``, ``d``, ``V_comf``, ``V_ttc`` of the pool and of the expert.

    All statistics are over the history ``[0, T_H)`` of ``sample`` (any frame; the expert
    at ``sample.expert_row``). TTC is against every agent valid at that step.
    """
    elig = eligible_mask(
        sample, radius=config.radius, observed=config.observed, drivable_tolerance=config.drivable_tolerance
    )
    rows = np.flatnonzero(elig).astype(np.int64)
    e = sample.expert_row
    hist = slice(0, sample.window.history_steps)
    tr = sample.tracks
    valid = tr.valid[:, hist]
    scored = np.concatenate([rows, [e]]).astype(np.int64)  # pool, then the expert
    h_all = heading_deviation(np.where(valid, tr.heading[:, hist], 0.0), valid)
    disp = displacement(tr.position[scored, hist])
    comf = comfort_violations(
        tr.velocity[scored, hist],
        tr.heading[scored, hist],
        sample.dt,
        mode=config.filters.comfort_mode,
        valid=valid[scored],
    )
    ttc = ttc_violations(
        tr.position[:, hist],
        tr.heading[:, hist],
        tr.velocity[:, hist],
        tr.size[:, hist],
        valid,
        rows=scored,
        threshold=config.filters.ttc_threshold,
    )
    observed = (tr.agent_type == AgentType.VEHICLE) & valid.all(axis=1)
    observed[e] = False
    k = len(rows)
    return CandidateStats(
        rows=rows,
        heading_deviation=h_all[rows],
        displacement=disp[:k],
        comfort_violations=comf[:k],
        ttc_violations=ttc[:k],
        passes_filters=config.filters.passes(disp[:k], comf[:k], ttc[:k]),
        expert_heading_deviation=float(h_all[e]),
        expert_displacement=float(disp[k]),
        expert_comfort_violations=int(comf[k]),
        expert_ttc_violations=int(ttc[k]),
        observed_heading_deviation=h_all[observed],
        selection_weight=h_all[rows]
        if config.weight == "heading_deviation"
        else selection_weight(
            config.weight,
            tr.position[:, hist],
            tr.heading[:, hist],
            tr.velocity[:, hist],
            tr.size[:, hist],
            valid,
            sample.dt,
            rows,
        ),
    )


def filtered_probabilities(stats: CandidateStats, tau: float) -> np.ndarray:
    """``(K,)`` ``p_tau`` over the pool's rows: softmax over the rows passing the filters, 0 elsewhere."""
    keep = stats.passes_filters
    p = np.zeros(stats.num_candidates)
    p[keep] = selection_probabilities(stats.selection_weight[keep], tau)
    return p


def select_rows(stats: CandidateStats, tau: float, n_s: int, rng: np.random.Generator) -> np.ndarray:
    """Per-scene draw (paper Eq. 4): up to ``n_s`` distinct sample rows, in draw order, ``(<= n_s,)`` int64.

    Exactly the contract's recipe: ``rows[keep][SWR(p_tau(w[keep]), n_s)]`` with ``w`` the
    configured selection weight (the paper's ``h`` by default).
    """
    keep = stats.passes_filters
    p = selection_probabilities(stats.selection_weight[keep], tau)
    return stats.rows[keep][sample_without_replacement(p, n_s, rng)]
