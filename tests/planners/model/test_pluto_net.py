"""PlutoNet: shapes, padding invariance, agent-permutation invariance, presets."""

from __future__ import annotations

import dataclasses

import pytest
import torch
from pluto_synthetic import PAD_GROUPS, make_batch, pad

from planners.pluto.model import PRESETS, PlutoConfig, PlutoNet, preset_config

TINY = PlutoConfig(
    dim=32, num_heads=2, encoder_depth=1, decoder_depth=1, history_depth=1, num_modes=3, num_freq=8, future_steps=80
)


@pytest.fixture(scope="module")
def net() -> PlutoNet:
    torch.manual_seed(0)
    return PlutoNet(TINY).eval()


def test_output_shapes(net: PlutoNet) -> None:
    batch = make_batch(b=3, n=4, m=5, s=2, r=2)
    with torch.no_grad():
        out = net(batch)
    assert out.trajectory.shape == (3, 2, 3, 80, 6)
    assert out.score.shape == (3, 2, 3)
    assert out.prediction.shape == (3, 4, 80, 6)
    assert out.hidden.shape == (3, 32) and out.ego_token.shape == (3, 32)
    assert torch.isfinite(out.trajectory).all() and torch.isfinite(out.score).all()


@pytest.mark.parametrize("group", sorted(PAD_GROUPS))
def test_padding_does_not_change_outputs(net: PlutoNet, group: str) -> None:
    batch = make_batch(b=2, n=4, m=5, s=2, r=2, seed=1)
    with torch.no_grad():
        ref = net(batch)
        out = net(pad(batch, group, extra=3))
    r = batch.reference_mask.shape[1]
    n = batch.agent_mask.shape[1]
    torch.testing.assert_close(out.trajectory[:, :r], ref.trajectory, atol=2e-5, rtol=1e-4)
    torch.testing.assert_close(out.score[:, :r], ref.score, atol=2e-5, rtol=1e-4)
    torch.testing.assert_close(out.prediction[:, :n], ref.prediction, atol=2e-5, rtol=1e-4)
    torch.testing.assert_close(out.hidden, ref.hidden, atol=2e-5, rtol=1e-4)
    if group == "reference_mask":
        assert (out.score[:, r:] == -1e6).all()


def test_real_entries_do_change_outputs(net: PlutoNet) -> None:
    """Guards the padding test: the same extra rows marked real must change the plan."""
    batch = make_batch(b=2, n=4, m=5, s=2, r=2, seed=1)
    padded = pad(batch, "agent_mask", extra=2)
    real = dataclasses.replace(
        padded, agent_mask=torch.ones_like(padded.agent_mask), agent_valid=torch.ones_like(padded.agent_valid)
    )
    with torch.no_grad():
        diff = (net(real).trajectory - net(batch).trajectory).abs().max()
    assert diff > 1e-4


def test_agent_permutation_keeps_the_plan(net: PlutoNet) -> None:
    batch = make_batch(b=2, n=6, m=4, s=2, r=3, seed=2)
    perm = torch.tensor([3, 0, 5, 1, 4, 2])
    agent_fields = PAD_GROUPS["agent_mask"] + ("agent_mask",)
    permuted = dataclasses.replace(batch, **{f: getattr(batch, f)[:, perm] for f in agent_fields})
    with torch.no_grad():
        ref, out = net(batch), net(permuted)
    torch.testing.assert_close(out.trajectory, ref.trajectory, atol=2e-5, rtol=1e-4)
    torch.testing.assert_close(out.score, ref.score, atol=2e-5, rtol=1e-4)
    torch.testing.assert_close(out.prediction, ref.prediction[:, perm], atol=2e-5, rtol=1e-4)


def test_state_dropout_only_in_training() -> None:
    torch.manual_seed(0)
    net = PlutoNet(dataclasses.replace(TINY, dropout=0.0, drop_path=0.0, state_dropout=0.5))
    net.state_encoder.state_dropout = 1.0  # the mechanism at its limit (the config refuses 1.0: nothing to learn)
    batch = make_batch(b=2, seed=3)
    fast = dataclasses.replace(batch, ego_state=batch.ego_state + torch.tensor([0, 0, 0, 5.0, 1.0, 0.2, 0]))
    net.train()
    torch.manual_seed(1)
    a = net.state_encoder(batch.ego_state)
    b = net.state_encoder(fast.ego_state)
    torch.testing.assert_close(a, b)  # v, a, steering always masked: speed change is invisible
    net.eval()
    assert (net.state_encoder(batch.ego_state) - net.state_encoder(fast.ego_state)).abs().max() > 1e-4


@pytest.mark.parametrize("name", ["state_dropout", "dropout", "drop_path"])
@pytest.mark.parametrize("value", [-0.1, 1.0, float("nan")])
def test_dropouts_outside_the_unit_interval_are_refused(name: str, value: float) -> None:
    with pytest.raises(ValueError, match=f"{name} must be in \\[0, 1\\)"):
        dataclasses.replace(TINY, **{name: value})


def test_presets() -> None:
    pluto = PlutoNet(PRESETS["pluto"]).num_parameters()
    assert 3.5e6 < pluto < 4.5e6  # spec: ~4.06 M without the optional heads
    assert PlutoNet(PRESETS["cpu"]).num_parameters() < pluto / 4
    assert PRESETS["pluto"].mode_bin_width == pytest.approx(10.0)
    assert PRESETS["cpu"].mode_bin_width == pytest.approx(120.0 / PRESETS["cpu"].num_modes)
    assert preset_config("cpu", ref_length=60.0).mode_bin_width == pytest.approx(60.0 / PRESETS["cpu"].num_modes)
    with pytest.raises(ValueError, match="unknown preset"):
        preset_config("huge")
    with pytest.raises(ValueError, match="divisible"):
        PlutoConfig(dim=30, num_heads=4)


def test_a_sample_s_plan_does_not_depend_on_how_many_lines_the_others_have(net: PlutoNet) -> None:
    """The decoder runs on the real lines only (PackedLines): in a batch whose samples have 1, 3 and 2 real lines,
    each sample's candidates equal those of the sample alone with only its real lines; the padded lines score
    -1e6 and plan zeros."""
    batch = make_batch(b=3, n=4, m=5, s=2, r=3, seed=2)
    mask = torch.tensor([[True, False, False], [True, True, True], [False, True, True]])
    mixed = dataclasses.replace(batch, reference_mask=mask)
    with torch.no_grad():
        out = net(mixed)
        for i in range(3):
            lines = mask[i].nonzero().squeeze(1)
            alone = dataclasses.replace(
                batch.slice(i, i + 1),
                reference_position=batch.reference_position[i : i + 1, lines],
                reference_vector=batch.reference_vector[i : i + 1, lines],
                reference_orientation=batch.reference_orientation[i : i + 1, lines],
                reference_valid=batch.reference_valid[i : i + 1, lines],
                reference_mask=mask[i : i + 1, lines],
                reference_future_projection=batch.reference_future_projection[i : i + 1, lines],
            )
            ref = net(alone)
            torch.testing.assert_close(out.trajectory[i, lines], ref.trajectory[0], atol=2e-5, rtol=1e-4)
            torch.testing.assert_close(out.score[i, lines], ref.score[0], atol=2e-5, rtol=1e-4)
    assert (out.score[~mask] == -1e6).all() and (out.trajectory[~mask] == 0).all()
