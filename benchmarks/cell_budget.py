"""Cell-time budget of finished experiment folders: totals, and median fit / test / total per cell by data size.

Reads every ``cells/*/result.json`` under the given folders (reused copies are not counted: their time belongs
to the cell that ran), groups the N_s = 1 cells by (size, baseline or augmented), prints the medians and the
augmented / baseline ratio of the median fit at each size, and writes JSON. Run::

    python benchmarks/cell_budget.py runs/ngsim runs/table1 runs/ablation_ns_tau runs/ablation_sampling \
        runs/beyond_paper runs/ablation_filters
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections import defaultdict
from pathlib import Path


def _kind(params: dict) -> str | None:
    """``baseline`` / ``augmented`` for a 12-epoch-style cell of the grids; None for the controls and N_s > 1
    cells, whose epochs are longer (step-matched baselines, N_s = 2, adaptive)."""
    if not params.get("augment"):
        return None if params.get("variant") == "baseline_step_matched" else "baseline"
    if params.get("n_s", 1) != 1 or params.get("policy") == "adaptive":
        return None
    return "augmented"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", type=Path, nargs="+", help="experiment folders written by `surround-aug experiment`")
    p.add_argument("--out", type=Path, default=Path("benchmarks/results/cell_budget.json"))
    args = p.parse_args(argv)
    total_s, cells = 0.0, 0
    per_folder: dict[str, dict] = {}
    groups: dict[tuple[str, str], list[dict]] = defaultdict(list)
    for folder in args.folders:
        if not folder.is_dir():
            print(f"skipped: {folder} does not exist (run its grid first)")
            continue
        f_total, f_cells = 0.0, 0
        for path in sorted(folder.glob("cells/*/result.json")):
            result = json.loads(path.read_text())
            if "reused_from" in result:
                continue
            f_total += result["timing"]["total_s"]
            f_cells += 1
            kind = _kind(result["params"])
            if kind is not None:
                groups[(str(result["axes"].get("size", folder.name)), kind)].append(result["timing"])
        per_folder[folder.name] = {"cells": f_cells, "hours": f_total / 3600}
        print(f"{folder.name}: {f_cells} cells run, {f_total / 3600:.2f} h of cell time")
        total_s, cells = total_s + f_total, cells + f_cells
    print(f"all: {cells} cells, {total_s / 3600:.2f} h")
    medians: dict[str, dict] = {}
    for (size, kind), timings in sorted(groups.items()):
        m = {k: statistics.median(t[k] for t in timings) for k in ("fit_s", "test_s", "total_s")}
        medians[f"{size}/{kind}"] = {"cells": len(timings), **m}
        print(
            f"{size:>6} {kind:<9} {len(timings):>3} cells: median total {m['total_s']:.0f} s "
            f"(fit {m['fit_s']:.0f} s; test {m['test_s']:.0f} s)"
        )
    ratios = {
        size: medians[f"{size}/augmented"]["fit_s"] / medians[f"{size}/baseline"]["fit_s"]
        for size in {s for s, _ in groups}
        if f"{size}/augmented" in medians and f"{size}/baseline" in medians
    }
    for size, ratio in sorted(ratios.items()):
        print(f"{size:>6}: augmented / baseline median fit {ratio:.2f}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    summary = {"cells": cells, "hours": total_s / 3600, "folders": per_folder, "medians": medians}
    args.out.write_text(json.dumps({**summary, "fit_ratio": ratios}, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
