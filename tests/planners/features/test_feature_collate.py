"""collate / collate_contrastive: padding keeps values, masks mark the real rows, None items are counted."""

from __future__ import annotations

import dataclasses
import pickle

import numpy as np
import pytest
import torch
from feature_scenes import constant_velocity, highway_sample, sample_from, t_junction_map
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.collate import ContrastiveBatch, PlutoBatch, collate, collate_contrastive
from planners.features import ContrastiveFeatures, PlutoFeatureConfig, PlutoFeaturizer, SkipInvalid
from planners.features.types import ARRAY_FIELDS, FIELD_GROUP
from surround_aug.datatypes.builders import map_from_centerlines

FEATURIZER = PlutoFeaturizer()


@pytest.fixture(scope="module")
def items():
    a = FEATURIZER(highway_sample())  # 3 agents, 2 polygons, 2 reference lines (the ego's lane and its neighbour)
    # 0 agents, 5 polygons, 1 reference line (the route goes straight: the left turn is off the route)
    b = FEATURIZER(sample_from([constant_velocity(-5.0, 0.0, 5.0)], t_junction_map(), route=(0, 1, 3)))
    return a, b


@pytest.fixture(scope="module")
def rich():
    """4 agents, 5 polygons, 2 reference lines (both branches: the former "successors" rule)."""
    agents = [constant_velocity(-5.0, 0.0, 5.0)] + [constant_velocity(5.0 * k, 3.0, 5.0) for k in range(4)]
    featurizer = PlutoFeaturizer(PlutoFeatureConfig(ref_line_mode="successors"))
    return featurizer(sample_from(agents, t_junction_map(), route=(0, 1, 3)))


def test_padding_keeps_values_and_masks_are_right(items):
    a, b = items
    batch = collate([a, b])
    assert batch.batch_size == 2 and batch.scene_id == ["test", "test"] and batch.num_skipped == 0
    np.testing.assert_array_equal(batch.agent_mask.numpy(), [[True, True, True], [False, False, False]])
    np.testing.assert_array_equal(batch.map_mask.numpy(), [[True, True, False, False, False], [True] * 5])
    np.testing.assert_array_equal(batch.reference_mask.numpy(), [[True, True], [True, False]])
    assert batch.static_mask.shape == (2, 0)
    for name in ARRAY_FIELDS:
        t = getattr(batch, name)
        for i, item in enumerate((a, b)):
            arr = getattr(item, name)
            region = (i, *(slice(0, n) for n in arr.shape))
            np.testing.assert_array_equal(t[region].numpy(), arr, err_msg=name)
            padded = t[i].numpy().copy()
            padded[tuple(slice(0, n) for n in arr.shape)] = 0
            assert not padded.any(), f"{name}: padding must be zero"
        assert t.dtype == {np.float32: torch.float32, np.int64: torch.int64, np.bool_: torch.bool}[arr.dtype.type]


def test_mask_matches_group_sizes_and_to_returns_a_new_batch(items):
    a, b = items
    batch = collate([b, a, b])
    for group, count in (("agent", "num_agents"), ("map", "num_polygons"), ("reference", "num_reference_lines")):
        mask = getattr(batch, f"{group}_mask")
        np.testing.assert_array_equal(mask.sum(1).numpy(), [getattr(x, count) for x in (b, a, b)])
        assert mask.shape[1] == max(getattr(x, count) for x in (a, b))
    moved = batch.to("cpu")
    assert moved is not batch and isinstance(moved, PlutoBatch)
    assert torch.equal(moved.agent_history, batch.agent_history) and moved.scene_id == batch.scene_id


def test_none_items_are_counted_and_an_all_none_batch_is_an_error(items):
    a, _ = items
    batch = collate([None, a, None])
    assert batch.batch_size == 1 and batch.num_skipped == 2
    with pytest.raises(ValueError, match="all 2 items are invalid"):
        collate([None, None])


def test_contrastive_parts_share_padded_sizes_and_concatenate_in_order(items):
    a, b = items
    pair = [ContrastiveFeatures(a, a, b, True), ContrastiveFeatures(b, b, b, False), None]
    batch = collate_contrastive(pair)
    assert batch.batch_size == 2 and batch.num_skipped == 1
    np.testing.assert_array_equal(batch.negative_valid.numpy(), [True, False])
    for name in ARRAY_FIELDS:
        shapes = {getattr(part, name).shape for part in (batch.anchor, batch.positive, batch.negative)}
        assert len(shapes) == 1, name
    joint = batch.concatenated()
    assert joint.batch_size == 6
    assert torch.equal(joint.agent_mask[:2], batch.anchor.agent_mask)
    assert torch.equal(joint.reference_position[4:], batch.negative.reference_position)
    np.testing.assert_array_equal(batch.anchor.agent_mask.numpy(), [[True] * 3, [False] * 3])
    np.testing.assert_array_equal(batch.negative.agent_mask.numpy(), [[False] * 3, [False] * 3])


@pytest.mark.parametrize("with_cost_map", [False, True])
def test_a_batch_crosses_a_worker_as_one_shared_buffer(items, with_cost_map):
    """Pickled as a DataLoader worker sends it, a batch arrives equal field by field (dtype, shape, values; bool,
    int64 and empty fields included) with every tensor a view of one shared buffer; plain pickling gives the same."""
    import io
    import pickle
    from multiprocessing.reduction import ForkingPickler

    import torch.multiprocessing  # noqa: F401  (registers torch's shared-memory reducers)

    a, b = items
    if with_cost_map:
        a = dataclasses.replace(a, cost_map=np.ones((5, 5), np.float32), cost_map_resolution=0.5)
        b = dataclasses.replace(b, cost_map=np.zeros((5, 5), np.float32), cost_map_resolution=0.5)
    batch = collate([a, b, None])
    buffer = io.BytesIO()
    ForkingPickler(buffer, pickle.HIGHEST_PROTOCOL).dump(batch)
    for sent in (pickle.loads(buffer.getvalue()), pickle.loads(pickle.dumps(batch))):
        assert sent.scene_id == batch.scene_id and sent.num_skipped == 1
        assert sent.tensors().keys() == batch.tensors().keys() and (sent.cost_map is None) is not with_cost_map
        for name, value in batch.tensors().items():
            got = getattr(sent, name)
            assert got.dtype == value.dtype and got.shape == value.shape and torch.equal(got, value), name
        assert len({t.untyped_storage().data_ptr() for t in sent.tensors().values()}) == 1


def test_a_contrastive_batch_crosses_a_worker_as_its_joint_batch_and_concatenates_without_a_copy(items):
    """Pickled as a DataLoader worker sends it (shared-memory tensors), the batch arrives with the same parts, its
    three parts still views of one tensor per field, and ``concatenated`` is that tensor (no copy); a batch built
    from separate parts concatenates them."""
    import io
    import pickle
    from multiprocessing.reduction import ForkingPickler

    import torch.multiprocessing  # noqa: F401  (registers torch's shared-memory reducers)

    a, b = items
    batch = collate_contrastive([ContrastiveFeatures(a, b, b, True), ContrastiveFeatures(b, a, a, False), None])
    buffer = io.BytesIO()
    ForkingPickler(buffer, pickle.HIGHEST_PROTOCOL).dump(batch)
    sent = pickle.loads(buffer.getvalue())
    assert sent.batch_size == 2 and sent.num_skipped == 1 and sent.concatenated().num_skipped == 1
    np.testing.assert_array_equal(sent.negative_valid.numpy(), [True, False])
    for part in ("anchor", "positive", "negative"):
        for name, value in getattr(batch, part).tensors().items():
            assert torch.equal(getattr(getattr(sent, part), name), value), (part, name)
    joint = sent.concatenated()
    assert joint.map_point_position.data_ptr() == sent.anchor.map_point_position.data_ptr()
    assert sent.negative.agent_history.data_ptr() == joint.agent_history[4:].data_ptr()
    assert sent.to("cpu").concatenated().ego_state.data_ptr() == joint.ego_state.data_ptr()
    separate = ContrastiveBatch(batch.anchor, batch.positive, batch.negative, batch.negative_valid)
    for name, value in separate.concatenated().tensors().items():
        assert torch.equal(value, joint.tensors()[name]), name
    with pytest.raises(ValueError, match="3 x B items"):
        ContrastiveBatch.from_joint(batch.anchor, batch.negative_valid)
    with pytest.raises(ValueError, match="must hold its three parts"):  # a part replaced, the joint batch stale
        dataclasses.replace(batch, anchor=batch.positive)


@settings(max_examples=25, deadline=None)
@given(st.lists(st.tuples(st.integers(0, 4), st.integers(0, 3), st.integers(1, 2)), min_size=1, max_size=4))
def test_random_group_sizes_pad_and_mask(rich, sizes):
    """Items cut to random (N, M, R): padding never changes values and the masks count the real rows."""
    base = rich
    limits = {"agent": 0, "map": 1, "reference": 2}
    cut = []
    for s in sizes:
        changes = {n: getattr(base, n)[: s[limits[FIELD_GROUP[n]]]] for n in ARRAY_FIELDS if FIELD_GROUP[n] in limits}
        cut.append(dataclasses.replace(base, **changes))
    batch = collate(cut)
    for group, k in limits.items():
        np.testing.assert_array_equal(getattr(batch, f"{group}_mask").sum(1).numpy(), [s[k] for s in sizes])
    for i, item in enumerate(cut):
        n = item.num_agents
        np.testing.assert_array_equal(batch.agent_target[i, :n].numpy(), item.agent_target)
        assert not batch.agent_target[i, n:].any()


def test_dataloader_with_skipping_featurizer_and_pickled_items(items):
    one_lane = map_from_centerlines([np.asarray([[-100.0, 0.0], [300.0, 0.0]])])
    backwards = sample_from([constant_velocity(0.0, 0.0, -10.0)], one_lane)
    samples = [highway_sample(), backwards, highway_sample(ego_speed=5.0)]
    transform = SkipInvalid(FEATURIZER)

    class Data(torch.utils.data.Dataset):
        def __len__(self):
            return len(samples)

        def __getitem__(self, i):
            return transform(samples[i])

    loader = torch.utils.data.DataLoader(Data(), batch_size=3, collate_fn=collate)
    (batch,) = list(loader)
    assert batch.batch_size == 2 and batch.num_skipped == 1
    a, _ = items
    again = pickle.loads(pickle.dumps(a))
    for name in ARRAY_FIELDS:
        np.testing.assert_array_equal(getattr(again, name), getattr(a, name))


@pytest.mark.skipif(not torch.cuda.is_available(), reason="pinned memory and device moves need CUDA")
def test_pin_memory_and_cuda(items):
    batch = collate(list(items)).pin_memory()
    assert batch.agent_history.is_pinned()
    moved = batch.to("cuda")
    assert moved.agent_history.is_cuda and torch.equal(moved.agent_history.cpu(), batch.agent_history)
    import pickle

    again = pickle.loads(pickle.dumps(moved))  # a batch on the GPU pickles field by field
    assert again.agent_history.is_cuda and torch.equal(again.agent_history, moved.agent_history)
