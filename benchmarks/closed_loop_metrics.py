"""Time score_episode on log-replay episodes of real NGSIM windows and report their CLS-NR (writes JSON)."""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from planners.metrics.functional import score_episode
from planners.rule_based.log_replay import LogReplayPolicy
from planners.scenarios.hard_split import enumerate_candidates
from planners.sim.rollout import rollout
from planners.sim.scenarios import ClosedLoopScenario
from surround_aug.io.load import load_scenes


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    default_data = Path(__file__).resolve().parents[1] / ".." / "shared/data/commonroad_ngsim/us101"
    ap.add_argument("--data", default=str(default_data))
    ap.add_argument("--scenes", type=int, default=10)
    ap.add_argument("--horizon", type=float, default=6.0)
    ap.add_argument("--out", default=str(Path(__file__).parent / "results" / "closed_loop_metrics.json"))
    args = ap.parse_args()
    scenes = list(load_scenes([args.data]))[: args.scenes]
    t0 = time.perf_counter()
    rep = enumerate_candidates(scenes, int(round(args.horizon / 0.1)), stride_steps=20)
    tag_s = time.perf_counter() - t0
    cands = list({c.scenario_id: c for v in rep.by_type.values() for c in v}.values())
    specs = [ClosedLoopScenario(c.scene, c.start_step, c.expert_row, args.horizon, c.scenario_type) for c in cands]
    episodes = rollout(LogReplayPolicy(), specs, horizon_s=args.horizon)
    times, scores = [], []
    for e in episodes:
        t = time.perf_counter()
        scores.append(score_episode(e)["score"])
        times.append(time.perf_counter() - t)
    out = {
        "windows_tagged": rep.windows,
        "tag_seconds": tag_s,
        "episodes": len(episodes),
        "score_episode_median_s": float(np.median(times)),
        "log_replay_cls_nr": float(np.mean(scores)),
        "log_replay_scores": scores,
    }
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(json.dumps(out, indent=2))
    print(json.dumps({k: v for k, v in out.items() if k != "log_replay_scores"}))


if __name__ == "__main__":
    main()
