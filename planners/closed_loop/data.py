"""The closed-loop test set: scenarios from a hard split or from held-out scenes, and a DDP sampler that
evaluates every scenario exactly once.

``torch.utils.data.DistributedSampler`` pads the index list with repeats so that every rank gets the same count;
in closed loop that would score some scenarios twice. :class:`ExactShardSampler` shards without padding (ranks
may get one scenario more than others); ``ClosedLoopMetrics`` dedupes by scenario id as a second guard. It
subclasses ``DistributedSampler`` so that Lightning keeps it instead of injecting its own padded sampler. A rank
left with no scenario (fewer scenarios than ranks) simulates scenario 0 once more, because Lightning refuses an
empty test loader; the metric and the table keep each scenario once (by id), so the answers are those of one
process (``tests/distributed``).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml
from torch.utils.data import DataLoader, Dataset

from planners.eval_shards import FixedShardSampler
from planners.scenarios.hard_split import HISTORY_STEPS, load_split
from planners.sim.scenarios import SIM_DT, ClosedLoopScenario
from surround_aug.datatypes import SampleWindow, Scene
from surround_aug.errors import DataFormatError, SceneValidationError
from surround_aug.windows import designate_expert


@dataclass(frozen=True, eq=False)
class ScenarioSet(Dataset):
    """A map-style dataset of closed-loop scenarios, with what was skipped building it.

    Attributes:
        scenarios: the scenarios, in a fixed order (item ``i`` is ``scenarios[i]``).
        skipped: reason -> count of scenes or split entries that gave no scenario (reported, never silent).
        source: where the scenarios came from, for reports (a split file, ``procedural seed 1``, ...).
    """

    scenarios: tuple[ClosedLoopScenario, ...]
    skipped: dict[str, int] = field(default_factory=dict)
    source: str = ""

    def __len__(self) -> int:
        return len(self.scenarios)

    def __getitem__(self, index: int) -> ClosedLoopScenario:
        return self.scenarios[index]

    def describe(self) -> str:
        """One line: how many scenarios, from where, and what was skipped."""
        skips = ", ".join(f"{n} {why}" for why, n in self.skipped.items() if n) or "none"
        return f"{len(self)} closed-loop scenarios from {self.source or 'scenes'} (skipped: {skips})"


def scenarios_from_scenes(scenes: Iterable[Scene], start_step: int | None = None, source: str = "") -> ScenarioSet:
    """One scenario per scene (:meth:`ClosedLoopScenario.from_scene`: start at 2 s, the recorded expert, or the
    vehicle nearest the origin). Scenes not at 10 Hz, without an ego candidate or whose expert is not observed
    after the start step are counted in ``skipped``."""
    out, skipped = [], Counter()
    for scene in scenes:
        if abs(scene.dt - SIM_DT) > 1e-6:
            skipped[f"scenes not at {SIM_DT} s"] += 1
            continue
        try:
            spec = ClosedLoopScenario.from_scene(scene, start_step=start_step)
        except SceneValidationError:
            skipped["scenes without an observed ego at the start step"] += 1
            continue
        if spec.expert_last_step() <= spec.start_step:
            skipped["scenes whose expert is observed only at the start step"] += 1
            continue
        out.append(spec)
    return ScenarioSet(tuple(out), dict(skipped), source)


def split_horizon_s(path: str | Path) -> float | None:
    """``meta.horizon_s`` of a split file written by ``curate-hard`` (None when absent)."""
    doc = yaml.safe_load(Path(path).read_text())
    meta = doc.get("meta") if isinstance(doc, dict) else None
    value = meta.get("horizon_s") if isinstance(meta, dict) else None
    return float(value) if value is not None else None


def scenarios_from_split(path: str | Path, scenes: Iterable[Scene]) -> ScenarioSet:
    """The scenarios of a ``curate-hard`` split file, looked up by scene id among ``scenes``.

    The expert row is re-derived as ``curate-hard`` did (``designate_expert`` over 2 s of history and the split's
    ``meta.horizon_s``), falling back to :meth:`ClosedLoopScenario.from_scene`'s rule. A window listed under several
    types is simulated once (its first type), counted in ``skipped``. A scene id missing from ``scenes`` raises
    :class:`DataFormatError` naming the file and the entry.
    """
    path = Path(path)
    entries = load_split(path)
    by_id = {s.scene_id: s for s in scenes}
    horizon = split_horizon_s(path)
    window = SampleWindow(HISTORY_STEPS + 1, int(round(horizon / SIM_DT))) if horizon else None
    out, seen, skipped = [], set(), Counter()
    for i, entry in enumerate(entries):
        scene = by_id.get(entry.scene_id)
        if scene is None:
            raise DataFormatError(
                str(path),
                f"scenarios[{i}].scene_id",
                f"scene '{entry.scene_id}' is not among the {len(by_id)} test scenes loaded",
            )
        if entry.scenario_id in seen:
            skipped["split entries repeating a window under another type"] += 1
            continue
        seen.add(entry.scenario_id)
        row = designate_expert(scene, entry.start_step, window) if window is not None else -1
        try:
            spec = ClosedLoopScenario.from_scene(
                scene, start_step=entry.start_step, expert_row=row if row >= 0 else None, scenario_type=entry.type
            )
        except SceneValidationError as err:
            raise DataFormatError(str(path), f"scenarios[{i}]", str(err)) from err
        out.append(spec)
    return ScenarioSet(tuple(out), dict(skipped), str(path))


def shard_indices(num_items: int, world_size: int, rank: int) -> np.ndarray:
    """``(n_rank,)`` int64 items of ``rank``: ``rank, rank + world_size, ...``. Every item goes to exactly one rank,
    none is repeated; counts differ by at most one between ranks."""
    if world_size < 1 or not 0 <= rank < world_size:
        raise ValueError(f"rank {rank} is not in [0, world_size={world_size})")
    return np.arange(rank, num_items, world_size, dtype=np.int64)


class ExactShardSampler(FixedShardSampler):
    """Each rank's :func:`shard_indices`, in order, without the padding of ``DistributedSampler`` (an empty rank:
    scenario 0 again, deduped by id downstream; see the module docstring).

    ``num_replicas`` / ``rank`` default to the initialised process group (1 / 0 without one).
    """

    def shard(self, num_items: int, world_size: int, rank: int) -> np.ndarray:
        return shard_indices(num_items, world_size, rank)


def collate_scenarios(items: Sequence[ClosedLoopScenario]) -> list[ClosedLoopScenario]:
    """A batch of scenarios is the list itself (the simulator stacks it)."""
    return list(items)


def scenario_loader(
    scenarios: ScenarioSet, batch_size: int, num_replicas: int | None = None, rank: int | None = None
) -> DataLoader:
    """Batches of ``batch_size`` scenarios of this rank's shard (:class:`ExactShardSampler`), in the main process
    (scenes are large; the rollout batches them)."""
    if batch_size < 1:
        raise ValueError(f"batch_size must be >= 1, got {batch_size}")
    return DataLoader(
        scenarios,
        batch_size=batch_size,
        sampler=ExactShardSampler(scenarios, num_replicas, rank),
        collate_fn=collate_scenarios,
        num_workers=0,
    )
