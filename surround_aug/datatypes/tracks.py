"""AgentTracks: per-agent, per-step state of every dynamic agent, as arrays."""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from surround_aug.datatypes.enums import AgentType
from surround_aug.errors import SceneValidationError

#: Headings beyond this magnitude (rad) cannot be radians wrapped once: most likely degrees.
MAX_ABS_HEADING = 2.0 * np.pi + 1e-6


@dataclass(frozen=True, eq=False)
class AgentTracks:
    """Tracks of ``A`` agents over ``T`` steps, in one frame (the scene's or a sample's).

    Attributes:
        position: ``(A, T, 2)`` float64, m, box centre.
        heading: ``(A, T)`` float64, rad, counter-clockwise from +x.
        velocity: ``(A, T, 2)`` float64, m/s, in the same frame as ``position``.
        size: ``(A, T, 2)`` float64, m, (length, width).
        valid: ``(A, T)`` bool, observed at that step.
        agent_type: ``(A,)`` int8, :class:`~surround_aug.datatypes.enums.AgentType`.
        track_id: ``(A,)`` str, the source dataset's track id.
    """

    position: np.ndarray
    heading: np.ndarray
    velocity: np.ndarray
    size: np.ndarray
    valid: np.ndarray
    agent_type: np.ndarray
    track_id: np.ndarray

    @property
    def num_agents(self) -> int:
        return int(self.position.shape[0])

    @property
    def num_steps(self) -> int:
        return int(self.position.shape[1])

    @property
    def speed(self) -> np.ndarray:
        """``(A, T)`` m/s."""
        return np.linalg.norm(self.velocity, axis=-1)

    def take(self, agents: np.ndarray | slice | None = None, steps: np.ndarray | slice | None = None) -> AgentTracks:
        """Rows ``agents`` and columns ``steps`` (index arrays or slices) as new tracks."""
        a = slice(None) if agents is None else agents
        t = slice(None) if steps is None else steps
        return AgentTracks(
            position=self.position[a][:, t],
            heading=self.heading[a][:, t],
            velocity=self.velocity[a][:, t],
            size=self.size[a][:, t],
            valid=self.valid[a][:, t],
            agent_type=self.agent_type[a],
            track_id=self.track_id[a],
        )

    def replace(self, **changes: np.ndarray) -> AgentTracks:
        return replace(self, **changes)

    def validate(self, scene_id: str, file: str | None = None) -> None:
        """Raise :class:`SceneValidationError` naming the field on any broken invariant."""

        def fail(field: str, msg: str) -> None:
            raise SceneValidationError(scene_id, f"tracks.{field}", msg, file)

        if self.position.ndim != 3 or self.position.shape[-1] != 2:
            fail("position", f"expected shape (A, T, 2), got {self.position.shape}")
        a, t = self.position.shape[:2]
        expected = {
            "heading": (a, t),
            "velocity": (a, t, 2),
            "size": (a, t, 2),
            "valid": (a, t),
            "agent_type": (a,),
            "track_id": (a,),
        }
        for name, shape in expected.items():
            got = getattr(self, name).shape
            if got != shape:
                fail(name, f"shape mismatch: expected {shape} from position (A={a}, T={t}), got {got}")
        if self.valid.dtype != bool:
            fail("valid", f"expected bool, got {self.valid.dtype}")
        if not np.issubdtype(self.agent_type.dtype, np.integer):  # a float type read as 0 vehicles before
            fail("agent_type", f"expected integer AgentType codes, got dtype {self.agent_type.dtype}")
        known = np.isin(self.agent_type, [int(k) for k in AgentType])
        if not known.all():
            agent = int(np.flatnonzero(~known)[0])
            fail(
                "agent_type",
                f"code {int(self.agent_type[agent])} (agent {agent}, track '{self.track_id[agent]}') is not an "
                f"AgentType {[f'{k.name}={int(k)}' for k in AgentType]}",
            )
        v = self.valid
        for name in ("position", "heading", "velocity", "size"):
            arr = getattr(self, name)
            if not np.issubdtype(arr.dtype, np.number) or np.issubdtype(arr.dtype, np.complexfloating):
                fail(name, f"expected real numbers, got dtype {arr.dtype}")
            if np.isfinite(arr).all():  # fast path: every entry finite, so every valid one is
                continue
            bad = ~np.isfinite(arr[v])
            if bad.any():
                agent, step = np.argwhere(v)[np.argwhere(bad.reshape(bad.shape[0], -1).any(-1))[0, 0]]
                fail(name, f"non-finite value where valid (agent {agent}, track '{self.track_id[agent]}', step {step})")
        if v.any():  # each check on the whole array first: where it passes there, it passes where valid
            if not (np.abs(self.heading) <= MAX_ABS_HEADING).all():  # NaN where invalid: the masked check
                worst = float(np.abs(self.heading[v]).max())
                if worst > MAX_ABS_HEADING:
                    fail(
                        "heading", f"|heading| reaches {worst:.3g}, beyond 2*pi: headings must be radians, not degrees"
                    )
            if not (self.size > 0).all() and (self.size[v] <= 0).any():
                fail("size", "length and width must be positive where valid")
        if len(self.track_id) != len(set(self.track_id.tolist())):
            fail("track_id", "track ids must be unique within a scene")
