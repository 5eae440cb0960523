"""DrawLog: a test callback that writes what each rank trained on, item by item, to ``draws/rank{R}.jsonl`` under
the working directory (one line per item: epoch, scene id, augmented, and a hash of the item's ego state and ego
target, which differ between the expert and each surrounding vehicle of a window)."""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

import lightning as L


class DrawLog(L.Callback):
    def on_train_batch_start(self, trainer: L.Trainer, pl_module: L.LightningModule, batch, batch_idx: int) -> None:
        anchor = getattr(batch, "anchor", batch)  # a ContrastiveBatch's anchors are the items drawn
        state, target = anchor.ego_state.cpu().numpy(), anchor.ego_target.cpu().numpy()
        out = Path.cwd() / "draws"
        out.mkdir(exist_ok=True)
        with open(out / f"rank{trainer.global_rank}.jsonl", "a") as fh:
            for i in range(anchor.batch_size):
                digest = hashlib.sha1(state[i].tobytes() + target[i].tobytes()).hexdigest()[:16]
                row = {"epoch": trainer.current_epoch, "scene": anchor.scene_id[i], "aug": bool(anchor.augmented[i])}
                fh.write(json.dumps({**row, "item": digest}) + "\n")
