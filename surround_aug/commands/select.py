"""``surround-aug select``: each sample's expert, eligible pool (h, d, V_comf, V_ttc, p, pass) and the draw.

Also home of the selection options shared with ``surround-aug stats`` and of the
sample iteration both use.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from collections.abc import Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from surround_aug.commands.usage import usage_error
from surround_aug.datatypes import Sample, SampleWindow, Scene
from surround_aug.selection import (
    CandidateStats,
    FilterConfig,
    SelectionConfig,
    candidate_stats,
    filtered_probabilities,
    select_rows,
)
from surround_aug.selection.criteria import WEIGHTS
from surround_aug.windows import make_sample, sample_steps


def add_selection_arguments(parser: argparse.ArgumentParser) -> None:
    """The options of ``select`` and ``stats``: scenes, window, Eq. 1, filters, softmax and draw."""
    parser.add_argument("paths", nargs="+", help="scene files or folders (any format surround_aug.io reads)")
    parser.add_argument("--tau", type=float, default=0.5, help="softmax temperature; 'inf' is uniform (default 0.5)")
    parser.add_argument("--n-s", type=int, default=1, help="vehicles drawn per sample, N_s (default 1)")
    parser.add_argument(
        "--selection-radius", type=float, default=50.0, help="Eq. 1 radius around the expert, m (default 50)"
    )
    parser.add_argument(
        "--filters", default="", help="comma list of disp,ttc,comf applied before the draw (default: none)"
    )
    parser.add_argument(
        "--selection-weight",
        choices=WEIGHTS,
        default="heading_deviation",
        help="the softmax's score: the paper's heading deviation (rad), or jerk (m/s^2) / interaction (s); "
        "tau is in its units (default heading_deviation)",
    )
    parser.add_argument("--d-min", type=float, default=3.0, help="displacement filter, m (default 3)")
    parser.add_argument("--k-comf", type=int, default=5, help="max comfort violations (default 5)")
    parser.add_argument("--k-ttc", type=int, default=0, help="max TTC violations (default 0)")
    parser.add_argument(
        "--comfort-mode",
        choices=("any", "all"),
        default="any",
        help="a step violates comfort if any bound (nuPlan, default) or all bounds (paper's literal ∧) are exceeded",
    )
    parser.add_argument(
        "--observed",
        choices=("history", "window"),
        default="window",
        help="Eq. 1 is checked over the history or the whole window (default window)",
    )
    parser.add_argument("--drivable-tolerance", type=float, default=0.5, help="m off the drivable area still on it")
    parser.add_argument(
        "--history-steps", type=int, default=21, help="history steps incl. the current one (default 21)"
    )
    parser.add_argument("--future-steps", type=int, default=80, help="future steps (default 80)")
    parser.add_argument("--stride", type=int, default=10, help="steps between samples of a scene (default 10)")
    parser.add_argument("--seed", type=int, default=0, help="draws use np.random.default_rng((seed, scene, step))")
    parser.add_argument("--limit", type=int, default=None, help="stop after N samples")
    from surround_aug.commands.inspect import add_on_error_argument

    add_on_error_argument(parser, "skip")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_selection_arguments(parser)
    parser.add_argument("--json", action="store_true", help="print one JSON object per sample")


def check_selection_args(args: argparse.Namespace, command: str) -> SelectionConfig:
    """The selection config of ``args``, or a one-line usage error (exit 2) before any data is read: a radius,
    window, stride, threshold, N_s, temperature or filter name that cannot be."""
    checks = (
        (args.selection_radius > 0, f"--selection-radius must be > 0 m, got {args.selection_radius:g}"),
        (
            args.history_steps >= 1,
            f"--history-steps must be >= 1 step (the current one included), got {args.history_steps}",
        ),
        (args.future_steps >= 1, f"--future-steps must be >= 1 step, got {args.future_steps}"),
        (args.stride >= 1, f"--stride must be >= 1 step, got {args.stride}"),
        (args.d_min >= 0, f"--d-min must be >= 0 m, got {args.d_min:g}"),
        (args.k_comf >= 0 and args.k_ttc >= 0, f"--k-comf and --k-ttc must be >= 0, got {args.k_comf}, {args.k_ttc}"),
        (args.n_s >= 1, f"--n-s must be >= 1 vehicle, got {args.n_s}"),
        (args.limit is None or args.limit >= 1, f"--limit must be >= 1 sample, got {args.limit}"),
        # as the API's policies: a temperature of 0 is refused everywhere (inf is uniform)
        (args.tau > 0 or math.isinf(args.tau), f"--tau must be > 0 or inf, got {args.tau:g}"),
    )
    for ok, message in checks:
        if not ok:
            usage_error(command, message)
    try:
        return selection_config_from_args(args)
    except ValueError as err:  # an unknown filter name: the valid ones are listed
        usage_error(command, f"--filters: {err}")


def selection_config_from_args(args: argparse.Namespace) -> SelectionConfig:
    filters = FilterConfig.parse(
        args.filters, d_min=args.d_min, k_comf=args.k_comf, k_ttc=args.k_ttc, comfort_mode=args.comfort_mode
    )
    return SelectionConfig(
        radius=args.selection_radius,
        observed=args.observed,
        drivable_tolerance=args.drivable_tolerance,
        filters=filters,
        weight=args.selection_weight,
    )


def window_from_args(args: argparse.Namespace) -> SampleWindow:
    return SampleWindow(history_steps=args.history_steps, future_steps=args.future_steps, stride=args.stride)


def load_from_args(args: argparse.Namespace, report=None) -> Iterator[Scene]:
    """The scenes under ``args.paths``, lazily (``surround_aug.io.load.load_scenes`` with ``args.on_error``; bad
    files recorded in ``report``, a :class:`~surround_aug.io.load.LoadReport`)."""
    from surround_aug.io.load import load_scenes  # the loaders' dispatcher (another module's concern)

    return load_scenes(args.paths, args.on_error, report)


def iter_samples(
    scenes: Iterable[Scene], window: SampleWindow, limit: int | None = None
) -> Iterator[tuple[int, Scene, Sample]]:
    """``(scene_index, scene, sample)`` for every valid current step (``sample_steps``), at most ``limit``."""
    count = 0
    for index, scene in enumerate(scenes):
        for step in sample_steps(scene, window):
            if limit is not None and count >= limit:
                return
            count += 1
            yield index, scene, make_sample(scene, int(step), window)


def draw_rng(seed: int, scene_index: int, current_step: int) -> np.random.Generator:
    """The explicit generator of one sample's draw."""
    return np.random.default_rng((seed, scene_index, current_step))


@dataclass(frozen=True, eq=False)
class SampleSelection:
    """One sample's pool statistics, probabilities and draw."""

    sample: Sample
    stats: CandidateStats
    probabilities: np.ndarray  # (K,) p_tau over the pool, 0 where a filter fails
    selected: np.ndarray  # (<= n_s,) int64 sample rows, in draw order
    filters: FilterConfig  # the active filters and thresholds the pool was judged by


def select_sample(
    scene_index: int, sample: Sample, config: SelectionConfig, tau: float, n_s: int, seed: int
) -> SampleSelection:
    stats = candidate_stats(sample, config)
    rng = draw_rng(seed, scene_index, sample.provenance.current_step)
    probabilities, selected = filtered_probabilities(stats, tau), select_rows(stats, tau, n_s, rng)
    return SampleSelection(sample, stats, probabilities, selected, config.filters)


def selection_record(sel: SampleSelection) -> dict:
    """JSON-able summary of one sample (track ids, rad, m, counts, probabilities)."""
    s, st = sel.sample, sel.stats
    ids = s.tracks.track_id
    failed = sel.filters.failing(st.displacement, st.comfort_violations, st.ttc_violations)
    return {
        "scene_id": s.provenance.scene_id,
        "current_step": s.provenance.current_step,
        "expert": {
            "track_id": str(ids[s.expert_row]),
            "h": st.expert_heading_deviation,
            "d": st.expert_displacement,
            "v_comf": st.expert_comfort_violations,
            "v_ttc": st.expert_ttc_violations,
        },
        "pool": [
            {
                "track_id": str(ids[r]),
                "h": float(st.heading_deviation[k]),
                "d": float(st.displacement[k]),
                "v_comf": int(st.comfort_violations[k]),
                "v_ttc": int(st.ttc_violations[k]),
                "p": float(sel.probabilities[k]),
                "passes": bool(st.passes_filters[k]),
                "failed_filters": [name for name, fails in failed.items() if fails[k]],
            }
            for k, r in enumerate(st.rows)
        ],
        "selected": [str(ids[r]) for r in sel.selected],
    }


def format_record(rec: dict) -> str:
    e = rec["expert"]
    lines = [
        f"scene {rec['scene_id']} step {rec['current_step']}: expert {e['track_id']} "
        f"h={e['h']:.3f} d={e['d']:.1f} V_comf={e['v_comf']} V_ttc={e['v_ttc']}; "
        f"pool {len(rec['pool'])}, selected {', '.join(rec['selected']) or '-'}",
    ]
    if rec["pool"]:
        lines.append(f"  {'track':>10} {'h rad':>8} {'d m':>7} {'V_comf':>6} {'V_ttc':>5} {'p':>8}  pass")
    chosen = set(rec["selected"])
    for v in rec["pool"]:
        mark = " *" if v["track_id"] in chosen else ""
        lines.append(
            f"  {v['track_id']:>10} {v['h']:8.3f} {v['d']:7.1f} {v['v_comf']:6d} {v['v_ttc']:5d} {v['p']:8.4f}  "
            f"{'yes' if v['passes'] else 'no (' + ', '.join(v['failed_filters']) + ')'}{mark}"
        )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    config = check_selection_args(args, "select")
    window = window_from_args(args)
    from surround_aug.commands.inspect import report_failures
    from surround_aug.io.load import LoadReport

    report = LoadReport()
    count, scenes = 0, set()
    for index, _, sample in iter_samples(load_from_args(args, report), window, args.limit):
        rec = selection_record(select_sample(index, sample, config, args.tau, args.n_s, args.seed))
        print(json.dumps(rec) if args.json else format_record(rec), flush=True)
        count += 1
        scenes.add(index)
    if not args.json:
        print(f"{count} sample(s) from {len(scenes)} scene(s); selection config {config.fingerprint()}")
    if count == 0 and report.lengths:
        short = sum(n < window.num_steps for n in report.lengths)
        print(
            f"no sample: {short} of {len(report.lengths)} scene(s) are shorter than the window's {window.num_steps} "
            f"steps ({window.history_steps} + {window.future_steps}); the longest has {max(report.lengths)}",
            file=sys.stderr,
        )
    return report_failures(report)
