"""Closed-loop comfort and plan-shape diagnosis of one trained experiment cell (docs/planner.md "What the 1K
diagnosis found" and "Comfort" quote it).

    python benchmarks/planner_diagnosis.py CELL_DIR [--scenarios 38] [--pure-learning] [--post-process KEY=VALUE ...]
        [--scoring KEY=VALUE ...]

CELL_DIR is a finished ``surround-aug experiment`` cell (``cell.json`` + ``checkpoints/``). Its test split is
rolled out again (post-processing unless ``--pure-learning``; ``--post-process brake_hard_decel=4.0`` changes a
field of :class:`planners.sim.learned.PostProcessConfig`, docs/planner.md "Comfort"; ``--scoring
uncomfortable_factor=1.0`` one of its :class:`planners.rule_based.scoring.ScoringConfig`), and printed:
- per comfort bound, the episodes that leave it (``lon_acceleration`` split into braking / accelerating);
- CLS-NR, the at-fault-collision and TTC sub-scores, and PLUTO's emergency-brake count;
- the plan's fitted speed at 1 s minus the ego's speed at every replan (mean, 5th / 95th percentile, m/s);
- on one validation batch, the mean WTA candidate's x and cos(heading) at steps 0-7 against the targets (a frozen or
  random per-step output shows as a step out of line).
"""

from __future__ import annotations

import argparse
import dataclasses
import json
from pathlib import Path

import numpy as np
import torch

from planners.closed_loop.data import scenarios_from_split
from planners.closed_loop.loop import learned_policy
from planners.datamodule import DrivingDataModule
from planners.experiments.cell import route_params
from planners.metrics.functional import COMFORT_BOUNDS, comfort_signals, score_episode
from planners.pluto.module import PlutoModule
from planners.rule_based.scoring import ScoringConfig
from planners.sim.learned import PostProcessConfig
from planners.sim.rollout import rollout
from planners.sim.tracker import reference_profiles
from surround_aug.io.load import load_scenes


def _key_values(parser: argparse.ArgumentParser, flag: str, items: list[str], config: type) -> dict[str, object]:
    """``KEY=VALUE`` items to a dict of ``config``'s dataclass fields (numbers as float, else the string)."""
    fields = {f.name for f in dataclasses.fields(config)}
    changes: dict[str, object] = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or key not in fields:
            parser.error(f"{flag} {item!r}: expected KEY=VALUE with KEY one of {sorted(fields)}")
        try:
            changes[key] = float(value)
        except ValueError:
            changes[key] = value
    return changes


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("cell", type=Path)
    parser.add_argument("--scenarios", type=int, default=38)
    parser.add_argument("--pure-learning", action="store_true")
    parser.add_argument(
        "--post-process",
        nargs="+",
        default=[],
        metavar="KEY=VALUE",
        help="PostProcessConfig fields to change (numbers or strings), e.g. brake_hard_decel=4.0",
    )
    parser.add_argument(
        "--scoring",
        nargs="+",
        default=[],
        metavar="KEY=VALUE",
        help="ScoringConfig fields of the post-processing to change (numbers), e.g. uncomfortable_factor=1.0",
    )
    args = parser.parse_args()
    changes = _key_values(parser, "--post-process", args.post_process, PostProcessConfig)
    scoring = _key_values(parser, "--scoring", args.scoring, ScoringConfig)
    if (changes or scoring) and args.pure_learning:
        parser.error("--post-process / --scoring change the post-processing; they do not apply with --pure-learning")
    torch.set_num_threads(1)
    params = json.loads((args.cell / "cell.json").read_text())["params"]
    ckpts = sorted((args.cell / "checkpoints").glob("*.ckpt"))
    ckpt = next((c for c in ckpts if c.name != "last.ckpt"), ckpts[0] if ckpts else None)
    if ckpt is None:
        raise SystemExit(f"{args.cell}: no checkpoint")
    module = PlutoModule.load_from_checkpoint(ckpt, map_location="cpu").eval()
    data_kw = route_params(params)[0]
    dm = DrivingDataModule(**data_kw)
    split = scenarios_from_split(params["test_split"], list(load_scenes(params["test_paths"])))
    scenarios = [split[i] for i in range(min(args.scenarios, len(split)))]
    policy = learned_policy(module, dm, not args.pure_learning)
    if scoring:
        changes["scoring"] = dataclasses.replace(policy.post_process.scoring, **scoring)
    if changes:
        policy.post_process = dataclasses.replace(policy.post_process, **changes)
    episodes = rollout(policy, scenarios, horizon_s=15.0, keep_plans=True)

    fails = dict.fromkeys(COMFORT_BOUNDS, 0)
    braking = accelerating = comfortable = 0
    gaps, scores = [], []
    for e in episodes:
        sig = comfort_signals(e)
        bad = {k: bool(((sig[k] <= lo) | (sig[k] >= hi)).any()) for k, (lo, hi) in COMFORT_BOUNDS.items()}
        for k, v in bad.items():
            fails[k] += v
        comfortable += not any(bad.values())
        lo, hi = COMFORT_BOUNDS["lon_acceleration"]
        braking += bool((sig["lon_acceleration"] <= lo).any())
        accelerating += bool((sig["lon_acceleration"] >= hi).any())
        scores.append(score_episode(e))
        profile = reference_profiles(torch.as_tensor(e.planned[:-1])).velocity  # (T, M) per replan
        gaps.append(profile[:, 10].numpy() - e.ego_velocity[:-1, 0])
    gap = np.concatenate(gaps)
    n = len(episodes)
    mean = {k: 100 * float(np.mean([s[k] for s in scores])) for k in ("score", "no_ego_at_fault_collisions")}
    ttc = 100 * float(np.mean([s["time_to_collision_within_bound"] for s in scores]))
    print(
        f"{n} episodes, CLS-NR {mean['score']:.1f}, comfortable {comfortable} of {n}, no at-fault collision "
        f"{mean['no_ego_at_fault_collisions']:.1f}, TTC {ttc:.1f}"
    )
    print("failing each bound:", fails, f"(lon_acceleration: {braking} braking, {accelerating} accelerating)")
    print(f"emergency brakes: {policy.num_emergency_brakes} planner calls")
    print(
        f"plan speed at 1 s minus ego speed: mean {gap.mean():+.2f}, 5th {np.percentile(gap, 5):+.2f}, "
        f"95th {np.percentile(gap, 95):+.2f} m/s"
    )

    kw = {**data_kw, "contrastive": False, "num_workers": 0, "num_scenes": min(int(data_kw.get("num_scenes", 40)), 40)}
    val = DrivingDataModule(**kw)
    val.setup("fit")
    batch = next(iter(val.val_dataloader()))
    with torch.no_grad():
        out = module.net(batch)
    line, mode, _ = module.labels(batch)
    wta = out.trajectory[torch.arange(len(line)), line, mode]
    np.set_printoptions(precision=2, suppress=True)
    print(
        "WTA mean x, steps 0-7:", wta[:, :8, 0].mean(0).numpy(), "target:", batch.ego_target[:, :8, 0].mean(0).numpy()
    )
    print("WTA mean cos(heading), steps 0-7:", wta[:, :8, 2].mean(0).numpy())


if __name__ == "__main__":
    main()
