"""Build a hard split with the rule-based planner, Test14-hard style (``surround-aug curate-hard``)."""

from __future__ import annotations

import argparse
import sys
from collections import Counter

import numpy as np

from planners.scenarios.hard_split import (
    ParallelScorer,
    curate_hard,
    enumerate_candidates,
    log_replay_scorer,
    pdm_closed_scorer,
    write_split,
)
from surround_aug.commands.inspect import add_on_error_argument
from surround_aug.io.load import LoadReport, load_scenes
from surround_aug.io.procedural.manifest import SCENE_ID

SIM_DT = 0.1  # s


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH", help="scene files or folders (any supported format)")
    parser.add_argument("--out", required=True, help="YAML split file to write")
    parser.add_argument("--per-type-max", type=int, default=100, help="scenarios scored per type (M)")
    parser.add_argument("--keep", type=int, default=20, help="lowest-scoring scenarios kept per type (N)")
    parser.add_argument("--horizon", type=float, default=15.0, help="scenario length, s")
    parser.add_argument("--stride", type=float, default=1.0, help="s between candidate start steps of a scene")
    parser.add_argument("--seed", type=int, default=0, help="seed of the per-type subset draw")
    parser.add_argument(
        "--min-log-replay",
        type=float,
        default=0.0,
        help="drop drawn candidates on which log replay (the expert's own log, LQR-tracked) scores below this CLS-NR "
        "fraction, before PDM-Closed scores the rest (default 0: every candidate, as Test14-hard was built)",
    )
    parser.add_argument("--workers", type=int, default=1, help="scoring processes (default 1)")
    parser.add_argument(
        "--pick",
        choices=("lowest", "random"),
        default="lowest",
        help="keep the lowest-scoring scenarios per type (a hard split, default) or random ones (a random split)",
    )
    add_on_error_argument(parser, "fail")  # a split built around a missing file would not say so


def run(args: argparse.Namespace) -> int:
    horizon_steps = int(round(args.horizon / SIM_DT))
    report = LoadReport()
    from tqdm import tqdm

    loaded = list(tqdm(load_scenes(args.paths, args.on_error, report), desc="load", unit="scene", disable=None))
    if not report.ok:
        print(report.summary(), file=sys.stderr)
    scenes = [s for s in loaded if abs(s.dt - SIM_DT) < 1e-6]
    if len(scenes) < len(loaded):
        print(f"skipped {len(loaded) - len(scenes)} scenes whose dt is not {SIM_DT} s (the simulator's step)")
    rep = enumerate_candidates(scenes, horizon_steps, stride_steps=max(int(round(args.stride / SIM_DT)), 1))
    print(
        f"{len(scenes)} scenes at {SIM_DT} s, {rep.windows} windows: {rep.skipped_short_scene} scenes shorter than "
        f"2 s + {args.horizon} s, {rep.skipped_no_expert} windows without an expert, {rep.untagged} untagged"
    )
    cur = curate_hard(
        rep.by_type,
        ParallelScorer(pdm_closed_scorer, args.workers, desc="PDM-Closed"),
        per_type_max=args.per_type_max,
        keep=args.keep,
        horizon_s=args.horizon,
        rng=np.random.default_rng(args.seed),
        pick=args.pick,
        admit=ParallelScorer(log_replay_scorer, args.workers, desc="log replay"),
        admit_min=args.min_log_replay,
    )
    entries, scores = cur.entries, cur.scores
    kept = list(dict.fromkeys(e.scenario_id for e in entries))  # a window kept for two types is one scenario
    meta = {
        "built_with": "PDM-Closed, " + ("lowest CLS-NR per type" if args.pick == "lowest" else "random per type"),
        "pick": args.pick,
        "per_type_max": args.per_type_max,
        "keep": args.keep,
        "horizon_s": args.horizon,
        "seed": args.seed,
        "min_log_replay": args.min_log_replay,
        "rejected_by_log_replay": {t: n for t, n in sorted(cur.rejected.items()) if n},
        "scored": len(scores),
        "mean_score_kept": float(np.mean([scores[e.scenario_id] for e in entries])) if entries else float("nan"),
        "pdm_closed_cls_nr": 100 * float(np.mean([scores[k] for k in kept])) if kept else float("nan"),
        "log_replay_cls_nr": 100 * float(np.mean([cur.admit_scores[k] for k in kept])) if kept else float("nan"),
        "scenarios": len(kept),
        "types": dict(sorted(Counter(e.type for e in entries).items())),
        "scenes": scene_provenance(scenes),
    }
    generator = folder_manifest(args.paths)
    if generator is not None:
        meta["generator"] = generator  # what `surround-aug generate --for-split` rebuilds the scenes with
    rejected = sum(cur.rejected.values())
    if rejected:
        print(
            f"dropped {rejected} drawn candidates where log replay scored below {args.min_log_replay:g}: "
            f"{meta['rejected_by_log_replay']}"
        )
    write_split(entries, args.out, meta)
    for t, n in sorted(Counter(e.type for e in entries).items()):
        print(f"  {t}: {n}")
    print(
        f"wrote {len(entries)} entries ({len(kept)} scenarios) to {args.out}: PDM-Closed CLS-NR "
        f"{meta['pdm_closed_cls_nr']:.2f}, log replay {meta['log_replay_cls_nr']:.2f}"
    )
    return 0 if report.ok else 1


def scene_provenance(scenes) -> dict:
    """What regenerates the scenes: their count, and for procedural ones the stream seeds (from the scene ids),
    the scene durations (s), how many were built for each situation and with each shoulder width (m)."""
    seeds: Counter[int] = Counter()
    situations: Counter[str] = Counter()
    shoulders: Counter[float] = Counter()
    durations = set()
    for scene in scenes:
        match = SCENE_ID.match(scene.scene_id)
        if scene.source == "procedural" and match is not None:
            seeds[int(match["seed"])] += 1
        situations.update(t.removeprefix("situation:") for t in scene.tags if t.startswith("situation:"))
        if scene.source == "procedural":
            shoulder = [float(t.removeprefix("shoulder:")) for t in scene.tags if t.startswith("shoulder:")]
            shoulders[shoulder[0] if shoulder else 0.0] += 1
        durations.add(round(float(scene.timestamps[-1] - scene.timestamps[0]), 3))
    out: dict = {"count": len(scenes), "duration_s": sorted(durations)}
    if seeds:
        out["procedural_seeds"] = dict(sorted(seeds.items()))
    if situations:
        out["situations"] = dict(sorted(situations.items()))
    if shoulders:
        out["shoulder_width_m"] = dict(sorted(shoulders.items()))
    return out


def folder_manifest(paths) -> dict | None:
    """The generator manifest (``generator.json``) of the one scene folder in ``paths`` that has one, or None
    (no folder has one, or several do: then the split records only its meta.scenes)."""
    from pathlib import Path

    from surround_aug.io.procedural.manifest import read_manifest
    from surround_aug.io.scene_cache import MANIFEST

    found = [Path(p) / MANIFEST for p in paths if (Path(p) / MANIFEST).is_file()]
    return read_manifest(found[0]) if len(found) == 1 else None
