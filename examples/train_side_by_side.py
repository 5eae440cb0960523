"""Train the baseline and the augmented planner on the same scenes (same seed), side by side, and print both
validation results.

    python examples/train_side_by_side.py                          # short: 12 scenes, 2 epochs
    python examples/train_side_by_side.py --num-scenes 60 --epochs 8 --filters disp,ttc
    python examples/train_side_by_side.py --smoke                  # 8 scenes, 1 epoch, 2 batches (CI)
"""

from __future__ import annotations

import argparse

import lightning as L
import torch

from planners.datamodule import DrivingDataModule
from planners.pluto.module import PlutoModule

KEYS = ("val/loss", "val/reg_loss", "val/cls_loss", "val/min_ade", "val/min_fde", "val/miss_rate")


def run(augment: bool, args: argparse.Namespace) -> dict[str, float]:
    L.seed_everything(args.seed, verbose=False)
    data = DrivingDataModule(
        num_scenes=args.num_scenes,
        seed=args.seed,
        batch_size=args.batch_size,
        augment=augment,
        filters=args.filters,
        val_fraction=0.2,
        test_fraction=0.2,
        max_agents=16,
        max_polygons=32,
        points_per_polyline=11,
        ref_line_spacing=2.0,
        max_ref_points=60,
        max_ref_lines=4,
    )
    model = PlutoModule(preset="cpu", warmup_epochs=1, max_epochs=args.epochs)
    trainer = L.Trainer(
        max_epochs=args.epochs,
        accelerator="cpu",
        devices=1,
        gradient_clip_val=5.0,
        logger=False,
        enable_checkpointing=False,
        enable_model_summary=False,
        limit_train_batches=args.limit_train_batches,
    )
    trainer.fit(model, data)
    summary = data.summary()
    print(f"{'augmented' if augment else 'baseline'}: {summary['train_items']} training items per epoch")
    return {k: float(trainer.callback_metrics[k]) for k in KEYS}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--num-scenes", type=int, default=12)
    parser.add_argument("--epochs", type=int, default=2)
    parser.add_argument("--batch-size", type=int, default=16)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--filters", default="", help="augmentation filters, e.g. disp,ttc,comf")
    parser.add_argument("--limit-train-batches", type=float, default=1.0)
    parser.add_argument("--smoke", action="store_true", help="8 scenes, 1 epoch, 2 training batches (CI)")
    args = parser.parse_args()
    if args.smoke:
        args.num_scenes, args.epochs, args.limit_train_batches = 8, 1, 2
    torch.set_num_threads(1)
    results = {"baseline": run(False, args), "augmented": run(True, args)}
    print(f"{'metric':<16}{'baseline':>12}{'augmented':>12}")
    for key in KEYS:
        print(f"{key:<16}{results['baseline'][key]:>12.3f}{results['augmented'][key]:>12.3f}")


if __name__ == "__main__":
    main()
