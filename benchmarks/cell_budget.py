"""Cell-time budget of finished experiment folders: totals, and median fit / test / total per cell by data size.

Reads every ``cells/*/result.json`` under the given folders (reused copies are not counted: their time belongs
to the cell that ran), groups the cells by (size, what they train on, epochs), prints each group's hours, its
medians and the augmented (N_s = 1) / baseline ratio of the median fit at each size and epoch count, and writes
JSON. Run::

    python benchmarks/cell_budget.py runs/ngsim runs/table1 runs/ablation_ns_tau runs/ablation_sampling \
        runs/beyond_paper runs/ablation_filters
"""

from __future__ import annotations

import argparse
import json
import statistics
from collections import defaultdict
from pathlib import Path


def _kind(params: dict) -> str:
    """What a cell trains on: ``baseline``, ``augmented`` (N_s = 1, per-scene or per-ego), ``augmented N_s = K``
    or ``adaptive``; its epochs are the other half of its group key."""
    if not params.get("augment"):
        return "baseline"
    if params.get("policy") == "adaptive":
        return "adaptive"
    n_s = params.get("n_s", 1)
    return "augmented" if n_s == 1 else f"augmented N_s = {n_s}"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("folders", type=Path, nargs="+", help="experiment folders written by `surround-aug experiment`")
    p.add_argument("--out", type=Path, default=Path("benchmarks/results/cell_budget.json"))
    args = p.parse_args(argv)
    total_s, cells = 0.0, 0
    per_folder: dict[str, dict] = {}
    groups: dict[tuple[str, str, int], list[dict]] = defaultdict(list)
    for folder in args.folders:
        if not folder.is_dir():
            print(f"skipped: {folder} does not exist (run its grid first)")
            continue
        f_total, f_cells = 0.0, 0
        for path in sorted(folder.glob("cells/*/result.json")):
            try:
                result = json.loads(path.read_text())
                if "reused_from" in result:
                    continue
                timing, params, axes = result["timing"], result["params"], result["axes"]
                epochs = int(params["max_epochs"])
            except (ValueError, KeyError, TypeError) as err:
                need = "timing, params.max_epochs, axes"
                raise SystemExit(f"{path}: not a finished cell's result (need {need}): {err!r}") from err
            f_total += timing["total_s"]
            f_cells += 1
            groups[(str(axes.get("size", folder.name)), _kind(params), epochs)].append(timing)
        per_folder[folder.name] = {"cells": f_cells, "hours": f_total / 3600}
        print(f"{folder.name}: {f_cells} cells run, {f_total / 3600:.2f} h of cell time")
        total_s, cells = total_s + f_total, cells + f_cells
    print(f"all: {cells} cells, {total_s / 3600:.2f} h")
    medians: dict[str, dict] = {}
    for (size, kind, epochs), timings in sorted(groups.items()):
        m = {k: statistics.median(t[k] for t in timings) for k in ("fit_s", "test_s", "total_s")}
        hours = sum(t["total_s"] for t in timings) / 3600
        medians[f"{size}/{kind}/{epochs} epochs"] = {"cells": len(timings), "hours": hours, **m}
        print(
            f"{size:>6} {kind:<19} {epochs:>2} epochs {len(timings):>3} cells, {hours:5.2f} h: median total "
            f"{m['total_s']:.0f} s (fit {m['fit_s']:.0f} s; test {m['test_s']:.0f} s)"
        )
    ratios = {
        f"{size}/{epochs} epochs": medians[augmented]["fit_s"] / medians[baseline]["fit_s"]
        for size, epochs in sorted({(size, epochs) for size, _, epochs in groups})
        if (augmented := f"{size}/augmented/{epochs} epochs") in medians
        and (baseline := f"{size}/baseline/{epochs} epochs") in medians
    }
    for size, ratio in sorted(ratios.items()):
        print(f"{size:>16}: augmented / baseline median fit {ratio:.2f}")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    summary = {"cells": cells, "hours": total_s / 3600, "folders": per_folder, "medians": medians}
    args.out.write_text(json.dumps({**summary, "fit_ratio": ratios}, indent=1) + "\n")
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
