"""``surround-aug generate``: write procedural scenes to a scene cache and print a summary.

``--for-split SPLIT`` writes just the scenes a split file names, with the generator settings in its
``meta.generator`` (the manifest ``curate-hard`` copied from the folder it was built from).
"""

from __future__ import annotations

import argparse
import dataclasses
import time
from collections import Counter

import numpy as np

from surround_aug.commands.usage import usage_error
from surround_aug.datatypes import AgentType


def add_arguments(parser: argparse.ArgumentParser) -> None:
    from surround_aug.io.procedural import KINDS

    parser.add_argument("--out", required=True, help="folder for the <scene_id>.scene.npz files (created)")
    parser.add_argument("-n", type=int, help="number of scenes (indices 0 .. n-1)")
    parser.add_argument(
        "--for-split",
        metavar="SPLIT",
        help="write only the scenes of this split file, with the seed and settings of its meta.generator "
        "(instead of -n and the settings below)",
    )
    parser.add_argument("--seed", type=int, default=0, help="stream seed (default 0)")
    parser.add_argument(
        "--duration", type=float, default=12.0, help="scene length in s (default 12; 17+ for closed loop)"
    )
    parser.add_argument(
        "--kinds", default=",".join(KINDS), help=f"comma-separated map kinds (default {','.join(KINDS)})"
    )
    parser.add_argument(
        "--situations",
        default="",
        help="comma-separated situations to build scenes for (one per scene, equally often), or 'all' "
        "(surround_aug.io.procedural.situations.SITUATIONS: one per nuPlan scenario type; default: none)",
    )
    parser.add_argument(
        "--shoulder-width",
        type=float,
        default=0.0,
        help="m of paved shoulder in the drivable area beyond the outer lanes and on the outside of connectors "
        "(default 0; the shipped closed-loop splits use 1.0)",
    )
    parser.add_argument(
        "--driver-types",
        default="",
        help="comma-separated driver types that cars are drawn from by their default shares, or 'all' "
        "(surround_aug.io.procedural.drivers.DRIVER_TYPES: cautious, normal, aggressive; default: none, one set "
        "of IDM ranges for every car)",
    )
    parser.add_argument("--noise", action="store_true", help="sensor-like noise on the non-expert agents")
    parser.add_argument("--workers", type=int, default=1, help="processes (default 1)")


def run(args: argparse.Namespace) -> int:
    from surround_aug.io.procedural import NoiseConfig, ProceduralConfig, cache_scenes

    if (args.n is None) == (args.for_split is None):
        usage_error("generate", "give -n N or --for-split SPLIT")
    if args.for_split is not None:
        return _for_split(args)
    if args.n < 0:
        usage_error("generate", f"-n must be >= 0, got {args.n}")
    from surround_aug.io.procedural.situations import SITUATIONS

    kinds = tuple(k.strip() for k in args.kinds.split(",") if k.strip())
    situations = tuple(k.strip() for k in args.situations.split(",") if k.strip())
    if situations == ("all",):
        from surround_aug.io.procedural.maps import EXTRA_KINDS

        situations = tuple(name for name in SITUATIONS if set(SITUATIONS[name].kinds) & set(kinds + EXTRA_KINDS))
    drivers = tuple(k.strip() for k in args.driver_types.split(",") if k.strip())
    if drivers == ("all",):
        from surround_aug.io.procedural.drivers import DRIVER_TYPES

        drivers = tuple(DRIVER_TYPES)
    try:
        config = ProceduralConfig(
            duration_s=args.duration, noise=NoiseConfig.sensor_like() if args.noise else NoiseConfig()
        )
        config = config.with_kinds(kinds)
        config = dataclasses.replace(
            config, situations=situations, shoulder_width=args.shoulder_width, driver_types=drivers
        )
    except ValueError as err:
        usage_error("generate", str(err))
    start = time.perf_counter()
    paths = cache_scenes(args.out, args.n, args.seed, config, workers=args.workers, progress=None)
    _summary(paths, time.perf_counter() - start, args.out, args.seed, config)
    return 0


def _for_split(args: argparse.Namespace) -> int:
    from surround_aug.io.procedural import cache_scenes
    from surround_aug.io.procedural.manifest import split_generator

    try:
        seed, indices, config = split_generator(args.for_split)
    except ValueError as err:
        usage_error("generate", f"--for-split: {err}")
    start = time.perf_counter()
    paths = cache_scenes(args.out, len(indices), seed, config, workers=args.workers, indices=indices, progress=None)
    _summary(paths, time.perf_counter() - start, args.out, seed, config)
    return 0


def _summary(paths, elapsed: float, out: str, seed: int, config) -> None:
    from surround_aug.io.scene_cache import read_scene

    kinds_seen: Counter[str] = Counter()
    situations_seen: Counter[str] = Counter()
    agents: Counter[str] = Counter()
    for path in paths:
        scene = read_scene(path)
        kinds_seen[scene.tags[0]] += 1
        situations_seen.update(t.removeprefix("situation:") for t in scene.tags if t.startswith("situation:"))
        types = scene.tracks.agent_type
        for t in AgentType:
            agents[t.name.lower()] += int(np.sum(types == t))
    print(f"wrote {len(paths)} scenes to {out} in {elapsed:.2f} s ({len(paths) / max(elapsed, 1e-9):.0f} scenes/s)")
    print(
        f"  duration {config.duration_s:g} s ({config.num_steps} steps of {config.dt:g} s), seed {seed}, "
        f"noise {'on' if config.noise.enabled else 'off'}, shoulder {config.shoulder_width:g} m"
    )
    print("  kinds: " + ", ".join(f"{k} {c}" for k, c in sorted(kinds_seen.items())))
    if situations_seen:
        print("  situations: " + ", ".join(f"{k} {c}" for k, c in sorted(situations_seen.items())))
    n = max(len(paths), 1)
    print("  agents per scene: " + ", ".join(f"{k} {agents[k] / n:.1f}" for k in ("vehicle", "pedestrian", "bicycle")))
