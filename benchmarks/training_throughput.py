"""Training throughput: samples/s with the surrounding-vehicle augmentation against without it, anchor samples/s
with PLUTO's contrastive imitation learning (CIL) on against off (same model, same scenes, measured in one run,
steps interleaved), and samples/s of each model preset on pre-fetched batches.

    python benchmarks/training_throughput.py                       # CPU, short
    python benchmarks/training_throughput.py --device cuda --preset pluto --bf16 --presets pluto

A step = load + featurize + collate a batch (DataLoader) + forward + losses + backward + AdamW step. With
``--num-workers 1`` (the default, as in the training configs) loading, the augmentation (selection, reframing, route
matching) and featurization run in a worker process and overlap the model step in the main one. The two loaders
(same scenes, same seed; the augmented one adds the selected surrounding vehicles to the originals) each feed
their own copy of the same model (same init); their steps are interleaved one by one, so bursts of load on a
shared machine hit both alike. Every timed step comes from one epoch of its loader (``steps + 1`` batches are
needed, else the run stops with an error), so worker start-ups at epoch boundaries are not timed; the first round
is excluded. Rates are medians of the per-step rates over all repeats. The loaders alone are timed too.
The CIL comparison feeds the un-augmented scenes with ``contrastive`` off and on (a step with CIL = anchors,
positives and negatives through the encoder, anchors and positives through the decoder, every loss term); its
rate counts anchors. Writes JSON to ``--out`` (default ``benchmarks/results/training_throughput.json``).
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
from planners.pluto.module import PlutoModule, adamw


def _data(args: argparse.Namespace, augment: bool, contrastive: bool = False) -> DrivingDataModule:
    dm = DrivingDataModule(
        contrastive=contrastive,
        cost_map_size=args.cost_map_size,
        num_scenes=args.num_scenes,
        seed=0,
        batch_size=args.batch_size,
        num_workers=args.num_workers,
        stride=args.stride,
        augment=augment,
        val_fraction=0.1,
        test_fraction=0.1,
        max_agents=args.max_agents,
        max_polygons=args.max_polygons,
        points_per_polyline=args.points_per_polyline,
        ref_line_spacing=args.ref_line_spacing,
        max_ref_points=args.max_ref_points,
        max_ref_lines=4,
    )
    dm.setup("fit")
    return dm


class _Stepper:
    """One model + AdamW; ``step(batch)`` = forward + the module's weighted losses (``compute_losses``, CIL
    included for a contrastive batch) + backward + clip + optimizer step."""

    def __init__(self, preset: str, device: str, bf16: bool, with_cost_map: bool = True) -> None:
        torch.manual_seed(0)
        self.module = PlutoModule(preset=preset, collision_weight=1.0 if with_cost_map else 0.0).to(device).train()
        self.optimizer = adamw(self.module.net, 1e-3, 1e-4)  # as PlutoModule.configure_optimizers
        self.device = device
        self.autocast = (lambda: torch.autocast(device, dtype=torch.bfloat16)) if bf16 else contextlib.nullcontext

    def step(self, batch) -> int:
        batch = batch.to(self.device)
        with self.autocast():
            loss = self.module.compute_losses(batch)[1]
        self.optimizer.zero_grad(set_to_none=True)
        loss.backward()
        torch.nn.utils.clip_grad_norm_(self.module.net.parameters(), 5.0)
        self.optimizer.step()
        if self.device == "cuda":
            torch.cuda.synchronize()
        return batch.batch_size


def _interleaved_steps(steppers: dict[str, _Stepper], loaders: dict, steps: int) -> dict[str, list[float]]:
    """Samples/s of each training step, the loaders' steps interleaved one by one (order swapped every round) so
    all see the same machine load; a step's time = waiting for its batch + the model step. Round 0 (the workers'
    start) is not timed."""
    iterators = {name: iter(loader) for name, loader in loaders.items()}
    rates: dict[str, list[float]] = {name: [] for name in loaders}
    names = list(loaders)
    for i in range(steps + 1):
        for name in names if i % 2 == 0 else names[::-1]:
            start = time.perf_counter()
            samples = steppers[name].step(next(iterators[name]))
            if i >= 1:
                rates[name].append(samples / (time.perf_counter() - start))
    return rates


def _train_steps(stepper: _Stepper, batches: list, steps: int) -> list[float]:
    """Samples/s of each step over pre-fetched ``batches`` (the first step excluded)."""
    rates = []
    for i, batch in enumerate(batches[: steps + 1]):
        start = time.perf_counter()
        samples = stepper.step(batch)
        if i >= 1:
            rates.append(samples / (time.perf_counter() - start))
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
    parser.add_argument("--cost-map-size", type=int, default=100, help="cost map pixels (0: no collision loss)")
    parser.add_argument("--out", type=Path, default=Path(__file__).parent / "results" / "training_throughput.json")
    args = parser.parse_args()
    torch.set_num_threads(args.threads)

    loaders = {
        name: _data(args, augment).train_dataloader() for name, augment in (("baseline", False), ("augmented", True))
    }
    for name, loader in loaders.items():
        if len(loader) <= args.steps:
            parser.error(
                f"the {name} loader has {len(loader)} batches per epoch, {args.steps + 1} are needed: "
                "raise --num-scenes or lower --stride"
            )
    rates: dict[str, list[float]] = {name: [] for name in loaders}  # per step, pooled over repeats
    loader_rates: dict[str, list[float]] = {name: [] for name in loaders}
    single_rates: dict[str, list[float]] = {name: [] for name in loaders}
    for _ in range(args.repeats):  # same model (same init), one per loader, steps interleaved
        steppers = {name: _Stepper(args.preset, args.device, args.bf16, args.cost_map_size > 0) for name in loaders}
        for name, values in _interleaved_steps(steppers, loaders, args.steps).items():
            rates[name] += values
        for name, loader in loaders.items():  # each alone, as in a training run (one loader, one worker)
            single = _interleaved_steps(
                {name: _Stepper(args.preset, args.device, args.bf16, args.cost_map_size > 0)},
                {name: loader},
                args.steps,
            )
            single_rates[name] += single[name]
            loader_rates[name].append(_loader_rate(loader, args.steps))
    medians = {name: statistics.median(v) for name, v in rates.items()}
    loader_medians = {name: statistics.median(v) for name, v in loader_rates.items()}
    ratio = medians["augmented"] / medians["baseline"]
    print(
        f"with augmentation vs without ({args.preset} preset, batch {args.batch_size}, {args.num_workers} workers, "
        f"{args.device}): {medians['augmented']:.1f} vs {medians['baseline']:.1f} samples/s, ratio {ratio:.3f} "
        f"(goal >= 0.95)"
    )
    single = {name: statistics.median(v) for name, v in single_rates.items()}
    print(
        f"each loader alone in its own run (full step): augmented {single['augmented']:.1f}, baseline "
        f"{single['baseline']:.1f} samples/s (goal >= 100)"
    )
    print(
        f"loaders alone: augmented {loader_medians['augmented']:.1f}, baseline {loader_medians['baseline']:.1f} "
        "samples/s"
    )

    cil_loaders = {
        name: _data(args, False, contrastive).train_dataloader() for name, contrastive in (("off", False), ("on", True))
    }
    cil_rates: dict[str, list[float]] = {name: [] for name in cil_loaders}
    cil_single: dict[str, list[float]] = {name: [] for name in cil_loaders}
    for _ in range(args.repeats):
        steppers = {name: _Stepper(args.preset, args.device, args.bf16, args.cost_map_size > 0) for name in cil_loaders}
        for name, values in _interleaved_steps(steppers, cil_loaders, args.steps).items():
            cil_rates[name] += values
        for name, loader in cil_loaders.items():
            alone = _Stepper(args.preset, args.device, args.bf16, args.cost_map_size > 0)
            cil_single[name] += _interleaved_steps({name: alone}, {name: loader}, args.steps)[name]
    cil = {name: statistics.median(v) for name, v in cil_rates.items()}
    cil_alone = {name: statistics.median(v) for name, v in cil_single.items()}
    print(
        f"CIL on vs off (anchor samples/s, {args.preset} preset, cost map {args.cost_map_size} px): "
        f"{cil['on']:.1f} vs {cil['off']:.1f}, ratio {cil['on'] / cil['off']:.3f}; each alone in its own run: "
        f"on {cil_alone['on']:.1f}, off {cil_alone['off']:.1f} (goal: on >= 90)"
    )

    fetched = [b for b, _ in zip(loaders["baseline"], range(args.steps + 1), strict=False)]
    presets = {}
    for preset in args.presets.split(","):
        values = []
        for _ in range(args.repeats):
            stepper = _Stepper(preset, args.device, args.bf16)
            values += _train_steps(stepper, fetched, args.steps)
        presets[preset] = {
            "samples_per_s": statistics.median(values),
            "step_rates": values,
            "parameters": stepper.module.net.num_parameters(),
        }
        print(
            f"preset {preset} ({presets[preset]['parameters'] / 1e6:.2f} M params, model step only): "
            f"{presets[preset]['samples_per_s']:.1f} samples/s"
        )
    result = {
        "args": {k: str(v) for k, v in vars(args).items()},
        "augmentation": {
            "baseline_samples_per_s": medians["baseline"],
            "augmented_samples_per_s": medians["augmented"],
            "ratio": ratio,
            "step_rates": rates,
            "single_loader_full_step_samples_per_s": single,
            "single_loader_step_rates": single_rates,
            "loader_only_samples_per_s": loader_medians,
            "loader_only_runs": loader_rates,
            "batches_per_epoch": {name: len(loader) for name, loader in loaders.items()},
        },
        "contrastive": {
            "off_anchor_samples_per_s": cil["off"],
            "on_anchor_samples_per_s": cil["on"],
            "ratio": cil["on"] / cil["off"],
            "alone_anchor_samples_per_s": cil_alone,
            "step_rates": cil_rates,
            "alone_step_rates": cil_single,
        },
        "presets": presets,
    }
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
