"""``surround-aug stats``: the paper's selection figures and the numbers behind them.

(a) Fig. 3: histogram of the heading deviation ``h`` of every observed vehicle
against the vehicles the softmax draw selects (log-scale y).
(b) Fig. 6: TTC and comfort violation counts of the experts against the
surrounding (Eq.-1-eligible) vehicles.
Writes ``<prefix>_heading_hist.{png,csv}``, ``<prefix>_violations.{png,csv}`` and
``<prefix>_stats.json`` to ``--out``.
"""

from __future__ import annotations

import argparse
import csv
import json
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from surround_aug.commands.select import (
    add_selection_arguments,
    check_selection_args,
    iter_samples,
    load_from_args,
    select_sample,
    window_from_args,
)
from surround_aug.datatypes import SampleWindow, Scene
from surround_aug.selection import SelectionConfig

#: Histogram bins of ``h``, rad.
H_BIN_WIDTH = 0.1


def add_arguments(parser: argparse.ArgumentParser) -> None:
    add_selection_arguments(parser)
    parser.add_argument("--out", required=True, help="output folder for the PNGs, CSVs and JSON")
    parser.add_argument("--prefix", default="selection", help="file name prefix (default 'selection')")


@dataclass(frozen=True)
class SelectionSummary:
    """Per-vehicle arrays pooled over every sample.

    Attributes:
        observed_h: ``(V,)`` rad, every non-expert vehicle observed over a sample's history.
        sampled_h: ``(S,)`` rad, the selected vehicles.
        pool_h: ``(K,)`` rad, the Eq.-1 pool.
        expert_h: ``(E,)`` rad.
        expert_ttc, expert_comf: ``(E,)`` int violation counts of the experts.
        other_ttc, other_comf: ``(K,)`` int violation counts of the pool.
        other_passes: ``(K,)`` bool, kept by the enabled filters.
        history_steps: steps each count is over.
        pool_weight, sampled_weight: ``(K,)`` / ``(S,)`` the configured selection weight (its units).
        top_probability: ``(N,)`` the largest draw probability of each sample with a filter-passing vehicle
            (1 / pool size when uniform, near 1 when the softmax is peaked).
    """

    observed_h: np.ndarray
    sampled_h: np.ndarray
    pool_h: np.ndarray
    expert_h: np.ndarray
    expert_ttc: np.ndarray
    expert_comf: np.ndarray
    other_ttc: np.ndarray
    other_comf: np.ndarray
    other_passes: np.ndarray
    history_steps: int
    num_scenes: int
    num_samples: int
    pool_weight: np.ndarray
    sampled_weight: np.ndarray
    top_probability: np.ndarray


def summarize(
    scenes: Iterable[Scene],
    window: SampleWindow,
    config: SelectionConfig,
    tau: float,
    n_s: int,
    seed: int,
    limit: int | None = None,
) -> SelectionSummary:
    """One pass over every sample: pool statistics, expert statistics and the draws."""
    scenes = list(scenes)
    keys = ("obs", "samp", "pool", "eh", "et", "ec", "ot", "oc", "op", "pw", "sw", "pmax")
    acc: dict[str, list] = {k: [] for k in keys}
    n = 0
    for index, _, sample in iter_samples(scenes, window, limit):
        sel = select_sample(index, sample, config, tau, n_s, seed)
        st = sel.stats
        acc["obs"].append(st.observed_heading_deviation)
        picked = np.searchsorted(st.rows, sel.selected)
        acc["samp"].append(st.heading_deviation[picked])
        acc["pw"].append(st.selection_weight)
        acc["sw"].append(st.selection_weight[picked])
        if sel.probabilities.size and sel.probabilities.max() > 0:
            acc["pmax"].append([sel.probabilities.max()])
        acc["pool"].append(st.heading_deviation)
        acc["eh"].append([st.expert_heading_deviation])
        acc["et"].append([st.expert_ttc_violations])
        acc["ec"].append([st.expert_comfort_violations])
        acc["ot"].append(st.ttc_violations)
        acc["oc"].append(st.comfort_violations)
        acc["op"].append(st.passes_filters)
        n += 1
    cat = {k: np.concatenate(v) if v else np.zeros(0) for k, v in acc.items()}
    ints = {k: cat[k].astype(np.int64) for k in ("et", "ec", "ot", "oc")}
    return SelectionSummary(
        observed_h=cat["obs"].astype(float),
        sampled_h=cat["samp"].astype(float),
        pool_h=cat["pool"].astype(float),
        expert_h=cat["eh"].astype(float),
        expert_ttc=ints["et"],
        expert_comf=ints["ec"],
        other_ttc=ints["ot"],
        other_comf=ints["oc"],
        other_passes=cat["op"].astype(bool),
        history_steps=window.history_steps,
        num_scenes=len(scenes),
        num_samples=n,
        pool_weight=cat["pw"].astype(float),
        sampled_weight=cat["sw"].astype(float),
        top_probability=cat["pmax"].astype(float),
    )


def heading_histogram(summary: SelectionSummary, bin_width: float = H_BIN_WIDTH) -> dict[str, np.ndarray]:
    """Bin edges (rad) and counts and fractions of observed and sampled ``h``."""
    top = max(float(summary.observed_h.max(initial=0.0)), float(summary.sampled_h.max(initial=0.0)))
    edges = np.arange(0.0, top + 2 * bin_width, bin_width)
    obs, _ = np.histogram(summary.observed_h, edges)
    samp, _ = np.histogram(summary.sampled_h, edges)
    return {
        "edges": edges,
        "observed": obs,
        "sampled": samp,
        "observed_fraction": obs / max(1, obs.sum()),
        "sampled_fraction": samp / max(1, samp.sum()),
    }


def _rates(counts: np.ndarray, steps: int, limit: int) -> dict[str, float]:
    n = len(counts)
    return {
        "vehicles": n,
        "mean_violations": float(counts.mean()) if n else float("nan"),
        "violation_step_rate": float(counts.mean() / steps) if n else float("nan"),
        "fraction_with_any": float((counts > 0).mean()) if n else float("nan"),
        "fraction_over_limit": float((counts > limit).mean()) if n else float("nan"),
    }


def summary_numbers(summary: SelectionSummary, config: SelectionConfig, tau: float, n_s: int) -> dict:
    """The key numbers as a JSON-able dict."""
    s, f = summary, config.filters

    def q(x: np.ndarray) -> dict[str, float]:
        if not len(x):
            return {"n": 0}
        p = np.percentile(x, [50, 90, 99])
        return {"n": len(x), "mean": float(x.mean()), "p50": float(p[0]), "p90": float(p[1]), "p99": float(p[2])}

    return {
        "scenes": s.num_scenes,
        "samples": s.num_samples,
        "history_steps": s.history_steps,
        "tau": tau,
        "n_s": n_s,
        "config": config.to_dict(),
        "fingerprint": config.fingerprint(),
        "h": {"observed": q(s.observed_h), "pool": q(s.pool_h), "sampled": q(s.sampled_h), "expert": q(s.expert_h)},
        "selection_weight": {
            "name": config.weight,
            "pool": q(s.pool_weight),
            "sampled": q(s.sampled_weight),
            "top_probability": q(s.top_probability),
        },
        "ttc": {
            "expert": _rates(s.expert_ttc, s.history_steps, f.k_ttc),
            "others": _rates(s.other_ttc, s.history_steps, f.k_ttc),
        },
        "comfort": {
            "mode": f.comfort_mode,
            "expert": _rates(s.expert_comf, s.history_steps, f.k_comf),
            "others": _rates(s.other_comf, s.history_steps, f.k_comf),
        },
        "pool_passing_filters": float(s.other_passes.mean()) if len(s.other_passes) else float("nan"),
    }


def _write_csv(path: Path, header: list[str], rows: Iterable[Iterable]) -> None:
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(header)
        w.writerows(rows)


def write_outputs(summary: SelectionSummary, numbers: dict, out: Path, prefix: str) -> list[Path]:
    """Write the two figures, their CSVs and the JSON; return the paths."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out.mkdir(parents=True, exist_ok=True)
    paths = []
    hist = heading_histogram(summary)
    p = out / f"{prefix}_heading_hist.csv"
    _write_csv(
        p,
        ["h_lo_rad", "h_hi_rad", "observed", "sampled", "observed_fraction", "sampled_fraction"],
        zip(
            hist["edges"][:-1],
            hist["edges"][1:],
            hist["observed"],
            hist["sampled"],
            hist["observed_fraction"],
            hist["sampled_fraction"],
            strict=True,
        ),
    )
    paths.append(p)
    fig, ax = plt.subplots(figsize=(6, 3.5))
    centers = 0.5 * (hist["edges"][:-1] + hist["edges"][1:])
    width = hist["edges"][1] - hist["edges"][0]
    ax.bar(centers, hist["observed_fraction"], width=width, alpha=0.6, label=f"observed (n={len(summary.observed_h)})")
    ax.bar(
        centers,
        hist["sampled_fraction"],
        width=width,
        alpha=0.6,
        label=f"sampled, tau={numbers['tau']} (n={len(summary.sampled_h)})",
    )
    ax.set_yscale("log")
    ax.set_xlabel("sum of absolute heading deviations h (rad)")
    ax.set_ylabel("fraction of vehicles")
    ax.legend()
    fig.tight_layout()
    p = out / f"{prefix}_heading_hist.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)

    steps = summary.history_steps
    bins = np.arange(steps + 2)
    rows = []
    counts = {}
    for kind, e, o in (
        ("ttc", summary.expert_ttc, summary.other_ttc),
        ("comfort", summary.expert_comf, summary.other_comf),
    ):
        ce, _ = np.histogram(e, bins)
        co, _ = np.histogram(o, bins)
        counts[kind] = (ce / max(1, ce.sum()), co / max(1, co.sum()))
        rows += [(kind, k, int(ce[k]), int(co[k])) for k in range(steps + 1)]
    p = out / f"{prefix}_violations.csv"
    _write_csv(p, ["metric", "violating_steps", "experts", "others"], rows)
    paths.append(p)
    fig, axes = plt.subplots(1, 2, figsize=(9, 3.5), sharey=True)
    for ax, kind, title in zip(axes, ("ttc", "comfort"), ("TTC violations", "comfort violations"), strict=True):
        fe, fo = counts[kind]
        x = np.arange(steps + 1)
        ax.bar(x - 0.2, fe, width=0.4, label=f"experts (n={len(summary.expert_ttc)})")
        ax.bar(x + 0.2, fo, width=0.4, label=f"surrounding (n={len(summary.other_ttc)})")
        ax.set_yscale("log")
        ax.set_xlabel(f"{title} over the {steps}-step history")
        ax.set_title(title)
    axes[0].set_ylabel("fraction of vehicles")
    axes[0].legend()
    fig.tight_layout()
    p = out / f"{prefix}_violations.png"
    fig.savefig(p, dpi=120)
    plt.close(fig)
    paths.append(p)

    p = out / f"{prefix}_stats.json"
    p.write_text(json.dumps(numbers, indent=2) + "\n")
    paths.append(p)
    return paths


def run(args: argparse.Namespace) -> int:
    config = check_selection_args(args, "stats")
    window = window_from_args(args)
    from surround_aug.commands.inspect import report_failures
    from surround_aug.io.load import LoadReport

    report = LoadReport()
    scenes = load_from_args(args, report)
    summary = summarize(scenes, window, config, args.tau, args.n_s, args.seed, args.limit)
    numbers = summary_numbers(summary, config, args.tau, args.n_s)
    for path in write_outputs(summary, numbers, Path(args.out), args.prefix):
        print(path)
    h, t, c, w = numbers["h"], numbers["ttc"], numbers["comfort"], numbers["selection_weight"]
    print(
        f"{numbers['samples']} samples from {numbers['scenes']} scenes; observed h mean "
        f"{h['observed'].get('mean', float('nan')):.3f} rad vs sampled {h['sampled'].get('mean', float('nan')):.3f}; "
        f"TTC violation step rate experts {t['expert']['violation_step_rate']:.4f} vs others "
        f"{t['others']['violation_step_rate']:.4f}; comfort ({c['mode']}) experts "
        f"{c['expert']['violation_step_rate']:.4f} vs others {c['others']['violation_step_rate']:.4f}; "
        f"weight {w['name']} pool mean {w['pool'].get('mean', float('nan')):.4g} vs sampled "
        f"{w['sampled'].get('mean', float('nan')):.4g}, top draw probability "
        f"{w['top_probability'].get('mean', float('nan')):.3f}"
    )
    return report_failures(report)
