"""Log replay and PDM-Closed CLS-NR on situation scenes without and with paved shoulders (the same traffic).

For each ``--types`` situation, ``--n`` scenes of seed 424242 (17.5 s, the window from step 20), scored with
``shoulder_width`` 0 and ``--width``. The shipped splits use 1 m shoulders because of this table
(docs/procedural.md). Run: ``python benchmarks/shoulder_effect.py [--types starting_right_turn] [--n 24]
[--width 1.0] [--pdm] [--out PATH]``.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np
import torch

from planners.scenarios.hard_split import Candidate, log_replay_scorer, pdm_closed_scorer
from surround_aug.datatypes import SampleWindow
from surround_aug.io.procedural import ProceduralConfig, generate_scene
from surround_aug.windows import designate_expert


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--types", default="starting_right_turn", help="comma-separated situations")
    parser.add_argument("--n", type=int, default=24, help="scenes per situation")
    parser.add_argument("--width", type=float, default=1.0, help="shoulder width (m) against none")
    parser.add_argument("--pdm", action="store_true", help="also score PDM-Closed (slow)")
    parser.add_argument("--out", default=str(Path(__file__).parent / "results" / "shoulder_effect.json"))
    args = parser.parse_args(argv)
    torch.set_num_threads(1)
    window = SampleWindow(history_steps=21, future_steps=150)
    rows = {}
    for name in args.types.split(","):
        for width in (0.0, args.width):
            config = ProceduralConfig(duration_s=17.5, situations=(name,), shoulder_width=width)
            cands = []
            for index in range(args.n):
                scene = generate_scene(424242, index, config)
                expert = designate_expert(scene, 20, window)
                if expert >= 0:
                    cands.append(Candidate(scene, 20, expert, name))
            row = {"scenarios": len(cands), "log_replay": 100 * float(np.mean(log_replay_scorer(cands, 15.0)))}
            if args.pdm:
                row["pdm_closed"] = 100 * float(np.mean(pdm_closed_scorer(cands, 15.0)))
            rows[f"{name} shoulder {width:g}"] = row
            print(f"{name:40s} shoulder {width:g} m: " + ", ".join(f"{k} {v:.1f}" for k, v in row.items()), flush=True)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps({"benchmark": "shoulder_effect", "seed": 424242, "rows": rows}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
