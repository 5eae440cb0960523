"""Training throughput: samples/s with the surrounding-vehicle augmentation against without it (same model, same
scenes, measured in one run, alternating), and samples/s of each model preset on pre-fetched batches.

    python benchmarks/training_throughput.py                       # CPU, short
    python benchmarks/training_throughput.py --device cuda --preset pluto --bf16 --presets pluto

A step = load + featurize + collate a batch (DataLoader) + forward + losses + backward + AdamW step. With
``--num-workers 1`` (the default, as in the training configs) loading, the augmentation (selection, reframing, route
matching) and featurization run in a worker process and overlap the model step in the main one. Every timed step
of a measurement comes from one epoch of its loader (the loader needs ``steps + 1`` batches, else the run stops
with an error), so worker start-ups at epoch boundaries are not timed; the first step is excluded. Rates are
medians over the per-step rates of all repeats (robust to bursts of load on a shared machine), and the two
loaders alternate run by run.
Writes JSON to ``--out`` (default ``benchmarks/results/training_throughput.json``).
"""

from __future__ import annotations

import argparse
import contextlib
import json
import statistics
import time
from pathlib import Path

import torch

from planners.datamodule import DrivingDataModule
from planners.pluto.module import PlutoModule, decay_groups


def _data(args: argparse.Namespace, augment: bool) -> DrivingDataModule:
    dm = DrivingDataModule(
        num_scenes=args.num_scenes, seed=0, batch_size=args.batch_size, num_workers=args.num_workers,
        stride=args.stride, augment=augment, val_fraction=0.1, test_fraction=0.1, max_agents=args.max_agents,
        max_polygons=args.max_polygons, points_per_polyline=args.points_per_polyline,
        ref_line_spacing=args.ref_line_spacing, max_ref_points=args.max_ref_points, max_ref_lines=4,
    )
    dm.setup("fit")
    return dm


def _train_steps(module: PlutoModule, batches, steps: int, device: str, bf16: bool) -> list[float]:
    """Samples/s of each of ``steps`` training steps drawn from the iterable ``batches`` (the first step, which
    starts the loader's worker, excluded); a step's time runs from the end of the previous step, so it includes
    waiting for the batch."""
    optimizer = torch.optim.AdamW(decay_groups(module.net, 1e-4), lr=1e-3)
    module.train()
    rates: list[float] = []
    autocast = torch.autocast(device, dtype=torch.bfloat16) if bf16 else contextlib.nullcontext()
    last = time.perf_counter()
    for i, batch in enumerate(batches):
        if i > steps:
            break
        batch = batch.to(device)
        with autocast:
            out = module.net(batch)
            loss = sum(module._supervised_losses(batch, out).values())
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(module.net.parameters(), 5.0)
        optimizer.step()
        if device == "cuda":
            torch.cuda.synchronize()
        now = time.perf_counter()
        if i >= 1:
            rates.append(batch.batch_size / (now - last))
        last = now
    return rates


def _loader_rate(loader, steps: int) -> float:
    """Samples/s of the loader alone (batches ``1..steps``, no model step)."""
    start, samples = None, 0
    for i, batch in enumerate(loader):
        if i > steps:
            break
        if i == 1:
            start = time.perf_counter()
        if i >= 1:
            samples += batch.batch_size
    return samples / (time.perf_counter() - start)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-scenes", type=int, default=160, help="procedural scenes (3 samples each at stride 10)")
    parser.add_argument("--stride", type=int, default=10)
    parser.add_argument("--steps", type=int, default=8, help="timed steps per measurement")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch-size", type=int, default=32)
    parser.add_argument("--num-workers", type=int, default=1, help="DataLoader workers (the configs use 1)")
    parser.add_argument("--threads", type=int, default=1, help="torch threads (2 oversubscribes a shared 2-core box)")
    parser.add_argument("--preset", default="cpu", help="preset of the augmentation comparison")
    parser.add_argument("--presets", default="cpu,pluto", help="presets timed on pre-fetched batches")
    parser.add_argument("--device", default="cpu")
    parser.add_argument("--bf16", action="store_true", help="bf16 autocast")
    parser.add_argument("--max-agents", type=int, default=16)
    parser.add_argument("--max-polygons", type=int, default=32)
    parser.add_argument("--points-per-polyline", type=int, default=11)
    parser.add_argument("--ref-line-spacing", type=float, default=2.0)
    parser.add_argument("--max-ref-points", type=int, default=60)
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "training_throughput.json")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    loaders = {name: _data(args, augment).train_dataloader() for name, augment in (("baseline", False),
                                                                                    ("augmented", True))}
    for name, loader in loaders.items():
        if len(loader) <= args.steps:
            parser.error(f"the {name} loader has {len(loader)} batches per epoch, {args.steps + 1} are needed: "
                         "raise --num-scenes or lower --stride")
    rates: dict[str, list[float]] = {name: [] for name in loaders}  # per step, pooled over repeats
    loader_rates: dict[str, list[float]] = {name: [] for name in loaders}
    for _ in range(args.repeats):
        for name, loader in loaders.items():  # alternate so both see the same machine load
            torch.manual_seed(0)
            module = PlutoModule(preset=args.preset).to(args.device)
            rates[name] += _train_steps(module, loader, args.steps, args.device, args.bf16)
            loader_rates[name].append(_loader_rate(loader, args.steps))
    medians = {name: statistics.median(v) for name, v in rates.items()}
    loader_medians = {name: statistics.median(v) for name, v in loader_rates.items()}
    ratio = medians["augmented"] / medians["baseline"]
    print(f"with augmentation vs without ({args.preset} preset, batch {args.batch_size}, {args.num_workers} workers, "
          f"{args.device}): {medians['augmented']:.1f} vs {medians['baseline']:.1f} samples/s, ratio {ratio:.3f} "
          f"(goal >= 0.95)")
    print(f"loaders alone: augmented {loader_medians['augmented']:.1f}, baseline {loader_medians['baseline']:.1f} "
          "samples/s")

    fetched = [b for b, _ in zip(loaders["baseline"], range(args.steps + 1), strict=False)]
    presets = {}
    for preset in args.presets.split(","):
        values = []
        for _ in range(args.repeats):
            torch.manual_seed(0)
            module = PlutoModule(preset=preset).to(args.device)
            values += _train_steps(module, fetched, args.steps, args.device, args.bf16)
        presets[preset] = {"samples_per_s": statistics.median(values), "step_rates": values,
                           "parameters": module.net.num_parameters()}
        print(f"preset {preset} ({presets[preset]['parameters'] / 1e6:.2f} M params, model step only): "
              f"{presets[preset]['samples_per_s']:.1f} samples/s")
    result = {
        "args": {k: str(v) for k, v in vars(args).items()},
        "augmentation": {"baseline_samples_per_s": medians["baseline"], "augmented_samples_per_s":
                         medians["augmented"], "ratio": ratio, "step_rates": rates,
                         "loader_only_samples_per_s": loader_medians, "loader_only_runs": loader_rates,
                         "batches_per_epoch": {name: len(loader) for name, loader in loaders.items()}},
        "presets": presets,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
