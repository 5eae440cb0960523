"""Vehicle selection (paper Sec. III.C): eligibility, heading-deviation weights, filters, sampling."""

from surround_aug.selection.candidates import (
    CandidateStats,
    SelectionConfig,
    candidate_stats,
    filtered_probabilities,
    select_rows,
)
from surround_aug.selection.eligibility import eligible_mask, observed_steps
from surround_aug.selection.filters import (
    COMFORT_SIGNALS,
    FILTER_NAMES,
    FilterConfig,
    comfort_exceedances,
    comfort_signals,
    comfort_step_violations,
    comfort_violations,
    displacement,
    in_lane_ttc,
    ttc_violations,
)
from surround_aug.selection.sampling import sample_without_replacement
from surround_aug.selection.weights import heading_deviation, selection_probabilities

__all__ = [
    "COMFORT_SIGNALS",
    "FILTER_NAMES",
    "CandidateStats",
    "FilterConfig",
    "SelectionConfig",
    "candidate_stats",
    "comfort_exceedances",
    "comfort_signals",
    "comfort_step_violations",
    "comfort_violations",
    "displacement",
    "eligible_mask",
    "filtered_probabilities",
    "heading_deviation",
    "in_lane_ttc",
    "observed_steps",
    "sample_without_replacement",
    "select_rows",
    "selection_probabilities",
    "ttc_violations",
]
