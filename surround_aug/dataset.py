"""SurroundAugDataset: the drop-in wrapper that adds surrounding vehicles as extra demonstrations.

It wraps any map-style dataset of scene-frame samples (expert in row 0), builds
the :class:`~surround_aug.index.SelectionIndex` once (cached on disk when asked),
and turns it into a per-epoch draw plan with a :mod:`~surround_aug.policies`
policy. Items ``[0, N)`` are the originals (expert frame), the rest the
augmented samples (selected vehicle's frame). The draw is a pure function of
``(seed, epoch, base index)``, and loading and reframing happen in
``__getitem__``, i.e. inside the DataLoader workers.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Callable
from typing import Any

import numpy as np
from torch.utils.data import Dataset

from surround_aug.datatypes.sample import Sample
from surround_aug.index import SelectionIndex
from surround_aug.policies import Adaptive, DrawPlan, PerEgo, PerScene, passing_counts
from surround_aug.reframe import recenter_on
from surround_aug.selection.candidates import SelectionConfig
from surround_aug.selection.filters import FilterConfig

#: Defaults (immutable): the paper's per-scene N_s = 1, tau = 0.5, and Eq. 1 with no filter.
DEFAULT_POLICY = PerScene()
DEFAULT_SELECTION = SelectionConfig()


class SurroundAugDataset(Dataset):
    """Originals plus the vehicles drawn by ``policy`` from each sample's eligible, filter-passing pool.

    Args:
        base: map-style dataset of :class:`Sample` in the scene frame, expert in row 0.
        policy: :class:`PerScene`, :class:`PerEgo` or :class:`~surround_aug.policies.Adaptive`.
        filters: the filters ``F`` (the issue's ``filters=``); when given it replaces ``selection.filters``.
        selection: eligibility (radius, observed steps, drivable tolerance), filters and the selection weight.
        include_original: keep the base samples (recentred on the expert) as items ``[0, N)``.
        seed: draw seed; with the epoch it determines every draw.
        transform: applied to each reframed sample (the featurizer), in the worker.
        freeze_draw: keep epoch 0's draw for every epoch.
        cache_dir: folder of the index cache (``base`` needs ``fingerprint()``).
        num_index_workers: processes of the index pass.
        progress: show the index pass's progress bar.

    Epochs: an item may be addressed as ``(epoch, item)``; the draw of that epoch is then used whatever
    :meth:`set_epoch` was last told, in any process, so :class:`~surround_aug.sampling.EpochSampler` (which
    yields such pairs) is right with ``persistent_workers=True``. A plain integer index uses the current epoch:
    call :meth:`set_epoch` before each epoch's iterator is created (a plain loop, or
    :class:`~surround_aug.lightning.SurroundAugCallback` under Lightning), as with ``DistributedSampler``.
    """

    def __init__(
        self,
        base: Dataset,
        policy: PerScene | PerEgo | Adaptive = DEFAULT_POLICY,
        filters: FilterConfig | None = None,
        selection: SelectionConfig = DEFAULT_SELECTION,
        include_original: bool = True,
        seed: int = 0,
        transform: Callable[[Sample], Any] | None = None,
        freeze_draw: bool = False,
        cache_dir: str | os.PathLike | None = None,
        num_index_workers: int = 0,
        progress: bool = True,
    ) -> None:
        if seed < 0:
            raise ValueError(f"seed must be >= 0, got {seed}")
        if filters is not None:
            selection = dataclasses.replace(selection, filters=filters)
        self.base = base
        self.policy = policy
        self.selection = selection
        self.include_original = bool(include_original)
        self.seed = int(seed)
        self.transform = transform
        self.freeze_draw = bool(freeze_draw)
        self.index = SelectionIndex.build(
            base, selection, num_workers=num_index_workers, cache_dir=cache_dir, progress=progress
        )
        if len(self.index) != len(base):
            raise ValueError(f"the selection index has {len(self.index)} samples but the base dataset {len(base)}")
        self.epoch = 0
        self.plan: DrawPlan = policy.plan(self.index, self.seed, 0)
        self._other_plans: dict[int, DrawPlan] = {}  # draws of epochs addressed as (epoch, item), at most two

    # ---- epochs and resume ----------------------------------------------------------------------------------------

    def set_epoch(self, epoch: int) -> None:
        """Re-draw for ``epoch`` (unless ``freeze_draw``); the length may change."""
        if epoch < 0:
            raise ValueError(f"epoch must be >= 0, got {epoch}")
        self.epoch = int(epoch)
        self.plan = self.policy.plan(self.index, self.seed, 0 if self.freeze_draw else self.epoch)
        self._other_plans.clear()

    def plan_for(self, epoch: int) -> DrawPlan:
        """The draw of ``epoch`` (the current one's is :attr:`plan`); a pure function of (seed, epoch)."""
        if epoch < 0:
            raise ValueError(f"epoch must be >= 0, got {epoch}")
        if epoch == self.epoch:
            return self.plan
        if epoch not in self._other_plans:
            if len(self._other_plans) >= 2:
                self._other_plans.pop(next(iter(self._other_plans)))
            self._other_plans[epoch] = self.policy.plan(self.index, self.seed, 0 if self.freeze_draw else epoch)
        return self._other_plans[epoch]

    def length_for(self, epoch: int) -> int:
        """Items in ``epoch`` (per-ego and adaptive draws may change the count)."""
        return self.num_originals + len(self.plan_for(epoch))

    def state_dict(self) -> dict[str, Any]:
        """What a resume needs: seed, epoch, and what the draw depends on (checked on load)."""
        return {
            "seed": self.seed,
            "epoch": self.epoch,
            "freeze_draw": self.freeze_draw,
            "policy": repr(self.policy),
            "selection": self.selection.fingerprint(),
            "num_samples": len(self.index),
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        """Restore seed and epoch (and so the draw); refuses a state of a different policy, selection or base."""
        for key, mine in (
            ("policy", repr(self.policy)),
            ("selection", self.selection.fingerprint()),
            ("num_samples", len(self.index)),
        ):
            if state.get(key) != mine:
                raise ValueError(f"state_dict {key} {state.get(key)!r} does not match this dataset's {mine!r}")
        self.seed = int(state["seed"])
        self.freeze_draw = bool(state["freeze_draw"])
        self.set_epoch(int(state["epoch"]))

    # ---- items ----------------------------------------------------------------------------------------------------

    @property
    def num_originals(self) -> int:
        return len(self.index) if self.include_original else 0

    def __len__(self) -> int:
        return self.num_originals + len(self.plan)

    def describe(self, item: int, epoch: int | None = None) -> tuple[int, int, float]:
        """``(base index, sample row, probability)`` of ``item`` (of ``epoch``; None: the current one) without
        loading it (row 0: the expert)."""
        plan = self.plan if epoch is None else self.plan_for(epoch)
        n = self.num_originals + len(plan)
        if not -n <= item < n:
            raise IndexError(f"item {item} out of range for {n} items")
        item = int(item) % n
        if item < self.num_originals:
            return item, 0, 1.0
        k = item - self.num_originals
        return int(plan.base_index[k]), int(plan.row[k]), float(plan.probability[k])

    def item_scene_ids(self, epoch: int | None = None) -> np.ndarray:
        """``(N,)`` the scene id of every item of ``epoch`` (None: the current one), vectorized (an augmented
        item's scene is its base sample's)."""
        plan = self.plan if epoch is None else self.plan_for(epoch)
        base = np.concatenate([np.arange(self.num_originals, dtype=np.int64), np.asarray(plan.base_index, np.int64)])
        return np.asarray(self.index.scene_ids)[base]

    def scene_id_of(self, item: int) -> str:
        """Scene id of ``item`` (for splitting by scene)."""
        return str(self.index.scene_ids[self.describe(item)[0]])

    def __getitem__(self, item: int | tuple[int, int]):
        epoch = None
        if isinstance(item, tuple):  # (epoch, item), from an EpochSampler
            epoch, item = (int(x) for x in item)
        base_index, row, probability = self.describe(item, epoch)
        sid, step = self.index.scene_ids[base_index], int(self.index.current_steps[base_index])
        try:
            sample = self.base[base_index]
            if sample.provenance.scene_id != sid or sample.provenance.current_step != step:
                raise ValueError(
                    f"the base dataset returned scene '{sample.provenance.scene_id}' step "
                    f"{sample.provenance.current_step}, but the index has scene '{sid}' step {step}: "
                    "the base changed since the index was built"
                )
            if sample.expert_row != 0:
                raise ValueError(f"the base sample has its expert in row {sample.expert_row}, not 0")
            out = recenter_on(sample, row, probability=probability)
            return out if self.transform is None else self.transform(out)
        except Exception as exc:
            of_epoch = "" if epoch is None else f" of epoch {epoch}"
            raise RuntimeError(
                f"SurroundAugDataset item {item}{of_epoch}: base index {base_index}, scene '{sid}', current step "
                f"{step}, selected row {row}: {type(exc).__name__}: {exc}"
            ) from exc

    # ---- reporting ------------------------------------------------------------------------------------------------

    @property
    def stats(self) -> dict[str, Any]:
        """Counts: samples, items, augmented, samples/scenes with no eligible or no passing vehicle, filtered out."""
        idx = self.index
        pools = idx.pool_sizes
        passing = passing_counts(idx)
        f = self.selection.filters
        by_filter = {}
        if "disp" in f.enabled:
            by_filter["disp"] = int((idx.displacement < f.d_min).sum())
        if "comf" in f.enabled:
            by_filter["comf"] = int((idx.comfort_violations > f.k_comf).sum())
        if "ttc" in f.enabled:
            by_filter["ttc"] = int((idx.ttc_violations > f.k_ttc).sum())
        scene_has = {}
        for sid, k in zip(idx.scene_ids.tolist(), pools.tolist(), strict=True):
            scene_has[sid] = scene_has.get(sid, False) or k > 0
        return {
            "samples": len(idx),
            "originals": self.num_originals,
            "augmented": len(self.plan),
            "items": len(self),
            "epoch": self.epoch,
            "eligible_vehicles": int(pools.sum()),
            "passing_vehicles": int(passing.sum()),
            "filtered_out": int((~idx.passes_filters).sum()),
            "filtered_out_by": by_filter,
            "samples_without_eligible": int((pools == 0).sum()),
            "samples_all_filtered_out": int(((pools > 0) & (passing == 0)).sum()),
            "scenes": len(scene_has),
            "scenes_without_eligible": int(sum(not v for v in scene_has.values())),
            "index_from_cache": idx.from_cache,
        }

    def report(self) -> str:
        """A few human-readable lines of :attr:`stats`."""
        s = self.stats
        lines = [
            f"SurroundAugDataset: {s['items']} items = {s['originals']} originals + {s['augmented']} augmented "
            f"(epoch {s['epoch']}, policy {self.policy})",
            f"  {s['samples']} base samples of {s['scenes']} scenes; {s['eligible_vehicles']} eligible vehicles, "
            f"{s['passing_vehicles']} pass the filters {sorted(self.selection.filters.enabled) or '(none)'}",
            f"  no augmented sample: {s['samples_without_eligible']} samples with no eligible vehicle "
            f"({s['scenes_without_eligible']} scenes), {s['samples_all_filtered_out']} with all filtered out",
        ]
        if s["filtered_out_by"]:
            lines.append(f"  filtered out: {s['filtered_out']} vehicles; failing each filter: {s['filtered_out_by']}")
        return "\n".join(lines)


def provenance_arrays(dataset: SurroundAugDataset) -> dict[str, np.ndarray]:
    """Per item ``(len,)`` arrays of base index, row and probability (what :meth:`describe` gives), vectorized."""
    n0 = dataset.num_originals
    return {
        "base_index": np.concatenate([np.arange(n0, dtype=np.int64), dataset.plan.base_index]),
        "row": np.concatenate([np.zeros(n0, np.int64), dataset.plan.row]),
        "probability": np.concatenate([np.ones(n0), dataset.plan.probability]),
    }
