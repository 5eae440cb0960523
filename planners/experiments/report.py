"""Tables and figures from an experiment folder, built from what was run and nothing else."""

from __future__ import annotations

import csv
import json
import zlib
from collections import defaultdict
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

from planners.experiments.statistics import mean_std, paired_bootstrap
from planners.experiments.validation import best_validation

#: Table I columns: result.json summary key -> column title.
TABLE_COLUMNS = {
    "score": "Score",
    "collisions": "Collisions",
    "ttc": "TTC",
    "drivable": "Drivable",
    "comfort": "Comfort",
    "progress": "Progress",
}
#: Augmentation settings of a variant (cell ``params``) that ablation figures put on the x axis.
SETTING_KEYS = ("policy", "n_s", "tau", "filters", "selection_weight")
#: Open-loop validation columns (best checkpoint, non-augmented validation scenes): key -> column title.
OPEN_LOOP_KEYS = {
    "val_top1_ade": "val top-1 ADE (m)",
    "val_top1_fde": "val top-1 FDE (m)",
    "val_min_ade": "val minADE (m)",
    "val_min_fde": "val minFDE (m)",
    "val_miss_rate": "val miss rate",
}
# (Top-1 = the argmax candidate, what pure-learning inference drives; cells logged before it have no such key.)

#: Suffix of the variant name of a post-processing cell's second, pure-learning, closed-loop test.
PURE_LEARNING = " (pure learning)"


def _scenario_scores(path: Path) -> dict[str, float]:
    """``scenario_id -> score`` of a per-scenario CSV (empty when the file is not there)."""
    if not path.is_file():
        return {}
    with path.open() as fh:
        return {row["scenario_id"]: float(row["score"]) for row in csv.DictReader(fh)}


def pure_learning_cell(cell: dict[str, Any], folder: Path) -> dict[str, Any] | None:
    """The pure-learning closed-loop test of a post-processing cell (``closed_loop_pure_learning``, same
    checkpoint) as a cell of its own: variant ``<variant> (pure learning)``, its per-scenario scores from
    ``scenarios_pure_learning.csv``, no open-loop record (the same as the cell's), ``derived_from`` the cell id;
    None when the cell has no such test."""
    pure = cell.get("closed_loop_pure_learning")
    if not pure:
        return None
    derived = {
        "cell_id": f"{cell['cell_id']}+pure_learning",
        "variant": cell["variant"] + PURE_LEARNING,
        "axes": cell["axes"],
        "params": {**cell.get("params", {}), "post_processing": False},
        "summary": pure["summary"],
        "closed_loop": pure,
        "timing": {"total_s": float(pure.get("test_s", 0.0))},
        "hardware": cell.get("hardware", {}),
        "code": pure.get("code"),
        "open_loop": {},
        "scenario_scores": _scenario_scores(folder / "scenarios_pure_learning.csv"),
        "derived_from": cell["cell_id"],
    }
    if "reused_from" in cell:
        derived["reused_from"] = cell["reused_from"]
    return derived


def load_cells(folder: Path) -> list[dict[str, Any]]:
    """Every finished cell's ``result.json`` plus its per-scenario scores (``scenario_id -> score``) and its
    ``open_loop`` validation record (from its training log, or the log of the cell it was reused from, when
    ``result.json`` predates that field; ``reused_from`` is read from the working directory, as the runner
    wrote it; None when neither log is there); after each post-processing cell with a pure-learning test, that
    test as a cell (:func:`pure_learning_cell`)."""
    cells = []
    for result in sorted(Path(folder).glob("cells/*/result.json")):
        data = json.loads(result.read_text())
        data["scenario_scores"] = _scenario_scores(result.parent / "scenarios.csv")
        if data.get("open_loop") is None:  # cells run before result.json kept it: read their own log
            source = Path(data["reused_from"]) if "reused_from" in data else result.parent
            data["open_loop"] = best_validation(source)
        cells.append(data)
        pure = pure_learning_cell(data, result.parent)
        if pure is not None:
            cells.append(pure)
    return cells


def _group_key(cell: dict[str, Any]) -> tuple:
    axes = {k: v for k, v in cell["axes"].items() if k != "seed"}
    return (cell["variant"], tuple(sorted(axes.items())))


def _by_seed(members: list[dict[str, Any]], value: Callable[[dict[str, Any]], Any]) -> dict[int, Any]:
    """``seed -> value(cell)`` over the cells whose value is not None."""
    return {m["axes"].get("seed", 0): v for m in members if (v := value(m)) is not None}


def inference_of(cell: dict[str, Any]) -> str:
    """Which inference a learned planner's closed-loop cell drove: ``post-processing`` (PLUTO's) or ``pure
    learning`` (the argmax candidate), as its closed-loop summary records it; a cell from before the summary
    recorded it drove the argmax unless its settings asked for post-processing."""
    recorded = (cell.get("closed_loop") or {}).get("inference")
    if recorded:
        return str(recorded)
    return "post-processing" if (cell.get("params") or {}).get("post_processing") else "pure learning"


def summarize(
    cells: list[dict[str, Any]],
    baseline: str = "baseline",
    seed: int = 0,
    baseline_at: Mapping[str, Any] | None = None,
) -> list[dict[str, Any]]:
    """One row per (variant, axes without seed): mean ± std over seeds of every Table I column,
    and the paired bootstrap 95 % CI of the score difference from the baseline at the same axes.

    ``baseline_at`` overrides axes of the baseline each row is paired with (same seed, same test
    scenarios), e.g. ``{"size": 10000}`` compares every size with the 10K baseline (the paper's "10 % of
    the data" claim).

    A pure-learning row (``<variant> (pure learning)``, :func:`pure_learning_cell`) is paired with the baseline's
    pure-learning row (the same inference), and the baseline's own with the baseline (what pure learning loses
    against post-processing on the same checkpoints)."""
    groups: dict[tuple, list[dict[str, Any]]] = defaultdict(list)
    for cell in cells:
        groups[_group_key(cell)].append(cell)
    rows = []
    for (variant, axes), members in sorted(groups.items(), key=lambda kv: (kv[0][1], kv[0][0] != baseline, kv[0][0])):
        row: dict[str, Any] = {"variant": variant, **dict(axes), "seeds": len(members)}
        params = members[0].get("params", {})
        row["inference"] = inference_of(members[0])
        if params.get("augment"):
            # "inf" as a string: summary.json stays strict JSON (no Infinity literal).
            row["settings"] = {
                k: "inf" if params[k] == float("inf") else params[k] for k in SETTING_KEYS if k in params
            }
        for key in TABLE_COLUMNS:
            vals = np.asarray([m["summary"][key] for m in members if key in m["summary"]], float) * 100.0
            row[key], row[f"{key}_std"] = mean_std(vals)
        row["wall_s"] = float(sum(m.get("timing", {}).get("total_s", 0.0) for m in members))
        logged = [m["open_loop"] for m in members if m.get("open_loop")]
        if logged:
            row["open_loop"] = {"seeds": len(logged)} | {
                key: list(mean_std(np.asarray([o[key] for o in logged], float)))
                for key in OPEN_LOOP_KEYS
                if all(key in o for o in logged)
            }
        base_axes = tuple(sorted({**dict(axes), **baseline_at}.items())) if baseline_at else axes
        reference = baseline
        if variant.endswith(PURE_LEARNING) and variant != baseline + PURE_LEARNING:
            reference = baseline + PURE_LEARNING
        base = groups.get((reference, base_axes))
        if "open_loop" in row and base and base_axes == axes and variant != reference:
            # Same axes, same seed: the same validation scenes, so the ADE difference is paired.
            base_ade = _by_seed(base, lambda m: (m.get("open_loop") or {}).get("val_min_ade"))
            own_ade = _by_seed(members, lambda m: (m.get("open_loop") or {}).get("val_min_ade"))
            row["open_loop"]["delta_min_ade_by_seed"] = [
                own_ade[s] - base_ade[s] for s in sorted(own_ade) if s in base_ade
            ]
        if reference != baseline:
            row["against"] = reference
        if (variant, axes) != (reference, base_axes) and base:
            by_seed_v = _by_seed(members, lambda m: m["scenario_scores"] or None)
            by_seed_b = _by_seed(base, lambda m: m["scenario_scores"] or None)
            try:
                # One generator per comparison, from (seed, what the variant is, axes): a row's CI does not
                # depend on which other variants are in the folder, nor on the name a grid gives the variant
                # (the same cells reused under two names get the same CI).
                what = json.dumps(row["settings"], sort_keys=True) if "settings" in row else variant
                # Against the baseline at other axes: another comparison, another generator; at the same axes
                # the same comparison (and CI) as without ``baseline_at``.
                against = f"|vs {sorted(base_axes)}" if base_axes != axes else ""
                key = zlib.crc32(f"{what}|{sorted(axes)}{against}".encode())
                diff = paired_bootstrap(by_seed_v, by_seed_b, rng=np.random.default_rng([seed, key]))
            except ValueError:
                diff = None
            if diff is not None:
                row.update(
                    delta=diff.mean * 100,
                    delta_low=diff.low * 100,
                    delta_high=diff.high * 100,
                    verdict=diff.verdict,
                    delta_by_seed=[d * 100 for d in diff.per_seed],
                )
        rows.append(row)
    return rows


_NON_AXIS_KEYS = (
    set(TABLE_COLUMNS)
    | {f"{k}_std" for k in TABLE_COLUMNS}
    | {"variant", "seeds", "wall_s", "delta", "delta_low", "delta_high", "verdict", "settings", "delta_by_seed"}
    | {"inference", "against"}
    | {"open_loop"}
)


def _axis_keys(rows: list[dict[str, Any]]) -> list[str]:
    """The grid axes the rows are split by (every row key that is not a result column), sorted."""
    return sorted({k for r in rows for k in r} - _NON_AXIS_KEYS)


def markdown_table(rows: list[dict[str, Any]]) -> str:
    """Rows as a Markdown table in the paper's Table I columns (x100), with the Δ-score CI and each seed's Δ."""
    axis_keys = _axis_keys(rows)
    head = axis_keys + ["variant", "inference", "seeds"] + list(TABLE_COLUMNS.values())
    head += ["Δ score (95 % CI)", "Δ per seed", "wall (s)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        cells = [str(r.get(k, "")) for k in axis_keys] + [r["variant"], r.get("inference", ""), str(r["seeds"])]
        cells += [f"{r[k]:.2f} ± {r[f'{k}_std']:.2f}" for k in TABLE_COLUMNS]
        if "delta" in r:
            cells.append(f"{r['delta']:+.2f} [{r['delta_low']:+.2f}, {r['delta_high']:+.2f}] {r['verdict']}")
            cells.append(" / ".join(f"{d:+.1f}" for d in r["delta_by_seed"]))
        else:
            cells += ["", ""]
        cells.append(f"{r['wall_s']:.0f}")
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def open_loop_table(rows: list[dict[str, Any]]) -> str | None:
    """The rows' open-loop validation at the best checkpoint (mean ± std over the seeds that logged it, and
    each seed's minADE minus the baseline's on the same validation scenes) as a Markdown table; None when no
    row has it."""
    rows = [r for r in rows if "open_loop" in r]
    if not rows:
        return None
    axis_keys = _axis_keys(rows)
    head = axis_keys + ["variant", "seeds"] + list(OPEN_LOOP_KEYS.values()) + ["Δ minADE per seed (m)"]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for r in rows:
        ol = r["open_loop"]
        cells = [str(r.get(k, "")) for k in axis_keys] + [r["variant"], str(ol["seeds"])]
        cells += [f"{ol[k][0]:.3f} ± {ol[k][1]:.3f}" if k in ol else "n/a" for k in OPEN_LOOP_KEYS]
        cells.append(" / ".join(f"{d:+.2f}" for d in ol.get("delta_min_ade_by_seed", [])))
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _pyplot():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def _save_score_figure(fig, ax, path: Path, title: str, **legend: Any) -> Path:
    """Label the score axis, title, legend, save at 120 dpi and close."""
    ax.set_ylabel("CLS-NR x100 (mean ± std over seeds)")
    ax.set_title(title)
    ax.legend(**legend)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    _pyplot().close(fig)
    return path


def plot_against(rows: list[dict[str, Any]], axis: str, path: Path, title: str) -> Path | None:
    """Score (mean ± std) against a numeric axis, one line per variant; None if the axis does not vary."""
    plt = _pyplot()

    series: dict[str, list[tuple[float, float, float]]] = defaultdict(list)
    for r in rows:
        if axis in r:
            series[r["variant"]].append((float(r[axis]), r["score"], r["score_std"]))
    if not series or len({x for s in series.values() for x, _, _ in s}) < 2:
        return None
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for name, pts in sorted(series.items()):
        pts.sort()
        x, y, e = zip(*pts, strict=True)
        ax.errorbar(x, y, yerr=e, marker="o", capsize=3, label=name)
    if axis == "size":
        ax.set_xscale("log")
        ticks = sorted({x for pts in series.values() for x, _, _ in pts})
        ax.set_xticks(ticks, [f"{x:,.0f}" for x in ticks])
        ax.minorticks_off()
    ax.set_xlabel(axis)
    return _save_score_figure(fig, ax, path, title, fontsize=7)


def _setting_label(value: Any) -> str:
    return "inf (uniform)" if float(value) == float("inf") else str(value)


def plot_against_setting(
    rows: list[dict[str, Any]], key: str, path: Path, title: str, baseline: str = "baseline"
) -> Path | None:
    """Score (mean ± std) against one augmentation setting (``n_s``, ``tau``...) among variants whose
    other settings are equal, at each size; the baseline at that size as a dashed line. None if no group
    of variants differs in ``key`` alone (the paper's Fig. 4.2-4.3)."""
    plt = _pyplot()

    axis_keys = _axis_keys(rows)
    lines: dict[tuple, list[tuple[Any, float, float]]] = defaultdict(list)
    for r in rows:
        settings = r.get("settings")
        if not settings or key not in settings:
            continue
        others = tuple(sorted((k, str(v)) for k, v in settings.items() if k != key))
        lines[(tuple(r.get(k) for k in axis_keys), others)].append((settings[key], r["score"], r["score_std"]))
    lines = {k: v for k, v in lines.items() if len({x for x, _, _ in v}) >= 2}
    if not lines:
        return None
    values = sorted({x for pts in lines.values() for x, _, _ in pts}, key=float)
    fig, ax = plt.subplots(figsize=(5, 3.5))
    for (axes, others), pts in sorted(lines.items(), key=str):
        pts.sort(key=lambda p: float(p[0]))
        x = [values.index(v) for v, _, _ in pts]
        label = ", ".join([f"{k}={v}" for k, v in zip(axis_keys, axes, strict=True)] + [f"{k}={v}" for k, v in others])
        line = ax.errorbar(x, [p[1] for p in pts], yerr=[p[2] for p in pts], marker="o", capsize=3, label=label)
        base = [b for b in rows if b["variant"] == baseline and tuple(b.get(k) for k in axis_keys) == axes]
        if base:
            ax.axhline(base[0]["score"], ls="--", color=line[0].get_color(), lw=1)
    ax.set_xticks(range(len(values)))
    ax.set_xticklabels([_setting_label(v) for v in values])
    ax.set_xlabel(f"{key} (dashed: {baseline})")
    return _save_score_figure(fig, ax, path, title, fontsize=6)


def _natural_key(values: tuple) -> tuple:
    """Numbers before strings, numbers by value: groups ``size=300`` before ``size=1000``."""
    return tuple((0, float(v), "") if isinstance(v, (int, float)) else (1, 0.0, str(v)) for v in values)


def plot_variants(rows: list[dict[str, Any]], path: Path, title: str) -> Path:
    """Score (mean ± std over seeds) of every variant as bars, one group per setting of the other axes
    (the paper's ablation panels: N_s, tau, per-scene vs per-ego, filter sets)."""
    plt = _pyplot()

    axis_keys = _axis_keys(rows)
    groups = sorted({tuple(r.get(k) for k in axis_keys) for r in rows}, key=_natural_key)
    variants = list(dict.fromkeys(r["variant"] for r in rows))
    width = 0.8 / max(1, len(variants))
    fig, ax = plt.subplots(figsize=(max(5.0, 1.2 * len(groups) * len(variants) ** 0.5), 3.5))
    for j, name in enumerate(variants):
        xs, ys, es = [], [], []
        for g, key in enumerate(groups):
            match = [r for r in rows if r["variant"] == name and tuple(r.get(k) for k in axis_keys) == key]
            if match:
                xs.append(g + (j - (len(variants) - 1) / 2) * width)
                ys.append(match[0]["score"])
                es.append(match[0]["score_std"])
        ax.bar(xs, ys, width, yerr=es, capsize=2, label=name)
    ax.set_xticks(range(len(groups)))
    ax.set_xticklabels(
        [", ".join(f"{k}={v}" for k, v in zip(axis_keys, key, strict=True)) for key in groups], fontsize=7
    )
    return _save_score_figure(fig, ax, path, title, fontsize=6, ncol=2)


def build_report(
    folder: Path,
    baseline: str = "baseline",
    out: Path | None = None,
    baseline_at: Mapping[str, Any] | None = None,
) -> Path:
    """Write ``report.md``, ``summary.json`` and figures into ``out`` (default ``folder``); returns the
    Markdown path. ``baseline`` names the variant every other is compared with; ``baseline_at`` fixes
    axes of that baseline (see :func:`summarize`)."""
    folder = Path(folder)
    out = folder if out is None else Path(out)
    out.mkdir(parents=True, exist_ok=True)
    cells = load_cells(folder)
    if not cells:
        raise FileNotFoundError(f"no finished cell under {folder / 'cells'}")
    rows = summarize(cells, baseline, baseline_at=baseline_at)
    (out / "summary.json").write_text(json.dumps(rows, indent=1, default=float))
    at = "".join(f", {k} = {v}" for k, v in sorted((baseline_at or {}).items()))
    derived = [c for c in cells if "derived_from" in c]
    cells = [c for c in cells if "derived_from" not in c]
    head = f"{len(cells)} finished cells; Δ against `{baseline}`{at}."
    if derived:
        head += (
            f" {len(derived)} of them also drove their checkpoint with pure learning (rows `<variant>{PURE_LEARNING}`"
            f"; Δ against `{baseline}{PURE_LEARNING}`, and that row's against `{baseline}`)."
        )
    parts = [f"# Report: {folder.name}", "", head, ""]
    parts += [markdown_table(rows), ""]
    validation = open_loop_table(rows)
    if validation is not None:
        parts += ["Open-loop validation at the best checkpoint (validation scenes are never augmented):", ""]
        parts += [validation, ""]
    fig = plot_against(rows, "size", out / "score_vs_size.png", "score vs size")
    if fig is not None:
        parts.append(f"![score vs size]({fig.name})")
    for key in ("n_s", "tau"):
        fig = plot_against_setting(rows, key, out / f"score_vs_{key}.png", f"score vs {key}", baseline)
        if fig is not None:
            parts.append(f"![score vs {key}]({fig.name})")
    bars = plot_variants(rows, out / "score_by_variant.png", f"{folder.name}: score by variant")
    parts.append(f"![score by variant]({bars.name})")
    ran = [c for c in cells if "reused_from" not in c]
    total = sum(c.get("timing", {}).get("total_s", 0.0) for c in ran)
    total += sum(c["timing"]["total_s"] for c in derived if "reused_from" not in c)
    hardware = cells[0].get("hardware", {})
    parts += ["", f"Total wall time of the {len(ran)} cells run here: {total / 3600:.2f} h on {hardware}."]
    if len(ran) < len(cells):
        reused = sum(c.get("timing", {}).get("total_s", 0.0) for c in cells if "reused_from" in c)
        parts.append(
            f"{len(cells) - len(ran)} cells were copied from identical cells of other folders "
            f"(`--reuse`; their own runs took {reused / 3600:.2f} h)."
        )
    report = out / "report.md"
    report.write_text("\n".join(parts) + "\n")
    return report
