"""Closed-loop result tables: per-scenario CSV, and the paper's Table I summary as Markdown + JSON."""

from __future__ import annotations

import csv
import json
from collections.abc import Sequence
from pathlib import Path

from planners.metrics.functional import SCENARIO_COLUMNS, aggregate_scores, scenario_columns

PER_SCENARIO_COLUMNS = ("scenario_id", "scenario_type", *SCENARIO_COLUMNS)
#: Table I column -> aggregate key (all x100).
TABLE_COLUMNS = {
    "Score": "cls_nr",
    "Collisions": "no_ego_at_fault_collisions",
    "TTC": "time_to_collision_within_bound",
    "Drivable": "drivable_area_compliance",
    "Comfort": "ego_is_comfortable",
    "Progress": "ego_progress_along_expert_route",
}


def write_per_scenario_csv(rows: Sequence[dict], path: str | Path) -> Path:
    """One row per scenario (id, type, every metric, CLS-NR, and ``speed_limit_known``: 0 where no lane on the
    ego's path has a limit, which nuPlan scores 1.0 for speed-limit compliance)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=PER_SCENARIO_COLUMNS, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            full = {**r, **scenario_columns(r)}  # a row of the old format gets its flag
            w.writerow({k: full.get(k, "unknown" if k == "scenario_type" else "") for k in PER_SCENARIO_COLUMNS})
    return path


def read_per_scenario_csv(path: str | Path) -> list[dict]:
    """Rows written by :func:`write_per_scenario_csv`, metrics as floats."""
    with Path(path).open() as f:
        return [
            {k: (v if k in ("scenario_id", "scenario_type") else float(v)) for k, v in row.items()}
            for row in csv.DictReader(f)
        ]


def summary(rows: Sequence[dict]) -> dict:
    """Table I numbers (x100), the raw aggregates, and the count of scenarios with a known speed limit."""
    agg = aggregate_scores(list(rows))
    speed_known = int(agg["num_scenarios"] - agg["scenarios_without_speed_limit"])
    return {
        "table": {col: 100.0 * agg[key] for col, key in TABLE_COLUMNS.items()},
        "aggregate": agg,
        "speed_limit_applicable_scenarios": speed_known,
    }


def summary_markdown(summaries: dict[str, dict]) -> str:
    """A Markdown table, one row per named summary (e.g. per experiment cell), Table I columns x100."""
    head = "| Run | " + " | ".join(TABLE_COLUMNS) + " | Scenarios |"
    sep = "|---|" + "---:|" * (len(TABLE_COLUMNS) + 1)
    lines = [head, sep]
    for name, s in summaries.items():
        vals = " | ".join(f"{s['table'][c]:.2f}" for c in TABLE_COLUMNS)
        lines.append(f"| {name} | {vals} | {int(s['aggregate']['num_scenarios'])} |")
    return "\n".join(lines) + "\n"


def write_report(rows: Sequence[dict], out_dir: str | Path, name: str = "closed_loop") -> dict[str, Path]:
    """Write ``<name>_scenarios.csv``, ``<name>_summary.md`` and ``<name>_summary.json`` under ``out_dir``."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    s = summary(rows)
    paths = {
        "csv": write_per_scenario_csv(rows, out / f"{name}_scenarios.csv"),
        "markdown": out / f"{name}_summary.md",
        "json": out / f"{name}_summary.json",
    }
    paths["markdown"].write_text(summary_markdown({name: s}))
    paths["json"].write_text(json.dumps(s, indent=2, allow_nan=True))
    return paths
