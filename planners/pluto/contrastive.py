"""Contrastive scene augmentations of PLUTO's CIL (spec §4), on :class:`~surround_aug.datatypes.Sample` objects.

``ContrastiveAugmenter(config)(sample, rng) -> (positive, negative | None)`` returns NEW samples (inputs are
never mutated), in the (possibly perturbed) ego frame, to be featurized afterwards:

* positive (behaviour-preserving): the ego's current pose and speed get uniform noise; the noise is halved
  (up to ``collision_tries`` draws, then dropped) while the perturbed ego box overlaps one of the
  ``collision_agents`` nearest agents. The ego's history moves rigidly with its current pose (so acceleration,
  steering and yaw rate derived from it are unchanged), its future stays where it was, and the sample is
  re-centred on the perturbed pose: the GT future is re-expressed in the perturbed frame. With probability
  ``drop_probability`` (and more than one candidate) a fraction U(``drop_fraction``) of the non-interacting,
  non-leading agents is removed. The drawn perturbation is a :class:`PositiveView`; :func:`contrastive_features`
  applies it to the anchor's built features (:func:`positive_features`, as PLUTO does: no second featurization,
  the positive sees the anchor's map crop, agents and reference lines), :func:`apply_positive` to the sample.
* negative (behaviour-changing), one generator drawn uniformly among the applicable ones: drop the
  interacting and leading agents; insert a slower leading agent on the ego's path; or turn the red lights the
  ego waits at (no lead) GREEN or UNKNOWN. ``None`` when none applies.

Deviations from PLUTO: noise is applied to (x, y, yaw, v) only, since acceleration, steering and yaw rate are
derived from the tracks by :func:`surround_aug.ego_state.ego_current_state` and a Sample has no state override;
the ego box centre is the frame origin (no rear-axle offset).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field

import numpy as np

from planners.features.cost_map import resample_sdf
from planners.features.pluto import NoReferenceLineError, PlutoFeaturizer, agent_rows, ego_centred
from planners.features.ragged import project_on_lines
from planners.features.reference_lines import ReferenceLines, build_reference_lines, lane_projections
from planners.features.transform import reframe_features, select_agents
from planners.features.types import ContrastiveFeatures, PlutoFeatureConfig, PlutoFeatures
from surround_aug.datatypes.enums import AgentType, TrafficLight
from surround_aug.datatypes.sample import Sample
from surround_aug.datatypes.tracks import AgentTracks
from surround_aug.geometry.boxes import box_corners, boxes_overlap
from surround_aug.geometry.se2 import wrap_angle

__all__ = [
    "ContrastiveAugmenter",
    "ContrastiveConfig",
    "ContrastiveFeatures",
    "EgoPath",
    "PositiveView",
    "AGENT_NEGATIVES",
    "NEGATIVE_KINDS",
    "apply_positive",
    "contrastive_features",
    "ego_path",
    "interaction_labels",
    "leading_agents",
    "positive_features",
]

#: Negative generators, in the order they are listed when applicable.
NEGATIVE_KINDS = ("drop_interacting", "insert_leading", "flip_red_light")
#: The negatives that change only the agents (rows removed or appended), nothing of the map, lights or frame.
AGENT_NEGATIVES = ("drop_interacting", "insert_leading")


@dataclass(frozen=True)
class ContrastiveConfig:
    """Settings (spec §4; lengths m, speeds m/s, steps at the sample's dt).

    Attributes:
        noise_low, noise_high: uniform noise bounds on (x, y, yaw, v) of the ego's current state (m, m, rad, m/s).
        collision_agents: nearest agents checked against the perturbed ego box.
        collision_tries: noise draws (each halving the previous) before giving up (no noise).
        drop_probability: chance of dropping non-interacting agents in the positive.
        drop_fraction: range of the fraction of them dropped.
        interaction_horizon: future steps compared for interactions (40 = 4 s).
        interaction_distance: coarse distance test between ego and agent futures.
        waiting_speed: the ego counts as waiting at a red light below this speed.
        red_light_distance: a red lane counts when it starts within this arc length ahead on the ego path.
        insert_speed_scale: the inserted agent drives at U(range) x the ego's speed.
        insert_shape_scale: its size is scaled by U(range).
        insert_max_speed_gap: copy the agent with the closest speed if within this of the ego's, else the ego.
        path_length: straight path ahead used when the sample has no reference line.
        features: reference-line settings used to find the ego's path.
    """

    noise_low: tuple[float, float, float, float] = (-1.0, -0.75, -0.35, -1.0)
    noise_high: tuple[float, float, float, float] = (1.0, 0.75, 0.35, 1.0)
    collision_agents: int = 10
    collision_tries: int = 5
    drop_probability: float = 0.5
    drop_fraction: tuple[float, float] = (0.1, 1.0)
    interaction_horizon: int = 40
    interaction_distance: float = 4.0
    waiting_speed: float = 2.0
    red_light_distance: float = 30.0
    insert_speed_scale: tuple[float, float] = (0.0, 0.8)
    insert_shape_scale: tuple[float, float] = (0.9, 1.1)
    insert_max_speed_gap: float = 2.0
    path_length: float = 120.0
    features: PlutoFeatureConfig = field(default_factory=PlutoFeatureConfig)

    def __post_init__(self) -> None:
        if any(lo > hi for lo, hi in zip(self.noise_low, self.noise_high, strict=True)):
            raise ValueError(f"noise_low must be <= noise_high, got {self.noise_low} / {self.noise_high}")
        if not 0.0 <= self.drop_probability <= 1.0 or self.collision_tries < 1 or self.interaction_horizon < 1:
            raise ValueError(f"invalid contrastive config {self}")


@dataclass(frozen=True, eq=False)
class EgoPath:
    """The ego's path ahead in the ego frame.

    Attributes:
        points: ``(Q, 2)`` m, from the ego's projection forward.
        lanes: lane indices it follows (empty for the straight fallback).
        lane_start: ``(len(lanes),)`` m, arc length at which each lane starts (the first one is <= 0).
    """

    points: np.ndarray
    lanes: tuple[int, ...]
    lane_start: np.ndarray

    @property
    def length(self) -> float:
        return float(np.linalg.norm(np.diff(self.points, axis=0), axis=-1).sum())


@dataclass(frozen=True, eq=False)
class PositiveView:
    """The drawn behaviour-preserving perturbation of an ego-centred sample.

    Attributes:
        pose: ``(3,)`` (x, y, yaw) of the perturbed ego pose in the sample's ego frame (m, m, rad): the positive's
            frame.
        dv: speed added to the ego, m/s (the perturbed speed stays >= 0).
        drop: ``(A,)`` bool over the sample's rows: agents removed from the positive (row 0 never).
    """

    pose: np.ndarray
    dv: float
    drop: np.ndarray


def ego_path(sample: Sample, config: ContrastiveConfig, lines: ReferenceLines | None = None) -> EgoPath:
    """The reference line the ego's GT future follows best (least mean |lateral| offset), ego frame; a straight
    line ahead when there is none. ``sample`` must be ego-centred; ``lines`` are its reference lines when the
    caller has them (the anchor's featurization), else they are built with ``config.features``."""
    if lines is None:
        lines = build_reference_lines(sample.map, sample.route_lanes, config.features)
    if len(lines) == 0:
        xs = np.arange(0.0, config.path_length + 1e-9, config.features.ref_line_spacing)
        return EgoPath(np.stack([xs, np.zeros_like(xs)], -1), (), np.zeros(0))
    cur = sample.current
    future = sample.tracks.position[0, cur + 1 :][sample.tracks.valid[0, cur + 1 :]]
    if len(future):
        _, lateral = project_on_lines(future, lines.position, lines.valid)
        best = int(np.argmin(np.abs(lateral).mean(-1)))
    else:
        best = 0
    lanes = lines.lanes[best]
    lengths = sample.map.lane_lengths[list(lanes)]
    _, arc = lane_projections(sample.map, np.zeros(2), 0.0)
    start = np.concatenate([[0.0], np.cumsum(lengths)[:-1]]) - arc[lanes[0]]
    return EgoPath(lines.position[best][lines.valid[best]], lanes, start)


def interaction_labels(tracks: AgentTracks, current: int, horizon: int, distance: float) -> np.ndarray:
    """``(A,)`` int64 per agent (row 0 gets 0): ``ego_step - agent_step`` of the closest pair of future poses
    (within ``horizon`` steps each) when they are closer than ``distance`` m and the boxes there overlap, else 0.
    Positive = the agent passes the conflict point first."""
    fut = slice(current + 1, current + 1 + horizon)
    pos, valid = tracks.position[:, fut], tracks.valid[:, fut]
    h = pos.shape[1]
    labels = np.zeros(tracks.num_agents, np.int64)
    if h == 0 or tracks.num_agents < 2 or not valid[0].any():
        return labels
    # coarse pre-filter: bounding boxes of the futures closer than `distance` (the ego's are finite; an agent with no
    # valid future has lo = +inf, hi = -inf, so its gap is +inf)
    lo = np.where(valid[..., None], pos, np.inf).min(axis=1)
    hi = np.where(valid[..., None], pos, -np.inf).max(axis=1)
    gap = np.maximum(lo[1:] - hi[0], lo[0] - hi[1:]).max(-1)
    rows = np.flatnonzero(gap < distance) + 1
    if len(rows) == 0:
        return labels
    dx = pos[0, None, :, None, 0] - pos[rows, None, :, 0]  # (K, ego step, agent step); x and y apart
    dy = pos[0, None, :, None, 1] - pos[rows, None, :, 1]
    d2 = np.where(valid[0][None, :, None] & valid[rows, None, :], dx * dx + dy * dy, np.inf)
    flat = d2.reshape(len(d2), -1).argmin(-1)
    ei, ai = np.unravel_index(flat, (h, h))
    close = d2[np.arange(len(rows)), ei, ai] < distance * distance
    te, ta = current + 1 + ei, current + 1 + ai
    ego_box = box_corners(tracks.position[0, te], tracks.heading[0, te], *tracks.size[0, te].T)
    agent_box = box_corners(tracks.position[rows, ta], tracks.heading[rows, ta], *tracks.size[rows, ta].T)
    hit = close & boxes_overlap(ego_box, agent_box)
    labels[rows] = np.where(hit, ei - ai, 0)
    return labels


def leading_agents(sample: Sample, path: EgoPath) -> tuple[np.ndarray, np.ndarray]:
    """Agents on the ego's path ahead at the current step: ``(A,)`` bool and ``(A,)`` arc length (m, inf if not)."""
    tracks, cur = sample.tracks, sample.current
    present = tracks.valid[:, cur].copy()
    present[0] = False
    arc = np.full(tracks.num_agents, np.inf)
    if not present.any() or len(path.points) < 2:
        return np.zeros(tracks.num_agents, bool), arc
    rows = np.flatnonzero(present)
    a, lat = project_on_lines(tracks.position[rows, cur], path.points[None], np.ones((1, len(path.points)), bool))
    half = 0.5 * (tracks.size[rows, cur, 1] + tracks.size[0, cur, 1])
    on = (a[0] > 0.0) & (a[0] < path.length) & (np.abs(lat[0]) < half)
    arc[rows[on]] = a[0, on]
    return np.isfinite(arc), arc


def _rigid(tracks: AgentTracks, steps: slice, pose: np.ndarray, dv: float) -> AgentTracks:
    """Row 0's ``steps`` moved by the ego-frame pose ``(dx, dy, dyaw)`` and ``dv`` m/s added along its heading."""
    c, s = np.cos(pose[2]), np.sin(pose[2])
    rot = np.asarray([[c, -s], [s, c]])
    position, heading, velocity = tracks.position.copy(), tracks.heading.copy(), tracks.velocity.copy()
    position[0, steps] = position[0, steps] @ rot.T + pose[:2]
    heading[0, steps] = wrap_angle(heading[0, steps] + pose[2])
    h = heading[0, steps]
    velocity[0, steps] = velocity[0, steps] @ rot.T + dv * np.stack([np.cos(h), np.sin(h)], -1)
    return tracks.replace(position=position, heading=heading, velocity=velocity)


def _drop_rows(sample: Sample, drop: np.ndarray) -> Sample:
    """``sample`` without the rows where ``drop`` ``(A,)`` is True (row 0 is never dropped)."""
    keep = np.flatnonzero(~drop)
    new_index = np.full(len(drop), -1)
    new_index[keep] = np.arange(len(keep))
    expert = int(new_index[sample.expert_row]) if sample.expert_row >= 0 else -1
    return sample.replace(tracks=sample.tracks.take(keep), expert_row=expert)


def apply_positive(sample: Sample, view: PositiveView) -> Sample:
    """The positive sample of an ego-centred ``sample``: the ego's history moved rigidly to ``view.pose`` with
    ``view.dv`` added to its speed, its future where it was, the dropped agents removed, re-centred on the new
    pose."""
    cur = sample.current
    moved = sample.replace(tracks=_rigid(sample.tracks, slice(0, cur + 1), view.pose, view.dv))
    if view.drop.any():
        moved = _drop_rows(moved, view.drop)
    return ego_centred(moved)


def positive_features(
    anchor: PlutoFeatures, view: PositiveView, agent_rows: np.ndarray, map_radius: float | None = None
) -> PlutoFeatures:
    """The positive's features from the anchor's, as PLUTO builds them: the anchor's features re-framed on the
    perturbed pose (:func:`~planners.features.transform.reframe_features`), the ego's speed + ``view.dv``, the
    dropped agents removed. ``agent_rows`` ``(N,)``: the sample row of each anchor agent. The cost map is not
    touched. Nothing is cropped or built again: the positive sees the anchor's map, agents and reference lines."""
    out = reframe_features(anchor, view.pose, map_radius)
    ego_state = anchor.ego_state.copy()
    ego_state[3] += view.dv
    out = dataclasses.replace(out, ego_state=ego_state)
    keep = ~view.drop[agent_rows]
    return out if keep.all() else select_agents(out, keep)


class ContrastiveAugmenter:
    """``(sample, rng) -> (positive, negative | None)``; all randomness from the given generator."""

    def __init__(self, config: ContrastiveConfig | None = None) -> None:
        self.config = config or ContrastiveConfig()

    def __call__(
        self, sample: Sample, rng: np.random.Generator, lines: ReferenceLines | None = None
    ) -> tuple[Sample, Sample | None]:
        """``(positive, negative | None)``; ``lines``: the reference lines of the ego-centred ``sample`` if already
        built (see :func:`ego_path`)."""
        positive, negative, _ = self.views(sample, rng, lines)
        return positive, negative

    def views(
        self, sample: Sample, rng: np.random.Generator, lines: ReferenceLines | None = None
    ) -> tuple[Sample, Sample | None, str | None]:
        """As :meth:`__call__`, plus the kind of the negative (one of :data:`NEGATIVE_KINDS`, None without one)."""
        centred = ego_centred(sample)
        view, negative, kind = self.draw(centred, rng, lines if centred is sample else None)
        return apply_positive(centred, view), negative, kind

    def draw(
        self, sample: Sample, rng: np.random.Generator, lines: ReferenceLines | None = None
    ) -> tuple[PositiveView, Sample | None, str | None]:
        """The positive's perturbation (applied to the ego-centred sample by :func:`apply_positive`, to its features
        by :func:`positive_features`), the negative sample (ego-centred) and its kind; the same draws as
        :meth:`views`."""
        centred = ego_centred(sample)
        if centred is not sample:
            lines = None  # built in another frame
        sample = centred
        cfg = self.config
        path = ego_path(sample, cfg, lines)
        labels = interaction_labels(sample.tracks, sample.current, cfg.interaction_horizon, cfg.interaction_distance)
        leading, lead_arc = leading_agents(sample, path)
        view = self.positive_view(sample, rng, labels > 0, leading)
        negative, kind = self.negative(sample, rng, path, labels > 0, leading, lead_arc)
        return view, negative, kind

    # ----------------------------------------------------------------------------------------- positive
    def noise(self, sample: Sample, rng: np.random.Generator) -> np.ndarray:
        """``(4,)`` (dx, dy, dyaw, dv) in the ego frame: halved while the ego box collides, 0 after the last try."""
        cfg = self.config
        tracks, cur = sample.tracks, sample.current
        noise = rng.uniform(cfg.noise_low, cfg.noise_high)
        others = np.flatnonzero(tracks.valid[1:, cur]) + 1
        dist = np.linalg.norm(tracks.position[others, cur], axis=-1)
        near = others[np.argsort(dist, kind="stable")[: cfg.collision_agents]]
        boxes = box_corners(tracks.position[near, cur], tracks.heading[near, cur], *tracks.size[near, cur].T)
        length, width = tracks.size[0, cur]
        for _ in range(cfg.collision_tries):
            ego_box = box_corners(noise[:2], noise[2], length, width)
            if not boxes_overlap(np.broadcast_to(ego_box, boxes.shape), boxes).any():
                return noise
            noise = noise * 0.5
        return np.zeros(4)

    def positive_view(
        self, sample: Sample, rng: np.random.Generator, interacting: np.ndarray, leading: np.ndarray
    ) -> PositiveView:
        """Draw the positive's perturbation of an ego-centred ``sample`` (:class:`PositiveView`)."""
        cfg = self.config
        tracks, cur = sample.tracks, sample.current
        noise = self.noise(sample, rng)
        h = tracks.heading[0, cur]
        v = float(tracks.velocity[0, cur] @ np.asarray([np.cos(h), np.sin(h)]))
        dv = max(float(noise[3]), -max(v, 0.0))  # the perturbed speed stays >= 0
        drop = np.zeros(tracks.num_agents, bool)
        candidates = np.flatnonzero(~interacting & ~leading)
        candidates = candidates[candidates != 0]
        if len(candidates) > 1 and rng.uniform() < cfg.drop_probability:
            count = int(len(candidates) * rng.uniform(*cfg.drop_fraction))
            drop[rng.choice(candidates, size=count, replace=False)] = True
        return PositiveView(np.asarray(noise[:3], np.float64), dv, drop)

    # ----------------------------------------------------------------------------------------- negative
    def red_lanes(self, sample: Sample, path: EgoPath, lead_arc: np.ndarray) -> np.ndarray:
        """Lanes ``(K,)`` of the ego path that are RED now, start within ``red_light_distance`` ahead and before
        any leading agent, while the ego waits (speed < ``waiting_speed``). Empty when the ego is not waiting."""
        cfg, tracks, cur = self.config, sample.tracks, sample.current
        if not path.lanes or np.linalg.norm(tracks.velocity[0, cur]) >= cfg.waiting_speed:
            return np.zeros(0, np.int64)
        lanes = np.asarray(path.lanes, np.int64)
        red = sample.traffic_lights[lanes, cur] == TrafficLight.RED
        ahead = (path.lane_start >= -1e-6) & (path.lane_start <= cfg.red_light_distance)
        before_lead = path.lane_start < lead_arc.min()
        return lanes[red & ahead & before_lead]

    def free_path(self, sample: Sample, path: EgoPath, lead_arc: np.ndarray, red: np.ndarray) -> tuple[float, float]:
        """Arc-length range (m) on the ego path where a leading agent may be inserted (empty if start >= end)."""
        tracks, cur = sample.tracks, sample.current
        v = float(np.linalg.norm(tracks.velocity[0, cur]))
        length = float(tracks.size[0, cur, 0])
        start = v**2 / (2.0 * 5.0) + length / 2.0 + 3.0
        end = min(max(7.0, v**2 / (2.0 * 1.5)), float(lead_arc.min()), path.length)
        if len(red):
            lanes = np.asarray(path.lanes)
            end = min(end, float(path.lane_start[np.isin(lanes, red)].min()))
        return start, end - 3.0

    def insert_leading(
        self, sample: Sample, rng: np.random.Generator, path: EgoPath, span: tuple[float, float]
    ) -> Sample:
        """A copy of the agent whose speed is closest to the ego's (or of the ego), slowed down and placed on the
        ego's path at a random arc length in ``span``, appended as the last row."""
        cfg, tracks, cur = self.config, sample.tracks, sample.current
        speed = np.linalg.norm(tracks.velocity[:, cur], axis=-1)
        others = np.flatnonzero(tracks.valid[1:, cur]) + 1
        gaps = np.abs(speed[others] - speed[0])
        template = int(others[np.argmin(gaps)]) if len(others) and gaps.min() < cfg.insert_max_speed_gap else 0
        s = rng.uniform(*span)
        k = rng.uniform(*cfg.insert_speed_scale) * speed[0] / max(speed[template], 1e-6)
        shape = rng.uniform(*cfg.insert_shape_scale)
        seg = np.diff(path.points, axis=0)
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(seg, axis=-1))])
        i = int(np.clip(np.searchsorted(arc, s) - 1, 0, len(seg) - 1))
        anchor = path.points[i] + seg[i] * (s - arc[i]) / max(arc[i + 1] - arc[i], 1e-9)
        psi = float(np.arctan2(seg[i, 1], seg[i, 0]))
        h0, p0 = tracks.heading[template, cur], tracks.position[template, cur]
        c0, s0 = np.cos(-h0), np.sin(-h0)
        to_local = np.asarray([[c0, -s0], [s0, c0]])
        c1, s1 = np.cos(psi), np.sin(psi)
        to_path = np.asarray([[c1, -s1], [s1, c1]])
        rel = (tracks.position[template] - p0) @ to_local.T * k
        vel = tracks.velocity[template] @ to_local.T * k
        row = {
            "position": (rel @ to_path.T + anchor)[None],
            "heading": wrap_angle(tracks.heading[template] - h0 + psi)[None],
            "velocity": (vel @ to_path.T)[None],
            "size": (tracks.size[template] * shape)[None],
            "valid": tracks.valid[template][None],
            "agent_type": np.asarray([AgentType.VEHICLE], tracks.agent_type.dtype),
            "track_id": np.asarray([f"inserted:{tracks.track_id[template]}"]),
        }
        joined = AgentTracks(**{name: np.concatenate([getattr(tracks, name), value]) for name, value in row.items()})
        return sample.replace(tracks=joined)

    def flip_red_light(self, sample: Sample, rng: np.random.Generator, red: np.ndarray) -> Sample:
        """The red lanes ``red`` turned GREEN or UNKNOWN (one draw) over the whole window."""
        lights = sample.traffic_lights.copy()
        lights[red] = rng.choice([TrafficLight.GREEN, TrafficLight.UNKNOWN])
        return sample.replace(traffic_lights=lights)

    def negative(
        self,
        sample: Sample,
        rng: np.random.Generator,
        path: EgoPath,
        interacting: np.ndarray,
        leading: np.ndarray,
        lead_arc: np.ndarray,
    ) -> tuple[Sample | None, str | None]:
        """A behaviour-changing negative of an ego-centred ``sample`` and its kind, or ``(None, None)`` when no
        generator applies."""
        red = self.red_lanes(sample, path, lead_arc)
        span = self.free_path(sample, path, lead_arc, red)
        has_others = bool(sample.tracks.valid[1:, sample.current].any())
        applicable = []
        if len(red) == 0 and (leading.any() or interacting.any()):
            applicable.append("drop_interacting")
        if span[0] < span[1] and has_others:
            applicable.append("insert_leading")
        if len(red):
            applicable.append("flip_red_light")
        if not applicable:
            return None, None
        kind = applicable[int(rng.integers(len(applicable)))]
        if kind == "drop_interacting":
            drop = leading | interacting
            drop[0] = False
            return _drop_rows(sample, drop), kind
        if kind == "insert_leading":
            return self.insert_leading(sample, rng, path, span), kind
        return self.flip_red_light(sample, rng, red), kind


def contrastive_features(
    sample: Sample, featurizer: PlutoFeaturizer, augmenter: ContrastiveAugmenter, rng: np.random.Generator
) -> ContrastiveFeatures:
    """Anchor, positive and negative features of one sample (run in the DataLoader workers).

    The positive is the anchor's features re-framed on the perturbed pose (:func:`positive_features`, PLUTO's
    state perturbation of built features), its cost map the anchor's resampled. The anchor's reference lines serve
    the augmenter's ego path too, and a negative that only removes or inserts
    agents (same map, lights and frame as the anchor) is the anchor's features with the ``agent_*`` fields
    re-built (:meth:`PlutoFeaturizer.agent_fields`): the same arrays a full featurization gives, at a fraction of
    the cost. Raises :class:`NoReferenceLineError` if the anchor has no reference line (wrap the
    call to count it as a skip); a negative without one, or no applicable negative, gives
    ``negative_valid=False``.
    """
    sample = ego_centred(sample)
    anchor, lines = featurizer.featurize(sample)
    view, negative, kind = augmenter.draw(sample, rng, lines)
    cfg = featurizer.config
    pos = positive_features(anchor, view, agent_rows(sample, cfg.max_agents, cfg.agent_radius), cfg.map_radius)
    if anchor.cost_map is not None:  # the positive's frame in the anchor's: resample, do not rasterise again
        pos = dataclasses.replace(pos, cost_map=resample_sdf(anchor.cost_map, anchor.cost_map_resolution, view.pose))
    if negative is None:
        return ContrastiveFeatures(anchor, pos, anchor, False)
    if negative.map is sample.map and negative.traffic_lights is sample.traffic_lights:
        agents_only = negative.scene_from_sample is sample.scene_from_sample or np.array_equal(
            negative.scene_from_sample, sample.scene_from_sample
        )
        if agents_only:
            return ContrastiveFeatures(
                anchor, pos, dataclasses.replace(anchor, **featurizer.agent_fields(negative)), True
            )
    try:
        return ContrastiveFeatures(anchor, pos, featurizer(negative), True)
    except NoReferenceLineError:
        return ContrastiveFeatures(anchor, pos, anchor, False)
