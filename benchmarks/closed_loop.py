"""Closed-loop simulation speed: batched lock-step against one scenario at a time, and a full-size run.

    python benchmarks/closed_loop.py [--ratio-scenarios 32] [--ratio-horizon 3] [--scenarios 280] [--horizon 15]
        [--threads 2] [--processes 2] [--ngsim ../shared/data/commonroad_ngsim --ngsim-horizon 5]

Part 1 runs the same planner on the same scenarios batched (one rollout) and one at a time (a rollout each) and
prints the ratio. Part 2 times a ``--scenarios`` x ``--horizon`` run. Both for log replay and PDM-Closed; ``--policies
learned`` times the learned planner (PlutoModule, cpu preset, the baseline config's feature sizes; untrained weights
(seeded) unless ``--checkpoint`` names a checkpoint: the timing is the same, the driving is not; ``--post-process`` adds
PLUTO's rule-based refinement). ``--ratio-scenarios 0``
skips part 1. ``--ngsim DIR`` adds part 3: every CommonRoad NGSIM scene of DIR that makes a scenario (others are
counted as skipped), batched, ``--ngsim-horizon`` s (NGSIM logs are ~5-8 s). ``--metrics`` scores the timed
episodes (nuPlan's CLS-NR sub-scores, outside the timing). ``--processes N`` (N > 1) times part 2 a second time,
split into N contiguous shards of scenarios simulated by N processes at once (``--threads`` each), as the test
loop's DDP ranks split them (``surround-aug test --trainer.devices N --trainer.strategy ddp``): its wall time runs
from the common start (every process built and warmed up, as in the one-process timing) to the last shard's end;
the start-up (spawn, imports, checkpoint, warm-up) is reported beside it. JSON goes to ``--out``.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing
import os
import platform
import queue
import time
from pathlib import Path

import numpy as np
import torch

from planners.metrics.closed_loop import closed_loop_metrics
from planners.rule_based.log_replay import LogReplayPolicy
from planners.rule_based.pdm_closed import PDMClosedPolicy
from planners.sim import ClosedLoopScenario, rollout
from planners.sim.learned import PostProcessConfig
from planners.sim.synthetic import road_scene
from surround_aug.errors import SceneValidationError

#: The baseline config's feature sizes (examples/configs/baseline.yaml).
LEARNED_FEATURES = dict(
    max_agents=16, max_polygons=32, points_per_polyline=11, ref_line_spacing=2.0, max_ref_points=60, max_ref_lines=4
)


def learned_factory(checkpoint: Path | None, post_process: bool = False):
    """A factory of the learned planner's policy (eval mode, CPU), the featurizer of the baseline config; with
    ``post_process``, PLUTO's rule-based refinement of its top-20 candidates (spec §6)."""
    from planners.closed_loop.loop import learned_policy
    from planners.datamodule import DrivingDataModule
    from planners.pluto.module import PlutoModule

    if checkpoint:
        module = PlutoModule.load_from_checkpoint(checkpoint, map_location="cpu")
    else:  # untrained weights, the same in every process of --processes
        with torch.random.fork_rng():
            torch.manual_seed(0)
            module = PlutoModule(preset="cpu")
    module.eval()
    datamodule = DrivingDataModule(**LEARNED_FEATURES)

    def make():
        policy = learned_policy(module, datamodule)
        policy.post_process = PostProcessConfig() if post_process else None
        return policy

    return make


POLICIES = {"log_replay": LogReplayPolicy, "pdm_closed": PDMClosedPolicy, "learned": None}


def make_scenarios(count: int, seed: int = 0) -> list[ClosedLoopScenario]:
    """``count`` 3-lane road scenes (straight and arcs of 400 / 250 m), 12 logged vehicles around the expert."""
    rng = np.random.default_rng(seed)
    radii = (np.inf, 400.0, 250.0)
    return [
        ClosedLoopScenario.from_scene(road_scene(rng, radius=radii[i % 3], scene_id=f"road{i:03d}"))
        for i in range(count)
    ]


def ngsim_scenarios(folder: Path, horizon_s: float) -> tuple[list[ClosedLoopScenario], dict[str, int]]:
    """Scenarios of every scene in ``folder`` (default start step and expert), and counted skips by reason."""
    from surround_aug.io.load import load_scenes

    out, skipped = [], {}
    for scene in load_scenes([folder]):
        try:
            spec = ClosedLoopScenario.from_scene(scene)
        except SceneValidationError as err:
            skipped[err.field] = skipped.get(err.field, 0) + 1
            continue
        if spec.num_steps(horizon_s) < 1:
            skipped["too_short"] = skipped.get("too_short", 0) + 1
            continue
        out.append(spec)
    return out, skipped


def policy_factory(name: str, checkpoint: Path | None, post_process: bool):
    """A zero-argument factory of a fresh policy of ``name`` (``learned``: :func:`learned_factory`)."""
    return POLICIES[name] or learned_factory(checkpoint, post_process)


def shard_bounds(count: int, parts: int) -> list[tuple[int, int]]:
    """``parts`` contiguous ``[lo, hi)`` ranges over ``count`` items whose sizes differ by at most one (the
    first ``count % parts`` get the extra one); empty ranges where ``parts > count``."""
    size, extra = divmod(count, parts)
    bounds, lo = [], 0
    for k in range(parts):
        hi = lo + size + (k < extra)
        bounds.append((lo, hi))
        lo = hi
    return bounds


def run_shard(
    name: str,
    checkpoint: Path | None,
    post_process: bool,
    scenarios: list[ClosedLoopScenario],
    horizon_s: float,
    device: str,
    threads: int,
    go,
    results,
    index: int,
) -> None:
    """One process of ``--processes``: builds and warms up its policy, puts ``(index, "ready")`` on ``results``,
    waits for the event ``go``, then simulates ``scenarios`` and puts ``(index, (start, end wall-clock s,
    episodes))``; an exception is put as ``(index, "error", message)`` instead, so the parent reports it."""
    try:
        torch.set_num_threads(threads)
        make = policy_factory(name, checkpoint, post_process)
        if scenarios:
            rollout(make(), scenarios[:2], horizon_s=0.5, device=device)  # warm-up, as in the one-process part
        results.put((index, "ready"))
        go.wait()
        t0 = time.time()
        episodes = rollout(make(), scenarios, horizon_s=horizon_s, device=device) if scenarios else []
        results.put((index, "done", (t0, time.time(), episodes)))
    except BaseException as err:  # noqa: BLE001 - carried to the parent with the shard's index
        results.put((index, "error", f"{type(err).__name__}: {err}"))


def _next_message(results, procs, finished: set[int]) -> tuple:
    """The next shard message; a shard not in ``finished`` (its episodes received) that died, before or after
    it was ready, raises (with its exit code) instead of leaving the parent waiting."""
    while True:
        try:
            return results.get(timeout=1.0)
        except queue.Empty:
            dead = [k for k, proc in enumerate(procs) if proc.exitcode not in (None, 0) and k not in finished]
            if dead:
                codes = ", ".join(f"shard {k} exit code {procs[k].exitcode}" for k in dead)
                raise RuntimeError(f"--processes: a shard process died without a result ({codes})") from None


def sharded_rollout(
    name: str, args: argparse.Namespace, scenarios: list[ClosedLoopScenario], horizon_s: float
) -> tuple[float, float, list[float], list]:
    """``scenarios`` split over ``args.processes`` spawned processes (:func:`shard_bounds`, :func:`run_shard`).
    Returns the start-up time (spawn, imports, policy, warm-up: until every shard is ready), the wall time from
    the common start to the last shard's end (what part 2 times in one process), each shard's rollout time, and
    the episodes in the order of ``scenarios``."""
    ctx = multiprocessing.get_context("spawn")
    go, results = ctx.Event(), ctx.Queue()
    t0 = time.perf_counter()
    procs = [
        ctx.Process(
            target=run_shard,
            args=(
                name,
                args.checkpoint,
                args.post_process,
                scenarios[lo:hi],
                horizon_s,
                args.device,
                args.threads,
                go,
                results,
                k,
            ),
            daemon=True,
        )
        for k, (lo, hi) in enumerate(shard_bounds(len(scenarios), args.processes))
    ]
    for proc in procs:
        proc.start()
    done: dict[int, tuple] = {}
    ready: set[int] = set()
    errors: list[str] = []
    startup = 0.0
    try:
        while len(done) + len(errors) < len(procs):
            index, kind, *payload = _next_message(results, procs, set(done))  # ready is not done: it may die
            if kind == "ready":
                ready.add(index)
                if len(ready) == len(procs):
                    startup = time.perf_counter() - t0
                    go.set()
            elif kind == "done":
                done[index] = payload[0]
            else:
                errors.append(f"shard {index}: {payload[0]}")
                break  # the other shards are stopped below
    except BaseException:
        errors.append("interrupted")
        raise
    finally:
        for proc in procs:
            if errors:
                proc.kill()
            proc.join()
    if errors:
        raise RuntimeError(f"--processes {args.processes}: " + "; ".join(errors))
    shards = [done[k] for k in range(len(procs))]
    wall = max(end for _, end, _ in shards) - min(begin for begin, _, _ in shards)
    return startup, wall, [end - begin for begin, end, _ in shards], [e for _, _, eps in shards for e in eps]


def timed(fn) -> tuple[float, object]:
    t0 = time.perf_counter()
    out = fn()
    return time.perf_counter() - t0, out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--ratio-scenarios", type=int, default=32)
    p.add_argument("--ratio-horizon", type=float, default=3.0, help="s, for the batched vs one-at-a-time part")
    p.add_argument("--scenarios", type=int, default=280)
    p.add_argument("--horizon", type=float, default=15.0, help="s, for the full-size part")
    p.add_argument("--policies", nargs="+", default=["log_replay", "pdm_closed"], choices=list(POLICIES))
    p.add_argument("--checkpoint", type=Path, default=None, help="PlutoModule checkpoint for --policies learned")
    p.add_argument("--post-process", action="store_true", help="--policies learned with PLUTO's refinement")
    p.add_argument("--device", default="cpu")
    p.add_argument("--threads", type=int, default=1, help="torch threads (2 on the shared 2-core host: ~5x slower)")
    p.add_argument(
        "--processes", type=int, default=1, help="N > 1: part 2 again, sharded over N processes (--threads each)"
    )
    p.add_argument("--ngsim", type=Path, default=None, help="CommonRoad NGSIM folder for part 3")
    p.add_argument("--ngsim-horizon", type=float, default=5.0, help="s, for part 3")
    p.add_argument("--metrics", action="store_true", help="also score the timed episodes (CLS-NR, untimed)")
    p.add_argument("--out", type=Path, default=Path("benchmarks/results/closed_loop.json"))
    args = p.parse_args(argv)
    if args.processes < 1:
        p.error(f"--processes must be >= 1, got {args.processes}")
    torch.set_num_threads(args.threads)
    results: dict = {
        "host": {
            "cpu_count": os.cpu_count(),
            "threads": args.threads,
            "processes": args.processes,
            "device": args.device,
            "platform": platform.platform(),
        },
        "args": {k: str(v) for k, v in vars(args).items()},
    }
    small = make_scenarios(max(args.ratio_scenarios, 2), seed=1)
    big = make_scenarios(args.scenarios, seed=2)
    real, skipped = ngsim_scenarios(args.ngsim, args.ngsim_horizon) if args.ngsim else ([], {})
    for name in args.policies:
        policy = policy_factory(name, args.checkpoint, args.post_process)
        rollout(policy(), small[:2], horizon_s=0.5, device=args.device)  # warm-up
        entry: dict = {}
        if args.ratio_scenarios > 0:
            t_batch, _ = timed(
                lambda policy=policy: rollout(policy(), small, horizon_s=args.ratio_horizon, device=args.device)
            )
            t_seq, _ = timed(
                lambda policy=policy: [
                    rollout(policy(), [s], horizon_s=args.ratio_horizon, device=args.device) for s in small
                ]
            )
            entry["ratio_part"] = {
                "scenarios": len(small),
                "horizon_s": args.ratio_horizon,
                "batched_s": t_batch,
                "one_at_a_time_s": t_seq,
                "speedup": t_seq / t_batch,
            }
            print(
                f"{name}: batched {t_batch:.2f} s vs one-at-a-time {t_seq:.2f} s on {len(small)} x "
                f"{args.ratio_horizon} s -> {t_seq / t_batch:.1f}x",
                flush=True,
            )
        parts = [("full_part", big, args.horizon)] + ([("ngsim_part", real, args.ngsim_horizon)] if real else [])
        for part, scenarios, horizon in parts:
            t_run, eps = timed(
                lambda policy=policy, sc=scenarios, h=horizon: rollout(policy(), sc, horizon_s=h, device=args.device)
            )
            steps = sum(e.num_steps - 1 for e in eps)
            mean_speed = float(np.mean([e.ego_velocity[:, 0].mean() for e in eps]))
            entry[part] = {
                "scenarios": len(scenarios),
                "horizon_s": horizon,
                "wall_s": t_run,
                "batch_steps": max(e.num_steps - 1 for e in eps),
                "scenario_steps": steps,
                "s_per_scenario": t_run / len(scenarios),
                "scenario_steps_per_s": steps / t_run,
                "mean_ego_speed_mps": mean_speed,
            }
            if part == "ngsim_part":
                entry[part]["skipped"] = skipped
            if args.metrics:
                entry[part]["metrics"] = closed_loop_metrics(eps)
                print(f"{name} [{part}]: {json.dumps({k: round(v, 3) for k, v in entry[part]['metrics'].items()})}")
            print(
                f"{name} [{part}]: {len(scenarios)} x {horizon} s in {t_run:.1f} s "
                f"({t_run / len(scenarios) * 1000:.0f} ms/scenario, {steps / t_run:.0f} scenario-steps/s, "
                f"mean ego speed {mean_speed:.1f} m/s)",
                flush=True,
            )
        if args.processes > 1:
            startup, wall, shard_s, eps = sharded_rollout(name, args, big, args.horizon)
            one = entry["full_part"]["wall_s"]
            entry["full_part_processes"] = {
                "processes": args.processes,
                "scenarios": len(big),
                "horizon_s": args.horizon,
                "wall_s": wall,
                "startup_s": startup,
                "shard_rollout_s": shard_s,
                "speedup_over_one_process": one / wall,
            }
            if args.metrics:
                entry["full_part_processes"]["metrics"] = closed_loop_metrics(eps)
            shards = ", ".join(f"{t:.1f}" for t in shard_s)
            print(
                f"{name} [full_part, {args.processes} processes]: {len(big)} x {args.horizon} s in {wall:.1f} s "
                f"after a start-up of {startup:.1f} s (shards {shards} s), {one / wall:.2f}x one process",
                flush=True,
            )
        results[name] = entry
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(results, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
