"""Which nuPlan types the tagger finds in procedural scenes built for each situation (docs/procedural.md).

    python benchmarks/situation_coverage.py [--scenes 16] [--seed 7] [--duration 17.5]

For every situation of ``surround_aug.io.procedural.situations.SITUATIONS``: ``--scenes`` scenes built for it, the
Table I window of each (2 s history, then 15 s) tagged by ``planners.scenarios.tagger.tag_scenario``; prints how
many show the situation's own type and every type found, and the same for scenes without a situation. JSON to
``--out`` (default ``benchmarks/results/situation_coverage.json``).
"""

from __future__ import annotations

import argparse
import json
import time
from collections import Counter
from pathlib import Path

from planners.scenarios.tagger import SCENARIO_TYPES, tag_scenario
from surround_aug.io.procedural import ProceduralConfig, generate_scene
from surround_aug.io.procedural.situations import SITUATIONS

HISTORY_STEPS, HORIZON_STEPS = 20, 150


def coverage(situations: tuple[str, ...], scenes: int, seed: int, duration: float) -> dict:
    """Tag counts over ``scenes`` scenes of a config with ``situations``."""
    config = ProceduralConfig(duration_s=duration, situations=situations)
    found: Counter[str] = Counter()
    start = time.perf_counter()
    for index in range(scenes):
        found.update(tag_scenario(generate_scene(seed, index, config), HISTORY_STEPS, HORIZON_STEPS, 0))
    return {"scenes": scenes, "types": dict(found), "seconds": time.perf_counter() - start}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=16)
    parser.add_argument("--seed", type=int, default=7)
    parser.add_argument("--duration", type=float, default=17.5)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "situation_coverage.json")
    args = parser.parse_args()
    rows = {"(none)": coverage((), args.scenes, args.seed, args.duration)}
    for name in SITUATIONS:
        rows[name] = coverage((name,), args.scenes, args.seed, args.duration)
    print("| built for | scenes tagged as it | other types found |\n|---|---|---|")
    for name, row in rows.items():
        own = row["types"].get(name, 0)
        others = ", ".join(f"{t} {c}" for t, c in sorted(row["types"].items()) if t != name)
        print(f"| {name} | {own if name in SCENARIO_TYPES else '-'} of {row['scenes']} | {others} |")
    missing = [t for t in SCENARIO_TYPES if not any(t in r["types"] for r in rows.values())]
    print("types no situation produces:", ", ".join(missing) or "none")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"args": {k: str(v) for k, v in vars(args).items()}, "rows": rows}, indent=1))


if __name__ == "__main__":
    main()
