"""The one place that pads and masks: ``list[PlutoFeatures] -> PlutoBatch`` (torch, leading batch axis B).

Every variable axis is zero-padded (False for bool) to the batch maximum. Key-padding masks say which rows
are real: ``agent_mask (B, N)``, ``map_mask (B, M)``, ``static_mask (B, S)``, ``reference_mask (B, R)``
(True = real). ``None`` items (samples the featurizer rejected, see
:class:`~planners.features.pluto.SkipInvalid`) are dropped and counted in ``num_skipped``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np
import torch

from planners.features.types import ARRAY_FIELDS, FIELD_GROUP, GROUPS, ContrastiveFeatures, PlutoFeatures

#: One field per padded group, whose leading axis gives the item's row count.
_GROUP_FIELD = {g: next(n for n in ARRAY_FIELDS if FIELD_GROUP[n] == g) for g in GROUPS}


@dataclass(frozen=True, eq=False)
class PlutoBatch:
    """A padded batch of :class:`~planners.features.types.PlutoFeatures`; tensors with a leading axis B.

    Each array field has the shape, dtype and meaning of the feature field of the same name with a leading
    ``B`` (float32, int64 or bool). Padded rows are zero; ``*_mask`` says which rows are real.
    ``num_skipped`` counts the items of this batch dropped as invalid (no reference line).
    ``cost_map (B, C, C)`` float32 (m) and ``cost_map_resolution (B,)`` (m per pixel) are the drivable-area SDFs
    of :mod:`planners.features.cost_map`, or None when the features have none.
    """

    ego_state: torch.Tensor
    agent_history: torch.Tensor
    agent_position: torch.Tensor
    agent_heading: torch.Tensor
    agent_velocity: torch.Tensor
    agent_shape: torch.Tensor
    agent_type: torch.Tensor
    agent_valid: torch.Tensor
    agent_target: torch.Tensor
    agent_target_valid: torch.Tensor
    ego_target: torch.Tensor
    ego_target_valid: torch.Tensor
    map_point_position: torch.Tensor
    map_point_vector: torch.Tensor
    map_point_orientation: torch.Tensor
    map_polygon_center: torch.Tensor
    map_polygon_position: torch.Tensor
    map_polygon_orientation: torch.Tensor
    map_polygon_type: torch.Tensor
    map_polygon_on_route: torch.Tensor
    map_polygon_tl_status: torch.Tensor
    map_polygon_speed_limit: torch.Tensor
    map_polygon_has_speed_limit: torch.Tensor
    map_valid: torch.Tensor
    static_position: torch.Tensor
    static_heading: torch.Tensor
    static_shape: torch.Tensor
    static_type: torch.Tensor
    static_valid: torch.Tensor
    reference_position: torch.Tensor
    reference_vector: torch.Tensor
    reference_orientation: torch.Tensor
    reference_valid: torch.Tensor
    reference_future_projection: torch.Tensor
    agent_mask: torch.Tensor
    map_mask: torch.Tensor
    static_mask: torch.Tensor
    reference_mask: torch.Tensor
    augmented: torch.Tensor
    scene_id: list[str]
    num_skipped: int = 0
    cost_map: torch.Tensor | None = None
    cost_map_resolution: torch.Tensor | None = None

    @property
    def batch_size(self) -> int:
        return int(self.ego_state.shape[0])

    def tensors(self) -> dict[str, torch.Tensor]:
        """Every tensor field by name."""
        return {f.name: getattr(self, f.name) for f in fields(self) if isinstance(getattr(self, f.name), torch.Tensor)}

    def to(self, device: torch.device | str, non_blocking: bool = False) -> PlutoBatch:
        """A new batch on ``device``."""
        moved = {k: v.to(device, non_blocking=non_blocking) for k, v in self.tensors().items()}
        return PlutoBatch(**moved, scene_id=list(self.scene_id), num_skipped=self.num_skipped)

    def pin_memory(self) -> PlutoBatch:
        """A copy in pinned memory (called by ``DataLoader(pin_memory=True)``)."""
        pinned = {k: v.pin_memory() for k, v in self.tensors().items()}
        return PlutoBatch(**pinned, scene_id=list(self.scene_id), num_skipped=self.num_skipped)

    def __reduce__(self):
        """Pickled as one byte buffer holding every tensor field (on CPU): a DataLoader worker then sends one
        shared-memory tensor per batch, not one per field (each costs the receiving process a file-descriptor round
        trip); the fields arrive as views of that buffer. Batches on another device pickle field by field."""
        tensors = self.tensors()
        rest = (list(self.scene_id), self.num_skipped)
        if any(t.device.type != "cpu" for t in tensors.values()):
            return (_batch_from_fields, (tensors, *rest))
        return (_batch_from_buffer, (*_pack(tensors), *rest))

    def slice(self, start: int, stop: int) -> PlutoBatch:
        """Items ``start:stop`` along B (padded sizes unchanged)."""
        parts = {k: v[start:stop] for k, v in self.tensors().items()}
        return PlutoBatch(**parts, scene_id=self.scene_id[start:stop], num_skipped=0)

    @staticmethod
    def concat(batches: Sequence[PlutoBatch]) -> PlutoBatch:
        """Concatenate along B batches that share their padded sizes (e.g. a :class:`ContrastiveBatch`)."""
        names = batches[0].tensors().keys()
        parts = {k: torch.cat([getattr(b, k) for b in batches], 0) for k in names}
        return PlutoBatch(
            **parts,
            scene_id=[s for b in batches for s in b.scene_id],
            num_skipped=sum(b.num_skipped for b in batches),
        )


#: Byte alignment of each field in a packed batch (:meth:`PlutoBatch.__reduce__`): a multiple of every dtype's size.
_PACK_ALIGN = 64


def _pack(tensors: dict[str, torch.Tensor]) -> tuple[torch.Tensor, list[tuple[str, torch.dtype, tuple, int]]]:
    """Every tensor copied into one ``uint8`` buffer at aligned offsets, and the ``(name, dtype, shape, offset)``
    that :func:`_batch_from_buffer` reads them back by."""
    layout, offset = [], 0
    for name, t in tensors.items():
        layout.append((name, t.dtype, tuple(t.shape), offset))
        offset += -(-t.numel() * t.element_size() // _PACK_ALIGN) * _PACK_ALIGN
    buffer = torch.empty(offset, dtype=torch.uint8)
    for (_, dtype, shape, start), t in zip(layout, tensors.values(), strict=True):
        _field_view(buffer, dtype, shape, start).copy_(t)
    return buffer, layout


def _field_view(buffer: torch.Tensor, dtype: torch.dtype, shape: tuple, start: int) -> torch.Tensor:
    count = math.prod(shape)
    return buffer[start : start + count * dtype.itemsize].view(dtype).view(shape)


def _batch_from_buffer(buffer: torch.Tensor, layout: list, scene_id: list[str], num_skipped: int) -> PlutoBatch:
    fields_ = {name: _field_view(buffer, dtype, shape, start) for name, dtype, shape, start in layout}
    return PlutoBatch(**fields_, scene_id=scene_id, num_skipped=num_skipped)


def _batch_from_fields(tensors: dict[str, torch.Tensor], scene_id: list[str], num_skipped: int) -> PlutoBatch:
    return PlutoBatch(**tensors, scene_id=scene_id, num_skipped=num_skipped)


def _pad_stack(arrays: Sequence[np.ndarray]) -> np.ndarray:
    """Stack arrays of equal rank into ``(B, *max_shape)``, zero/False padded at the end of every axis."""
    shape = np.max([a.shape for a in arrays], axis=0)
    out = np.zeros((len(arrays), *shape.tolist()), dtype=arrays[0].dtype)
    for i, a in enumerate(arrays):  # one copy per item: the batch is small, the arrays are not
        out[(i, *(slice(0, n) for n in a.shape))] = a
    return out


def collate(items: Sequence[PlutoFeatures | None]) -> PlutoBatch:
    """Pad and stack feature items into a :class:`PlutoBatch`; ``None`` items are dropped and counted.

    Raises:
        ValueError: if every item is ``None`` (an empty batch has no shapes to pad to).
    """
    real = [it for it in items if it is not None]
    if not real:
        raise ValueError(f"collate: all {len(items)} items are invalid (None); nothing to batch")
    out: dict[str, torch.Tensor] = {}
    for name in ARRAY_FIELDS:
        out[name] = torch.from_numpy(_pad_stack([getattr(it, name) for it in real]))
    for group, name in _GROUP_FIELD.items():
        counts = torch.as_tensor([getattr(it, name).shape[0] for it in real])
        out[f"{group}_mask"] = torch.arange(out[name].shape[1])[None, :] < counts[:, None]
    out["augmented"] = torch.as_tensor([bool(it.augmented) for it in real])
    with_map = [it.cost_map is not None for it in real]
    if any(with_map):
        if not all(with_map):
            raise ValueError(f"collate: {sum(with_map)} of {len(real)} items have a cost map; all or none must")
        out["cost_map"] = torch.from_numpy(np.stack([it.cost_map for it in real]))
        out["cost_map_resolution"] = torch.as_tensor([it.cost_map_resolution for it in real], dtype=torch.float32)
    return PlutoBatch(**out, scene_id=[it.scene_id for it in real], num_skipped=len(items) - len(real))


@dataclass(frozen=True, eq=False)
class ContrastiveBatch:
    """Anchors, positives and negatives padded to the same sizes, so they concatenate along B.

    ``negative_valid (B,)`` bool: False where the negative is a copy of the anchor (no generator applied).
    ``joint``: the ``3B`` batch ``[anchors | positives | negatives]`` whose views the three parts are, when the
    batch was built that way (:func:`collate_contrastive`): :meth:`concatenated` returns it without a copy, and a
    batch sent from a DataLoader worker pickles it alone (one shared tensor per field, not three views).
    """

    anchor: PlutoBatch
    positive: PlutoBatch
    negative: PlutoBatch
    negative_valid: torch.Tensor
    joint: PlutoBatch | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if self.joint is None:
            return
        b, whole = self.anchor.batch_size, self.joint.ego_state
        parts = (self.anchor.ego_state, self.positive.ego_state, self.negative.ego_state)
        if whole.shape[0] != 3 * b or any(p.data_ptr() != whole[i * b :].data_ptr() for i, p in enumerate(parts)):
            raise ValueError("a ContrastiveBatch's joint batch must hold its three parts (build it with from_joint)")

    @staticmethod
    def from_joint(joint: PlutoBatch, negative_valid: torch.Tensor) -> ContrastiveBatch:
        """The batch whose parts are the thirds of ``joint`` (``3B``; its ``num_skipped`` counts the anchors')."""
        b = joint.batch_size // 3
        if joint.batch_size != 3 * b or len(negative_valid) != b:
            raise ValueError(
                f"a joint batch holds 3 x B items and B negative flags, got {joint.batch_size}, {len(negative_valid)}"
            )
        anchor = joint.slice(0, b)
        return ContrastiveBatch(
            anchor=PlutoBatch(**anchor.tensors(), scene_id=anchor.scene_id, num_skipped=joint.num_skipped),
            positive=joint.slice(b, 2 * b),
            negative=joint.slice(2 * b, 3 * b),
            negative_valid=negative_valid,
            joint=joint,
        )

    def __reduce__(self):
        if self.joint is None:
            return (ContrastiveBatch, (self.anchor, self.positive, self.negative, self.negative_valid))
        return (ContrastiveBatch.from_joint, (self.joint, self.negative_valid))

    @property
    def batch_size(self) -> int:
        return self.anchor.batch_size

    @property
    def num_skipped(self) -> int:
        return self.anchor.num_skipped

    def to(self, device: torch.device | str, non_blocking: bool = False) -> ContrastiveBatch:
        valid = self.negative_valid.to(device, non_blocking=non_blocking)
        if self.joint is not None:
            return ContrastiveBatch.from_joint(self.joint.to(device, non_blocking), valid)
        return ContrastiveBatch(
            anchor=self.anchor.to(device, non_blocking),
            positive=self.positive.to(device, non_blocking),
            negative=self.negative.to(device, non_blocking),
            negative_valid=valid,
        )

    def pin_memory(self) -> ContrastiveBatch:
        if self.joint is not None:
            return ContrastiveBatch.from_joint(self.joint.pin_memory(), self.negative_valid.pin_memory())
        return ContrastiveBatch(
            self.anchor.pin_memory(),
            self.positive.pin_memory(),
            self.negative.pin_memory(),
            self.negative_valid.pin_memory(),
        )

    def concatenated(self) -> PlutoBatch:
        """``[anchors | positives | negatives]`` as one ``3B`` batch (PLUTO's CIL order)."""
        if self.joint is not None:
            return self.joint
        return PlutoBatch.concat([self.anchor, self.positive, self.negative])


def collate_contrastive(items: Sequence[ContrastiveFeatures | None]) -> ContrastiveBatch:
    """Collate contrastive items; the three parts share padded sizes. ``None`` items are dropped and counted."""
    real = [it for it in items if it is not None]
    if not real:
        raise ValueError(f"collate_contrastive: all {len(items)} items are invalid (None); nothing to batch")
    joint = collate([it.anchor for it in real] + [it.positive for it in real] + [it.negative for it in real])
    joint = PlutoBatch(**joint.tensors(), scene_id=joint.scene_id, num_skipped=len(items) - len(real))
    return ContrastiveBatch.from_joint(joint, torch.as_tensor([bool(it.negative_valid) for it in real]))
