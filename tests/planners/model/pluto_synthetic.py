"""Synthetic ``PlutoBatch``-shaped tensors for the model tests (features contract field names and shapes)."""

from __future__ import annotations

import dataclasses

import torch

from planners.collate import PlutoBatch

#: Trainer keyword arguments for tests: CPU, one device, no logger, checkpoints, bar or summary.
QUIET = dict(
    logger=False,
    enable_checkpointing=False,
    enable_progress_bar=False,
    enable_model_summary=False,
    accelerator="cpu",
    devices=1,
)


def make_batch(
    b: int = 2,
    n: int = 5,
    m: int = 6,
    s: int = 2,
    r: int = 2,
    q: int = 30,
    p: int = 20,
    h: int = 21,
    f: int = 80,
    seed: int = 0,
) -> PlutoBatch:
    """A random but plausible batch: straight-ish ego future along +x, lines along +x at lateral offsets."""
    g = torch.Generator().manual_seed(seed)

    def rn(*shape: int, scale: float = 1.0) -> torch.Tensor:
        return torch.randn(*shape, generator=g) * scale

    t = torch.arange(1, f + 1, dtype=torch.float32) * 0.1
    speed = 5.0 + torch.rand(b, 1, generator=g) * 5
    ego_x = speed * t
    ego_y = rn(b, 1, scale=0.3) * t
    ego_target = torch.stack(
        [ego_x, ego_y, torch.ones(b, f), torch.zeros(b, f), speed.expand(b, f), torch.zeros(b, f)], dim=-1
    )
    line_offsets = torch.arange(r, dtype=torch.float32) * 3.5 - 1.75 * (r - 1)
    ref_x = torch.arange(q, dtype=torch.float32).expand(b, r, q)
    reference_position = torch.stack([ref_x, line_offsets[None, :, None].expand(b, r, q)], dim=-1)
    reference_vector = torch.zeros(b, r, q, 2)
    reference_vector[..., 0] = 1.0
    proj_steps = torch.arange(10, f + 1, 10) - 1
    ego_at = ego_target[:, proj_steps, :2]  # (B, 8, 2)
    projection = torch.stack(
        [ego_at[:, None, :, 0].expand(b, r, -1), (ego_at[:, None, :, 1] - line_offsets[None, :, None]).abs()], -1
    )
    map_points = rn(b, m, 3, p, 2, scale=20.0)
    map_vec = rn(b, m, 3, p, 2)
    return PlutoBatch(
        ego_state=torch.cat([torch.zeros(b, 3), speed, rn(b, 3, scale=0.1)], dim=-1),
        agent_history=torch.cat([rn(b, n, h - 1, 8, scale=0.3), torch.ones(b, n, h - 1, 1)], dim=-1),
        agent_position=rn(b, n, 2, scale=20.0),
        agent_heading=rn(b, n),
        agent_velocity=rn(b, n, 2, scale=3.0),
        agent_shape=torch.tensor([2.0, 4.5]).expand(b, n, 2).clone(),
        agent_type=torch.randint(1, 4, (b, n), generator=g),
        agent_valid=torch.ones(b, n, dtype=torch.bool),
        agent_mask=torch.ones(b, n, dtype=torch.bool),
        agent_target=rn(b, n, f, 6),
        agent_target_valid=torch.ones(b, n, f, dtype=torch.bool),
        ego_target=ego_target,
        ego_target_valid=torch.ones(b, f, dtype=torch.bool),
        map_point_position=map_points,
        map_point_vector=map_vec,
        map_point_orientation=torch.atan2(map_vec[..., 1], map_vec[..., 0]),
        map_polygon_center=torch.cat([map_points[:, :, 0, p // 2], rn(b, m, 1)], dim=-1),
        map_polygon_position=map_points[:, :, 0, 0],
        map_polygon_orientation=rn(b, m),
        map_polygon_type=torch.randint(0, 3, (b, m), generator=g),
        map_polygon_on_route=torch.rand(b, m, generator=g) > 0.5,
        map_polygon_tl_status=torch.randint(0, 4, (b, m), generator=g),
        map_polygon_speed_limit=torch.full((b, m), 13.4),
        map_polygon_has_speed_limit=torch.rand(b, m, generator=g) > 0.5,
        map_valid=torch.ones(b, m, p, dtype=torch.bool),
        map_mask=torch.ones(b, m, dtype=torch.bool),
        static_position=rn(b, s, 2, scale=10.0),
        static_heading=rn(b, s),
        static_shape=torch.tensor([0.5, 0.5]).expand(b, s, 2).clone(),
        static_type=torch.randint(0, 4, (b, s), generator=g),
        static_valid=torch.ones(b, s, dtype=torch.bool),
        static_mask=torch.ones(b, s, dtype=torch.bool),
        reference_position=reference_position,
        reference_vector=reference_vector,
        reference_orientation=torch.zeros(b, r, q),
        reference_valid=torch.ones(b, r, q, dtype=torch.bool),
        reference_mask=torch.ones(b, r, dtype=torch.bool),
        reference_future_projection=projection,
        scene_id=[f"synthetic-{seed}-{i}" for i in range(b)],
        augmented=torch.zeros(b, dtype=torch.bool),
    )


#: Axis padded by collate for each variable-size field (axis 1 after the batch axis), and the mask it owns.
PAD_GROUPS: dict[str, tuple[str, ...]] = {
    "agent_mask": (
        "agent_history",
        "agent_position",
        "agent_heading",
        "agent_velocity",
        "agent_shape",
        "agent_type",
        "agent_valid",
        "agent_target",
        "agent_target_valid",
    ),
    "map_mask": (
        "map_point_position",
        "map_point_vector",
        "map_point_orientation",
        "map_polygon_center",
        "map_polygon_position",
        "map_polygon_orientation",
        "map_polygon_type",
        "map_polygon_on_route",
        "map_polygon_tl_status",
        "map_polygon_speed_limit",
        "map_polygon_has_speed_limit",
        "map_valid",
    ),
    "static_mask": ("static_position", "static_heading", "static_shape", "static_type", "static_valid"),
    "reference_mask": (
        "reference_position",
        "reference_vector",
        "reference_orientation",
        "reference_valid",
        "reference_future_projection",
    ),
}


def pad(batch: PlutoBatch, group: str, extra: int, fill: float = 7.0) -> PlutoBatch:
    """Append ``extra`` padded entries (garbage values, mask False, valid flags False) along axis 1 of a group."""
    changes = {}
    for name in (group, *PAD_GROUPS[group]):
        x = getattr(batch, name)
        shape = (x.shape[0], extra, *x.shape[2:])
        if x.dtype == torch.bool:
            filler = torch.zeros(shape, dtype=torch.bool)
        elif x.dtype.is_floating_point:
            filler = torch.full(shape, fill)
        else:
            filler = torch.ones(shape, dtype=x.dtype)
        changes[name] = torch.cat([x, filler], dim=1)
    return dataclasses.replace(batch, **changes)
