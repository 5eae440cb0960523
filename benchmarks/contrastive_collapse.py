"""Why PLUTO's one-negative InfoNCE sat at ln 2: train the contrastive term alone and watch the embedding.

Same data, same init, one run per negatives mode (``pluto``: each anchor against its own negative; ``in_batch``:
against every positive and valid negative of the batch). Only the contrastive loss is optimised (AdamW, the
module's optimiser), so what the embedding does is the loss's doing. Per epoch (means over its batches): both
losses (whichever is optimised), cos(anchor, positive) and cos(anchor, negative), the embedding's norm and its
spread across the batch (std per dimension), the gradient norm into the projection's first layer, and how often
the anchor is closer to its positive than to its own negative.

    python benchmarks/contrastive_collapse.py [--scenes 200] [--epochs 6] [--out PATH]
"""

from __future__ import annotations

import argparse
import json
import statistics
from pathlib import Path

import torch
import torch.nn.functional as F

from planners.datamodule import DrivingDataModule
from planners.pluto.losses import CONTRASTIVE_NEGATIVES, contrastive_loss
from planners.pluto.module import PlutoModule


def run(negatives: str, args: argparse.Namespace) -> list[dict[str, float]]:
    torch.manual_seed(0)
    dm = DrivingDataModule(
        num_scenes=args.scenes,
        seed=0,
        stride=100,
        val_fraction=0.1,
        test_fraction=0.0,
        batch_size=32,
        max_agents=16,
        max_polygons=32,
        points_per_polyline=11,
        ref_line_spacing=2.0,
        max_ref_points=60,
        max_ref_lines=4,
        cost_map_size=0,
        contrastive=True,
    )
    dm.setup("fit")
    module = PlutoModule(preset="cpu", max_epochs=args.epochs, warmup_epochs=1, collision_weight=0.0).train()
    optimizer = module.configure_optimizers()["optimizer"]
    epochs = []
    for epoch in range(args.epochs):
        dm.set_epoch(epoch)
        rows: dict[str, list[float]] = {}
        for batch in dm.train_dataloader():
            b, valid = batch.batch_size, batch.negative_valid
            hidden = module.net(batch.concatenated(), num_decoded=1).hidden  # only the encoder matters here
            a, p, n = hidden[:b], hidden[b : 2 * b], hidden[2 * b :]
            losses = {mode: contrastive_loss(a, p, n, valid, negatives=mode) for mode in CONTRASTIVE_NEGATIVES}
            optimizer.zero_grad(set_to_none=True)
            losses[negatives].backward()
            grad = float(module.net.hidden_proj[0].weight.grad.norm())
            optimizer.step()
            with torch.no_grad():
                an, pn, nn_ = (F.normalize(x, dim=-1) for x in (a, p, n))
                cos_ap, cos_an = (an * pn).sum(-1), (an * nn_).sum(-1)
                values = {
                    "loss_pluto": float(losses["pluto"]),
                    "loss_in_batch": float(losses["in_batch"]),
                    "cos_anchor_positive": float(cos_ap.mean()),
                    "cos_anchor_negative": float(cos_an[valid].mean()) if valid.any() else float("nan"),
                    "embedding_norm": float(a.norm(dim=-1).mean()),
                    "embedding_spread": float(a.std(0).mean()),
                    "projection_grad_norm": grad,
                    "own_negative_accuracy": float((cos_ap > cos_an)[valid].float().mean()) if valid.any() else 0.0,
                }
            for key, value in values.items():
                rows.setdefault(key, []).append(value)
        epochs.append({"epoch": epoch, **{k: statistics.fmean(v) for k, v in rows.items()}})
        e = epochs[-1]
        print(
            f"{negatives:>8} epoch {epoch}: pluto loss {e['loss_pluto']:.4f}, in-batch loss {e['loss_in_batch']:.3f}, "
            f"cos(a,p) {e['cos_anchor_positive']:.4f}, cos(a,n) {e['cos_anchor_negative']:.4f}, "
            f"|h| {e['embedding_norm']:.2f}, spread {e['embedding_spread']:.3f}, grad {e['projection_grad_norm']:.1e}, "
            f"own-negative accuracy {e['own_negative_accuracy']:.2f}",
            flush=True,
        )
    return epochs


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=200, help="procedural scenes (one sample each)")
    parser.add_argument("--epochs", type=int, default=6)
    parser.add_argument("--threads", type=int, default=1)
    parser.add_argument(
        "--out", type=Path, default=Path(__file__).resolve().parent / "results" / "contrastive_collapse.json"
    )
    args = parser.parse_args(argv)
    torch.set_num_threads(args.threads)
    result = {"args": {k: str(v) for k, v in vars(args).items()}}
    result |= {mode: run(mode, args) for mode in CONTRASTIVE_NEGATIVES}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(result, indent=2))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
