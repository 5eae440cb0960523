"""``surround-aug curate-hard``: build a hard split with the rule-based planner (Test14-hard style)."""

from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from planners.scenarios.hard_split import curate_hard, enumerate_candidates, pdm_closed_scorer, write_split
from surround_aug.io.load import load_scenes

SIM_DT = 0.1  # s


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--data", nargs="+", required=True, help="scene files or folders (any supported format)")
    parser.add_argument("--out", required=True, help="YAML split file to write")
    parser.add_argument("--per-type-max", type=int, default=100, help="scenarios scored per type (M)")
    parser.add_argument("--keep", type=int, default=20, help="lowest-scoring scenarios kept per type (N)")
    parser.add_argument("--horizon", type=float, default=15.0, help="scenario length, s")
    parser.add_argument("--stride", type=float, default=1.0, help="s between candidate start steps of a scene")
    parser.add_argument("--seed", type=int, default=0, help="seed of the per-type subset draw")


def run(args: argparse.Namespace) -> int:
    horizon_steps = int(round(args.horizon / SIM_DT))
    loaded = list(load_scenes(args.data))
    scenes = [s for s in loaded if abs(s.dt - SIM_DT) < 1e-6]
    if len(scenes) < len(loaded):
        print(f"skipped {len(loaded) - len(scenes)} scenes whose dt is not {SIM_DT} s (the simulator's step)")
    rep = enumerate_candidates(scenes, horizon_steps, stride_steps=max(int(round(args.stride / SIM_DT)), 1))
    print(
        f"{len(scenes)} scenes at {SIM_DT} s, {rep.windows} windows: {rep.skipped_short_scene} scenes shorter than "
        f"2 s + {args.horizon} s, {rep.skipped_no_expert} windows without an expert, {rep.untagged} untagged"
    )
    entries, scores = curate_hard(
        rep.by_type,
        pdm_closed_scorer,
        per_type_max=args.per_type_max,
        keep=args.keep,
        horizon_s=args.horizon,
        rng=np.random.default_rng(args.seed),
    )
    meta = {
        "built_with": "PDM-Closed, lowest CLS-NR per type",
        "per_type_max": args.per_type_max,
        "keep": args.keep,
        "horizon_s": args.horizon,
        "seed": args.seed,
        "scored": len(scores),
        "mean_score_kept": float(np.mean([scores[e.scenario_id] for e in entries])) if entries else float("nan"),
    }
    write_split(entries, args.out, meta)
    for t, n in sorted(Counter(e.type for e in entries).items()):
        print(f"  {t}: {n}")
    print(f"wrote {len(entries)} scenarios to {args.out}")
    return 0
