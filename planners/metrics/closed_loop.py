"""torchmetrics wrappers of the closed-loop metrics: DDP-reducible ``cat`` states keyed by scenario id."""

from __future__ import annotations

import hashlib
from collections.abc import Sequence

import numpy as np
import torch
from torchmetrics import Metric

from planners.metrics.episode import ClosedLoopEpisode
from planners.metrics.functional import (
    SCENARIO_COLUMNS,
    aggregate_columns,
    aggregate_scores,
    scenario_columns,
    score_episode,
)

#: Per-scenario columns kept as states: every sub-score, the scenario's CLS-NR and the 0/1 flags
#: (``speed_limit_known``; counted, never weighted).
SCORE_COLUMNS = SCENARIO_COLUMNS


def scenario_hash(scenario_id: str) -> int:
    """A stable signed int64 of a scenario id (blake2b, same in every process)."""
    digest = hashlib.blake2b(scenario_id.encode(), digest_size=8).digest()
    return int.from_bytes(digest, "little", signed=True)


def closed_loop_metrics(episodes: Sequence[ClosedLoopEpisode]) -> dict[str, float]:
    """Functional twin of :class:`ClosedLoopMetrics`: means over the (deduplicated) episodes and ``cls_nr``."""
    rows = dedupe_rows([{"scenario_id": e.scenario_id, **score_episode(e)} for e in episodes])
    return aggregate_scores(rows)


def dedupe_rows(rows: Sequence[dict]) -> list[dict]:
    """Keep the first row of each ``scenario_id``."""
    seen: set[str] = set()
    out = []
    for r in rows:
        if r["scenario_id"] not in seen:
            seen.add(r["scenario_id"])
            out.append(r)
    return out


class ClosedLoopMetrics(Metric):
    """Means of nuPlan's CLS-NR sub-scores and CLS-NR over scenarios, deduplicated by scenario id.

    ``update(episodes)`` scores each episode with :func:`~planners.metrics.functional.score_episode`;
    ``compute()`` keeps one row per scenario id (a DDP padded sampler may repeat one) and returns a dict
    of float64 tensors: one mean per sub-score, ``cls_nr``, ``num_scenarios`` and
    ``scenarios_without_speed_limit`` (how many had no known limit on the ego's path).
    """

    higher_is_better = True
    is_differentiable = False
    full_state_update = False

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        self.add_state("scenario_ids", default=[], dist_reduce_fx="cat")
        for name in SCORE_COLUMNS:
            self.add_state(name, default=[], dist_reduce_fx="cat")

    def update(self, episodes: Sequence[ClosedLoopEpisode]) -> None:
        rows = [score_episode(e) for e in episodes]
        self.update_scores([e.scenario_id for e in episodes], rows)

    def update_scores(self, scenario_ids: Sequence[str], rows: Sequence[dict[str, float]]) -> None:
        """Add already-scored scenarios (rows of :func:`score_episode`)."""
        if len(scenario_ids) != len(rows):
            raise ValueError(f"{len(scenario_ids)} scenario ids for {len(rows)} score rows")
        if not rows:
            return
        ids = torch.tensor([scenario_hash(s) for s in scenario_ids], dtype=torch.int64, device=self.device)
        self.scenario_ids.append(ids)
        cols = [scenario_columns(r) for r in rows]
        for name in SCORE_COLUMNS:
            vals = torch.tensor([c[name] for c in cols], dtype=torch.float64, device=self.device)
            getattr(self, name).append(vals)

    def _cat(self, state) -> torch.Tensor:
        if isinstance(state, torch.Tensor):
            return state
        return torch.cat(state) if state else torch.zeros(0)

    def compute(self) -> dict[str, torch.Tensor]:
        ids = self._cat(self.scenario_ids).cpu().numpy()
        if len(ids) == 0:
            raise ValueError("ClosedLoopMetrics.compute() called before any update")
        _, keep = np.unique(ids, return_index=True)
        keep = np.sort(keep)
        columns = {name: self._cat(getattr(self, name)).cpu().numpy()[keep] for name in SCORE_COLUMNS}
        return {k: torch.tensor(v, dtype=torch.float64) for k, v in aggregate_columns(columns).items()}
