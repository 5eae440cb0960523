"""Open-loop planning metrics: minADE / minFDE over the top-k scored candidates and miss rate.

Functional twins first (pure tensors), then torchmetrics classes that accumulate sums across batches (DDP-safe).
"""

from __future__ import annotations

from abc import abstractmethod

import torch
from torchmetrics import Metric


def top_k_displacements(
    candidates: torch.Tensor, scores: torch.Tensor, target: torch.Tensor, valid: torch.Tensor, k: int
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Per-sample minADE and minFDE (m) over the ``k`` best-scored candidates.

    Args:
        candidates: ``(B, C, F, 2)`` candidate positions, m, ego frame.
        scores: ``(B, C)`` logits (padded candidates very negative).
        target: ``(B, F, 2)`` GT positions, m, ego frame.
        valid: ``(B, F)`` bool GT validity.

    Returns:
        ``min_ade (B,)``, ``min_fde (B,)`` (FDE at the last valid step) and ``has_target (B,)`` bool.
    """
    k = min(k, candidates.shape[1])
    top = scores.topk(k, dim=1).indices  # (B, k)
    chosen = torch.take_along_dim(candidates, top[:, :, None, None], dim=1)  # (B, k, F, 2)
    dist = (chosen - target[:, None]).norm(dim=-1)  # (B, k, F)
    count = valid.sum(-1)
    ade = (dist * valid[:, None]).sum(-1) / count.clamp(min=1)[:, None]
    last = (valid.long() * torch.arange(1, valid.shape[1] + 1, device=valid.device)).argmax(-1)  # last valid step
    fde = dist[torch.arange(len(dist), device=dist.device), :, last]
    return ade.min(-1).values, fde.min(-1).values, count > 0


class _MeanOverSamples(Metric):
    is_differentiable = False
    higher_is_better = False
    full_state_update = False

    def __init__(self, k: int = 6, **kwargs) -> None:
        super().__init__(**kwargs)
        self.k = k
        self.add_state("total", default=torch.tensor(0.0, dtype=torch.float64), dist_reduce_fx="sum")
        self.add_state("count", default=torch.tensor(0, dtype=torch.long), dist_reduce_fx="sum")

    @abstractmethod
    def _values(self, ade: torch.Tensor, fde: torch.Tensor) -> torch.Tensor:
        """Per-sample values ``(B,)`` averaged by the metric."""

    def update(self, candidates: torch.Tensor, scores: torch.Tensor, target: torch.Tensor, valid: torch.Tensor) -> None:
        """Same arguments as :func:`top_k_displacements`."""
        ade, fde, has = top_k_displacements(candidates, scores, target, valid, self.k)
        self.total += self._values(ade, fde)[has].double().sum()
        self.count += has.sum()

    def compute(self) -> torch.Tensor:
        return (self.total / self.count.clamp(min=1)).float()


class MinADE(_MeanOverSamples):
    """Mean over samples of the minimum average displacement (m) over the top-k candidates."""

    def _values(self, ade: torch.Tensor, fde: torch.Tensor) -> torch.Tensor:
        return ade


class MinFDE(_MeanOverSamples):
    """Mean over samples of the minimum final displacement (m) over the top-k candidates."""

    def _values(self, ade: torch.Tensor, fde: torch.Tensor) -> torch.Tensor:
        return fde


class MissRate(_MeanOverSamples):
    """Fraction of samples whose top-k minFDE exceeds ``threshold`` (m, default 2)."""

    def __init__(self, k: int = 6, threshold: float = 2.0, **kwargs) -> None:
        super().__init__(k, **kwargs)
        self.threshold = threshold

    def _values(self, ade: torch.Tensor, fde: torch.Tensor) -> torch.Tensor:
        return (fde > self.threshold).double()
