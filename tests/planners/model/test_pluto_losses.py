"""Losses, label assignment, schedule, decay split and open-loop metrics against hand-computed values."""

from __future__ import annotations

import math

import pytest
import torch
from torch import nn

from planners.metrics.open_loop import MinADE, MinFDE, MissRate, top_k_displacements
from planners.pluto.losses import (
    assign_labels,
    contrastive_loss,
    heading_from_trajectory,
    planning_losses,
    prediction_loss,
)
from planners.pluto.module import adamw, decay_groups, warmup_cosine_factor


def test_contrastive_loss_hand_computed() -> None:
    f64 = torch.float64
    anchor = torch.tensor([[1.0, 0.0], [0.0, 2.0], [1.0, 1.0]], dtype=f64)
    positive = torch.tensor([[2.0, 0.0], [1.0, 1.0], [1.0, 0.0]], dtype=f64)
    negative = torch.tensor([[0.0, 3.0], [0.0, -1.0], [0.0, 1.0]], dtype=f64)
    valid = torch.tensor([True, True, False])
    # sample 0: cos(a,p)=1, cos(a,n)=0 -> logits [10, 0]; sample 1: cos(a,p)=1/sqrt2, cos(a,n)=-1
    l0 = -math.log(math.exp(10) / (math.exp(10) + 1))
    lp, ln = 10 / math.sqrt(2), -10.0
    l1 = -(lp - math.log(math.exp(lp) + math.exp(ln)))
    got = contrastive_loss(anchor, positive, negative, valid, temperature=0.1)
    assert got.item() == pytest.approx((l0 + l1) / 2, rel=1e-9)
    none = contrastive_loss(anchor, positive, negative, torch.zeros(3, dtype=torch.bool))
    assert none.item() == 0.0


def test_in_batch_contrastive_loss_hand_computed() -> None:
    f64 = torch.float64
    anchor = torch.tensor([[1.0, 0.0], [0.0, 2.0]], dtype=f64)
    positive = torch.tensor([[3.0, 0.0], [1.0, 1.0]], dtype=f64)
    negative = torch.tensor([[0.0, 1.0], [5.0, 0.0]], dtype=f64)
    valid = torch.tensor([True, False])
    # candidates: p0 = (1, 0), p1 = (1, 1)/sqrt2, n0 = (0, 1) (n1 is invalid); temperature 0.1
    r = 1 / math.sqrt(2)
    l0 = -(10.0 - math.log(math.exp(10.0) + math.exp(10 * r) + math.exp(0.0)))  # a0 = (1, 0)
    l1 = -(10 * r - math.log(math.exp(0.0) + math.exp(10 * r) + math.exp(10.0)))  # a1 = (0, 1)
    got = contrastive_loss(anchor, positive, negative, valid, temperature=0.1, negatives="in_batch")
    assert got.item() == pytest.approx((l0 + l1) / 2, rel=1e-9)
    with pytest.raises(ValueError, match="in_batch"):
        contrastive_loss(anchor, positive, negative, valid, negatives="other")


def test_a_constant_embedding_sits_at_ln2_with_one_negative_and_ln_candidates_in_batch() -> None:
    """The collapse: a constant embedding gives PLUTO's triplet InfoNCE exactly ln 2 and no gradient to escape by."""
    const = torch.ones(4, 3, dtype=torch.float64, requires_grad=True)
    valid = torch.ones(4, dtype=torch.bool)
    pluto = contrastive_loss(const, const, const, valid)
    assert pluto.item() == pytest.approx(math.log(2))
    (grad,) = torch.autograd.grad(pluto, const)
    assert grad.abs().max().item() < 1e-12
    in_batch = contrastive_loss(const, const, const, valid, negatives="in_batch")
    assert in_batch.item() == pytest.approx(math.log(8))


def test_label_assignment_hand_case() -> None:
    # 1 sample, 3 lines (last padded), 8 endpoints; 6 modes over 120 m -> 20 m bins
    proj = torch.zeros(1, 3, 8, 2)
    proj[0, 0, :, 1] = 3.0  # line 0: 3 m lateral
    proj[0, 1, :, 1] = -0.5  # line 1: 0.5 m lateral -> the target line
    proj[0, 2, :, 1] = 0.0  # padded line would win if not masked
    proj[0, 1, :, 0] = torch.arange(1, 9) * 9.0  # arc length 9 m per second
    mask = torch.tensor([[True, True, False]])
    full = torch.ones(1, 80, dtype=torch.bool)
    line, mode, valid = assign_labels(proj, mask, full, num_modes=6, mode_bin_width=20.0)
    assert (line.item(), mode.item(), valid.item()) == (1, 3, True)  # 8 s: s = 72 m -> bin 3
    partial = torch.zeros(1, 80, dtype=torch.bool)
    partial[0, :35] = True  # 35 valid steps -> last whole second 3 s (endpoint 2): s = 27 m -> bin 1
    line, mode, _ = assign_labels(proj, mask, partial, num_modes=6, mode_bin_width=20.0)
    assert (line.item(), mode.item()) == (1, 1)
    proj[0, 1, :, 0] = 500.0  # beyond the last bin -> clamped
    assert assign_labels(proj, mask, full, 6, 20.0)[1].item() == 5
    _, _, valid = assign_labels(proj, torch.zeros(1, 3, dtype=torch.bool), full, 6, 20.0)
    assert not valid.item()


def test_planning_losses_hand_case() -> None:
    b, r, k, f = 1, 2, 3, 4
    target = torch.zeros(b, f, 6)
    traj = torch.zeros(b, r, k, f, 6)
    traj[0, 1, 2, :, 0] = 0.5  # winner: error 0.5 in x -> smooth-l1 0.5 * 0.5^2 = 0.125 per step
    traj[0, 0, 0, :, 0] = 3.0  # other modes do not count
    valid = torch.tensor([[True, True, True, False]])
    traj[0, 1, 2, 3, :] = 100.0  # invalid step does not count
    score = torch.zeros(b, r, k)
    score[0, 1, 2] = math.log(5.0)  # p(target) = 5 / (5 + 5)
    reg, cls = planning_losses(traj, score, target, valid, torch.tensor([1]), torch.tensor([2]), torch.tensor([True]))
    assert reg.item() == pytest.approx(0.125)
    assert cls.item() == pytest.approx(math.log(2.0))


def test_prediction_loss_ignores_padding() -> None:
    pred = torch.zeros(1, 2, 3, 6)
    target = torch.zeros(1, 2, 3, 6)
    target[0, 0, :, :2] = 2.0  # |err| = 2 in two dims -> (2 - 0.5) * 2 = 3 per step
    target[0, 1] = 50.0  # padded agent
    valid = torch.ones(1, 2, 3, dtype=torch.bool)
    loss = prediction_loss(pred, target, valid, torch.tensor([[True, False]]))
    assert loss.item() == pytest.approx(3.0)


def test_heading_from_trajectory() -> None:
    traj = torch.tensor([[1.0, 2.0, 0.0, 2.0, 0.0, 0.0]])
    assert heading_from_trajectory(traj)[0].tolist() == pytest.approx([1.0, 2.0, math.pi / 2])


def test_warmup_cosine_matches_spec() -> None:
    lr, min_lr = 1e-3, 1e-6
    lrs = [lr * warmup_cosine_factor(e, lr, min_lr, 3, 25) for e in range(25)]
    assert lrs[:3] == pytest.approx([lr / 3, 2 * lr / 3, lr])
    for e in (3, 10, 24):
        expected = 1e-6 + 0.5 * (1e-3 - 1e-6) * (1 + math.cos(math.pi * (e - 3) / 22))
        assert lrs[e] == pytest.approx(expected, rel=1e-9)


def test_decay_groups_split() -> None:
    net = nn.Sequential(nn.Linear(3, 4), nn.LayerNorm(4), nn.Embedding(2, 4), nn.MultiheadAttention(4, 2))
    decay, no_decay = decay_groups(net, 1e-4)
    decay_ids = {id(p) for p in decay["params"]}
    expected = {id(net[0].weight), id(net[3].in_proj_weight), id(net[3].out_proj.weight)}
    assert decay_ids == expected and decay["weight_decay"] == 1e-4 and no_decay["weight_decay"] == 0.0
    assert len(decay["params"]) + len(no_decay["params"]) == len(list(net.parameters()))


def test_adamw_fused_on_cpu_matches_the_per_tensor_update() -> None:
    """The fused AdamW takes the same steps as torch's per-tensor loop (decay groups included); it is not fused when
    asked not to (under Lightning's mixed precision, which refuses to clip a fused optimizer's gradients)."""
    torch.manual_seed(0)
    nets = [nn.Sequential(nn.Linear(5, 7), nn.LayerNorm(7), nn.Linear(7, 3)) for _ in range(2)]
    nets[1].load_state_dict(nets[0].state_dict())
    start = nets[0][0].weight.detach().clone()
    fused = adamw(nets[0], 1e-2, 0.1)
    plain = torch.optim.AdamW(decay_groups(nets[1], 0.1), lr=1e-2)
    assert fused.defaults["fused"] and not adamw(nets[0], 1e-2, 0.1, fused=False).defaults["fused"]
    for step in range(5):
        x = torch.randn(8, 5, generator=torch.Generator().manual_seed(step))
        for net, optimizer in zip(nets, (fused, plain), strict=True):
            optimizer.zero_grad()
            net(x).square().sum().backward()
            optimizer.step()
    for a, b in zip(nets[0].parameters(), nets[1].parameters(), strict=True):
        torch.testing.assert_close(a, b, rtol=1e-5, atol=1e-6)
    assert (nets[0][0].weight - start).abs().min() > 1e-3  # every weight moved: the comparison is not vacuous


def test_open_loop_metrics_hand_case() -> None:
    target = torch.zeros(2, 4, 2)
    target[..., 0] = torch.arange(1, 5.0)
    cands = target[:, None].repeat(1, 3, 1, 1)
    cands[0, 0, :, 1] = 1.0  # offset 1 m everywhere: ADE 1, FDE 1
    cands[0, 1, :, 1] = 3.0  # ADE 3, FDE 3
    cands[0, 2] = target[0]  # perfect, but scored lowest: outside the top-2
    scores = torch.tensor([[0.5, 0.9, -5.0], [0.0, 0.0, 0.0]])
    cands[1, :, :, 1] = torch.tensor([2.5, 4.0, 5.0])[:, None]
    valid = torch.ones(2, 4, dtype=torch.bool)
    valid[1, 2:] = False  # sample 1: FDE at step 1
    ade, fde, has = top_k_displacements(cands, scores, target, valid, k=2)
    assert ade.tolist() == pytest.approx([1.0, 2.5]) and fde.tolist() == pytest.approx([1.0, 2.5])
    assert has.all()
    metrics = [MinADE(k=2), MinFDE(k=2), MissRate(k=2, threshold=2.0)]
    for m in metrics:
        m.update(cands[:1], scores[:1], target[:1], valid[:1])
        m.update(cands[1:], scores[1:], target[1:], valid[1:])
    assert [m.compute().item() for m in metrics] == pytest.approx([1.75, 1.75, 0.5])
