"""PLUTO's training losses as pure functions of tensors (spec section 3).

Frames: everything is in the ego frame of the sample. Trajectories are ``[x, y, cos, sin, vx, vy]`` in m and m/s.
"""

from __future__ import annotations

import torch
import torch.nn.functional as F

#: Score given to padded reference lines before the cross-entropy.
PADDED_SCORE = -1e6


def projection_endpoint(ego_target_valid: torch.Tensor, steps_per_second: int, num_endpoints: int) -> torch.Tensor:
    """``(B,)`` int64 slot of ``reference_future_projection`` used for the label; -1 when no slot is usable.

    The featurizer fills slot ``k`` (second ``k + 1``) from future step ``(k + 1) * steps_per_second - 1`` when that
    step lies inside the window and is valid, and writes 0 otherwise. The endpoint is the last filled slot among
    the ``n_seconds = min(num_endpoints, F // steps_per_second)`` whole seconds of the window; for a valid prefix
    of ``n_valid`` steps this is ``clamp(n_valid // steps_per_second - 1, 0, n_seconds - 1)``.
    """
    future = ego_target_valid.shape[1]
    n_seconds = min(num_endpoints, future // steps_per_second)
    if n_seconds < 1:
        raise ValueError(f"a future of {future} steps at {steps_per_second} steps/s holds no whole second")
    steps = torch.arange(1, n_seconds + 1, device=ego_target_valid.device) * steps_per_second - 1
    filled = ego_target_valid[:, steps]  # (B, n_seconds)
    slots = torch.arange(n_seconds, device=ego_target_valid.device)
    return torch.where(filled, slots, -1).max(dim=-1).values


def assign_labels(
    future_projection: torch.Tensor,
    reference_mask: torch.Tensor,
    ego_target_valid: torch.Tensor,
    num_modes: int,
    mode_bin_width: float,
    steps_per_second: int = 10,
) -> tuple[torch.Tensor, torch.Tensor, torch.Tensor]:
    """Winner-takes-all target (line, mode) of each sample.

    Args:
        future_projection: ``(B, R, E, 2)`` (arc length m, lateral distance m) of the ego GT future at the E
            endpoints (1..8 s) on each reference line.
        reference_mask: ``(B, R)`` bool, True = real line.
        ego_target_valid: ``(B, F)`` bool; the endpoint is :func:`projection_endpoint` (whole seconds: the 8 s
            point for a fully valid 8 s future, the 3 s point for a fully valid 3 s future).
        num_modes: K longitudinal modes; mode ``m`` covers arc lengths ``[m w, (m + 1) w)``, ``w = mode_bin_width``.
        steps_per_second: ``round(1 / dt)`` of the data.

    Returns:
        ``line (B,)`` int64 = argmin over real lines of ``|lateral|`` at the endpoint; ``mode (B,)`` int64 =
        ``clamp(floor(s / w), 0, K - 1)``; ``valid (B,)`` bool = the sample has a real line and a filled endpoint
        (a future with less than one whole valid second gives no label).
    """
    b, _, num_endpoints, _ = future_projection.shape
    endpoint = projection_endpoint(ego_target_valid, steps_per_second, num_endpoints)
    index = torch.arange(b, device=future_projection.device)
    at = future_projection[index, :, endpoint.clamp(min=0)]  # (B, R, 2)
    lateral = at[..., 1].abs().masked_fill(~reference_mask, float("inf"))
    line = lateral.argmin(dim=-1)
    arc = at[index, line, 0]
    mode = torch.floor(arc / mode_bin_width).long().clamp(0, num_modes - 1)
    valid = reference_mask.any(-1) & (endpoint >= 0)
    return line, mode, valid


def _masked_smooth_l1(pred: torch.Tensor, target: torch.Tensor, valid: torch.Tensor) -> torch.Tensor:
    """SmoothL1 (beta 1) summed over the last axis and averaged over ``valid`` entries (0 if none)."""
    err = F.smooth_l1_loss(pred, target, reduction="none", beta=1.0).sum(-1)
    count = valid.sum()
    return (err * valid).sum() / count.clamp(min=1)


def planning_losses(
    trajectory: torch.Tensor,
    score: torch.Tensor,
    ego_target: torch.Tensor,
    ego_target_valid: torch.Tensor,
    line: torch.Tensor,
    mode: torch.Tensor,
    valid: torch.Tensor,
) -> tuple[torch.Tensor, torch.Tensor]:
    """``(L_reg, L_cls)``.

    L_reg: SmoothL1 between ``trajectory[b, line, mode] (F, 6)`` and ``ego_target (B, F, 6)``, summed over the 6
    dims, averaged over valid future steps of the valid samples. L_cls: cross-entropy over the flattened
    ``score (B, R, K)`` (padded lines already -1e6) against ``line * K + mode``, averaged over valid samples.
    """
    b, _, k = score.shape
    index = torch.arange(b, device=trajectory.device)
    best = trajectory[index, line, mode]  # (B, F, 6)
    reg = _masked_smooth_l1(best, ego_target, ego_target_valid & valid[:, None])
    ce = F.cross_entropy(score.reshape(b, -1), line * k + mode, reduction="none")
    cls = (ce * valid).sum() / valid.sum().clamp(min=1)
    return reg, cls


def prediction_loss(
    prediction: torch.Tensor, agent_target: torch.Tensor, agent_target_valid: torch.Tensor, agent_mask: torch.Tensor
) -> torch.Tensor:
    """SmoothL1 over the 6 dims of ``prediction (B, N, F, 6)`` vs ``agent_target``, averaged over valid
    (agent, step) pairs of real agents (``agent_mask (B, N)``)."""
    return _masked_smooth_l1(prediction, agent_target, agent_target_valid & agent_mask[..., None])


#: Negatives of the contrastive loss: ``pluto`` = each anchor's own negative only (PLUTO's triplet InfoNCE);
#: ``in_batch`` = every positive and valid negative of the batch, the anchor's own positive the target (SimCLR-like).
CONTRASTIVE_NEGATIVES = ("pluto", "in_batch")


def contrastive_loss(
    anchor: torch.Tensor,
    positive: torch.Tensor,
    negative: torch.Tensor,
    negative_valid: torch.Tensor,
    temperature: float = 0.1,
    negatives: str = "pluto",
) -> torch.Tensor:
    """InfoNCE on ``(B, D)`` embeddings (L2-normalized here), ``negative_valid (B,)`` bool.

    ``negatives="pluto"``: logits = ``[a . p, a . n] / temperature``, cross-entropy with label 0, averaged over the
    samples with a valid negative; 0 if there is none (PLUTO's ``_compute_contrastive_loss``).

    ``negatives="in_batch"``: anchor ``i`` scores every positive of the batch and every valid negative; the target
    is its own positive (its own negative is among the candidates). Averaged over all ``B`` anchors. With one
    candidate per anchor a constant embedding reaches the loss floor ``ln 2`` and its gradient vanishes (the
    collapse measured in docs/planner.md); with ``2B`` candidates a constant embedding costs ``ln(B + V)``, so the
    embedding must separate scenes.
    """
    if negatives not in CONTRASTIVE_NEGATIVES:
        raise ValueError(f"contrastive negatives must be one of {CONTRASTIVE_NEGATIVES}, got {negatives!r}")
    a, p, n = (F.normalize(x, dim=-1) for x in (anchor, positive, negative))
    if negatives == "in_batch":
        candidates = torch.cat([p, n[negative_valid]], dim=0)  # (B + V, D)
        logits = a @ candidates.T / temperature
        return F.cross_entropy(logits, torch.arange(len(a), device=a.device))
    logits = torch.stack([(a * p).sum(-1), (a * n).sum(-1)], dim=-1) / temperature
    ce = F.cross_entropy(logits, torch.zeros(len(a), dtype=torch.long, device=a.device), reduction="none")
    count = negative_valid.sum()
    return (ce * negative_valid).sum() / count.clamp(min=1)


#: Ego footprint of the collision loss: nuPlan's Chrysler Pacifica (spec §7.2), m.
EGO_WIDTH = 2.297
EGO_LENGTH = 5.176
#: Subtracted from the circle radius (PLUTO's ESDF loss), m.
CIRCLE_MARGIN = 0.2
#: Circle centres beyond this fraction of the cost map's half size are ignored (PLUTO).
COST_MAP_EXTENT = 0.95


def footprint_circles(
    width: float = EGO_WIDTH, length: float = EGO_LENGTH, margin: float = CIRCLE_MARGIN
) -> tuple[tuple[float, float, float], float]:
    """Three circles covering the ego box: centre offsets (m) along the heading from the BOX CENTRE (our frame
    origin) and their radius (m).

    The length is cut into 3 intervals ``L / 3``; the circles sit at the interval centres, ``(-L/3, 0, L/3)`` from the
    box centre (PLUTO: ``-rear + L/3 (i + 1/2)`` from the rear axle, the same points), and
    ``radius = sqrt(w^2 + (L/3)^2) / 2 - margin`` (1.236 m for the Pacifica).
    """
    interval = length / 3.0
    radius = (width**2 + interval**2) ** 0.5 / 2.0 - margin
    return (-interval, 0.0, interval), radius


def collision_loss(
    trajectory: torch.Tensor,
    cost_map: torch.Tensor,
    resolution: torch.Tensor,
    sample_valid: torch.Tensor,
    heading_gradient: bool = False,
) -> torch.Tensor:
    """PLUTO's drivable-area (ESDF) auxiliary loss on the WTA trajectory (spec §3 ``L_collision``).

    Args:
        trajectory: ``(B, F, 6)`` [x, y, cos, sin, vx, vy], ego frame (origin = ego box centre), m.
        cost_map: ``(B, C, C)`` signed distance (m, positive on the drivable area), pixel ``[i, j]`` centred at
            ``((j - (C-1)/2) res, (i - (C-1)/2) res)`` (:mod:`planners.features.cost_map`).
        resolution: ``(B,)`` m per pixel.
        sample_valid: ``(B,)`` bool; samples whose ego box centre is off the drivable area are skipped as well.
        heading_gradient: let the loss reach the heading outputs through ``atan2(sin, cos)`` (False: the circles
            follow the predicted heading, but only the positions receive the gradient). ``atan2``'s gradient grows
            as ``1 / |(cos, sin)|``: at initialisation, where the heading outputs are near 0, it spikes on a few
            output units, and Adam's second-moment estimate (memory ~1,000 steps) then all but freezes those units
            for a short training: measured at 1K scenes (348 steps), every plan's heading flipped at the same one
            or two steps (cos -0.7 against a target of +1) and the closed loop left the road. PLUTO back-propagates
            through the heading (``True``).

    Returns:
        ``sum(relu(radius - sdf)) / (#positive costs + 1e-6)`` over the 3 footprint circles of every step, the SDF
        sampled bilinearly (``grid_sample``, ``align_corners=True``); circle centres beyond 95% of the map's half
        size are ignored. 0 when no cost is positive.
    """
    b, f, _ = trajectory.shape
    offsets, radius = footprint_circles()
    offset = torch.as_tensor(offsets, dtype=trajectory.dtype, device=trajectory.device)  # (3,)
    heading = trajectory[..., 2:4] if heading_gradient else trajectory[..., 2:4].detach()
    yaw = torch.atan2(heading[..., 1], heading[..., 0])
    direction = torch.stack([yaw.cos(), yaw.sin()], dim=-1)  # (B, F, 2)
    centres = trajectory[..., None, :2] + offset[:, None] * direction[..., None, :]  # (B, F, 3, 2)
    half = (cost_map.shape[-1] - 1) / 2.0 * resolution.to(trajectory.dtype)  # (B,) m, first/last pixel centre
    grid = centres / half[:, None, None, None]
    image = cost_map.to(trajectory.dtype).unsqueeze(1)  # (B, 1, C, C)
    sdf = F.grid_sample(image, grid, mode="bilinear", align_corners=True).squeeze(1)  # (B, F, 3)
    origin = F.grid_sample(image, grid.new_zeros(b, 1, 1, 2), align_corners=True).reshape(b)
    keep = (grid.abs() <= COST_MAP_EXTENT).all(-1) & (sample_valid & (origin > 0))[:, None, None]
    cost = torch.relu(radius - sdf) * keep
    return cost.sum() / ((cost > 0).sum() + 1e-6)


def heading_from_trajectory(trajectory: torch.Tensor) -> torch.Tensor:
    """``(..., F, 6)`` [x, y, cos, sin, vx, vy] -> ``(..., F, 3)`` [x, y, yaw], yaw = atan2(sin, cos)."""
    return torch.cat([trajectory[..., :2], torch.atan2(trajectory[..., 3], trajectory[..., 2]).unsqueeze(-1)], -1)
