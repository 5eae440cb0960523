"""Training throughput: samples/s with the surrounding-vehicle augmentation against without it (same model, same
scenes, measured in one run, alternating), and samples/s of each model preset on pre-fetched batches.

    python benchmarks/training_throughput.py                       # CPU, short
    python benchmarks/training_throughput.py --device cuda --preset pluto --bf16 --presets pluto

A step = load + featurize + collate a batch (DataLoader) + forward + losses + backward + AdamW step.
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
        augment=augment, val_fraction=0.1, test_fraction=0.1, max_agents=args.max_agents,
        max_polygons=args.max_polygons, points_per_polyline=args.points_per_polyline,
        ref_line_spacing=args.ref_line_spacing, max_ref_points=args.max_ref_points, max_ref_lines=4,
    )
    dm.setup("fit")
    return dm


def _train_steps(module: PlutoModule, batches, steps: int, device: str, bf16: bool) -> tuple[float, int]:
    """Seconds and samples of ``steps`` training steps drawn from the iterable ``batches`` (first step excluded)."""
    optimizer = torch.optim.AdamW(decay_groups(module.net, 1e-4), lr=1e-3)
    module.train()
    start, samples = None, 0
    autocast = torch.autocast(device, dtype=torch.bfloat16) if bf16 else contextlib.nullcontext()
    for i, batch in enumerate(batches):
        if i > steps:
            break
        if i == 1:
            if device == "cuda":
                torch.cuda.synchronize()
            start = time.perf_counter()
        batch = batch.to(device)
        with autocast:
            out = module.net(batch)
            loss = sum(module._supervised_losses(batch, out).values())
        optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(module.net.parameters(), 5.0)
        optimizer.step()
        if i >= 1:
            samples += batch.batch_size
    if device == "cuda":
        torch.cuda.synchronize()
    return time.perf_counter() - start, samples


def _cycle(loader):
    while True:
        yield from loader


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-scenes", type=int, default=16)
    parser.add_argument("--steps", type=int, default=8, help="timed steps per measurement")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch-size", type=int, default=32)
    parser.add_argument("--num-workers", type=int, default=0)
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
    rates: dict[str, list[float]] = {name: [] for name in loaders}
    for _ in range(args.repeats):
        for name, loader in loaders.items():  # alternate so both see the same machine load
            torch.manual_seed(0)
            module = PlutoModule(preset=args.preset).to(args.device)
            seconds, samples = _train_steps(module, _cycle(loader), args.steps, args.device, args.bf16)
            rates[name].append(samples / seconds)
    medians = {name: statistics.median(v) for name, v in rates.items()}
    ratio = medians["augmented"] / medians["baseline"]
    print(f"with augmentation vs without ({args.preset} preset, batch {args.batch_size}, {args.device}): "
          f"{medians['augmented']:.1f} vs {medians['baseline']:.1f} samples/s, ratio {ratio:.3f} (goal >= 0.95)")

    fetched = [b for b, _ in zip(_cycle(loaders["baseline"]), range(args.steps + 1), strict=False)]
    presets = {}
    for preset in args.presets.split(","):
        values = []
        for _ in range(args.repeats):
            torch.manual_seed(0)
            module = PlutoModule(preset=preset).to(args.device)
            seconds, samples = _train_steps(module, fetched, args.steps, args.device, args.bf16)
            values.append(samples / seconds)
        presets[preset] = {"samples_per_s": statistics.median(values), "runs": values,
                           "parameters": module.net.num_parameters()}
        print(f"preset {preset} ({presets[preset]['parameters'] / 1e6:.2f} M params, model step only): "
              f"{presets[preset]['samples_per_s']:.1f} samples/s")
    result = {
        "args": {k: str(v) for k, v in vars(args).items()},
        "augmentation": {"baseline_samples_per_s": medians["baseline"], "augmented_samples_per_s":
                         medians["augmented"], "ratio": ratio, "runs": rates},
        "presets": presets,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
