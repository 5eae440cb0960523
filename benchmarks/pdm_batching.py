"""PDM-Closed's cost per scenario against the rollout batch size, and how far its scores move with the batch.

Scores the first ``--n`` candidates of held-out situation scenes (seed 424242, every situation, 17.5 s, 1 m
shoulders) once in batches of ``--small`` and once as batches of ``--large``, on one torch thread, side by side in
one run. ``curate-hard``'s scoring chunk (``ParallelScorer(chunk=32)``) rests on the time ratio; the largest score
difference is the batch dependence (0: each scenario scores the same in any batch, as PDM-Closed should).
Run: ``python benchmarks/pdm_batching.py [--n 32] [--small 8] [--large 32] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np
import torch

from planners.scenarios.hard_split import enumerate_candidates, pdm_closed_scorer
from surround_aug.io.procedural import ProceduralConfig, generate_scene
from surround_aug.io.procedural.situations import SITUATIONS


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=32, help="candidates scored (a multiple of --large)")
    parser.add_argument("--small", type=int, default=8)
    parser.add_argument("--large", type=int, default=32)
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "pdm_batching.json"))
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    config = ProceduralConfig(duration_s=17.5, situations=tuple(SITUATIONS), shoulder_width=1.0)
    scenes = [generate_scene(424242, i, config) for i in range(2 * args.n)]
    rep = enumerate_candidates(scenes, 150, stride_steps=10)
    cands = list({c.scenario_id: c for v in rep.by_type.values() for c in v}.values())[: args.n]
    timing, scores = {}, {}
    for size in (args.small, args.large):
        start = time.perf_counter()
        scores[size] = np.concatenate(
            [pdm_closed_scorer(cands[i : i + size], 15.0) for i in range(0, len(cands), size)]
        )
        timing[size] = (time.perf_counter() - start) / len(cands)
    diff = np.abs(scores[args.small] - scores[args.large])
    payload = {
        "benchmark": "pdm_batching",
        "candidates": len(cands),
        "s_per_scenario": {str(k): v for k, v in timing.items()},
        "small_over_large": timing[args.small] / timing[args.large],
        "max_score_difference": float(diff.max()),
        "scenarios_that_moved": int((diff > 0).sum()),
    }
    for size in (args.small, args.large):
        print(f"batch {size:3d}: {timing[size]:.2f} s per scenario")
    print(
        f"ratio {payload['small_over_large']:.2f}; scores moved in {payload['scenarios_that_moved']} of {len(cands)} "
        f"(largest {payload['max_score_difference']:.4f})"
    )
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(payload, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
