"""Traffic statistics of a scene's vehicles, the same estimators for recorded and generated traffic
(``benchmarks/traffic_realism.py`` sets procedural scenes side by side with NGSIM).

Every statistic reads the vehicle rows (type VEHICLE; parked cars of generated scenes left out) over their
observed steps:

- speed (m/s), longitudinal acceleration (m/s^2) and jerk (m/s^3): Savitzky-Golay derivatives of the speed over
  runs of at least :data:`SMOOTHING_STEPS` consecutive observed steps (scipy's ``savgol_filter``, the smoothing
  nuPlan's comfort metrics use; NGSIM's raw speeds are video-tracked and noisy);
- time headway (s): every :data:`SAMPLE_EVERY` steps, for each vehicle faster than :data:`HEADWAY_MIN_SPEED`, the
  bumper-to-bumper gap to the nearest vehicle ahead within :data:`LANE_HALF_WIDTH` of its heading line, over
  its speed (kept below :data:`HEADWAY_MAX`);
- lane changes: the heading-compatible nearest lane every 1 s (within :data:`LANE_MATCH_DISTANCE`) stepping to a
  same-direction neighbour of the previous one; the rate is per vehicle-minute observed, and the accepted gap (m)
  at each change is the space between the new lane's leader and follower (the vehicles matched to that lane at the
  first sample in it: their bumper gaps to the changer along its heading, plus its length) where both are within
  :data:`GAP_SEARCH`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.signal import savgol_filter

from surround_aug.datatypes import AgentType, Scene
from surround_aug.route import nearest_lanes

SMOOTHING_STEPS = 11  # steps (1.1 s at 10 Hz), Savitzky-Golay window, polynomial order 2
SAMPLE_EVERY = 5  # steps between headway samples
HEADWAY_MIN_SPEED = 2.0  # m/s
HEADWAY_MAX = 10.0  # s
LANE_HALF_WIDTH = 1.5  # m
LANE_MATCH_DISTANCE = 2.5  # m
GAP_SEARCH = 100.0  # m


@dataclass(frozen=True)
class TrafficStatistics:
    """Pooled samples of one set of scenes: ``speed``, ``acceleration``, ``jerk`` (per vehicle-step), ``headway``
    (per sample), ``accepted_gap`` (per lane change); ``lane_changes`` counted over ``vehicle_minutes``."""

    speed: np.ndarray
    acceleration: np.ndarray
    jerk: np.ndarray
    headway: np.ndarray
    accepted_gap: np.ndarray
    lane_changes: int
    vehicle_minutes: float

    @property
    def lane_change_rate(self) -> float:
        """Lane changes per vehicle-minute."""
        return self.lane_changes / self.vehicle_minutes if self.vehicle_minutes > 0 else float("nan")

    @staticmethod
    def pool(parts: list[TrafficStatistics]) -> TrafficStatistics:
        """The statistics of the union of the scenes of ``parts``."""
        cat = {
            name: np.concatenate([getattr(p, name) for p in parts]) if parts else np.zeros(0)
            for name in ("speed", "acceleration", "jerk", "headway", "accepted_gap")
        }
        return TrafficStatistics(
            **cat,
            lane_changes=sum(p.lane_changes for p in parts),
            vehicle_minutes=sum(p.vehicle_minutes for p in parts),
        )


def vehicle_rows(scene: Scene) -> np.ndarray:
    """Rows ``(V,)`` of the scene's vehicles, without the parked cars of a generated scene (``parked*`` ids)."""
    tracks = scene.tracks
    parked = np.char.startswith(tracks.track_id.astype(str), "parked")
    return np.flatnonzero((tracks.agent_type == AgentType.VEHICLE) & ~parked)


def _runs(valid: np.ndarray) -> list[tuple[int, int]]:
    """``[start, stop)`` of each run of True in ``valid (T,)``."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], valid.astype(np.int8), [0]])))
    return list(zip(edges[::2].tolist(), edges[1::2].tolist(), strict=True))


def kinematics(scene: Scene, rows: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Speed (m/s), longitudinal acceleration (m/s^2) and jerk (m/s^3) of ``rows`` at every observed step of a run
    of at least :data:`SMOOTHING_STEPS` steps."""
    tracks, dt = scene.tracks, scene.dt
    speed, accel, jerk = [], [], []
    for row in rows.tolist():
        for start, stop in _runs(tracks.valid[row]):
            if stop - start < SMOOTHING_STEPS:
                continue
            v = tracks.speed[row, start:stop]
            speed.append(savgol_filter(v, SMOOTHING_STEPS, 2))
            accel.append(savgol_filter(v, SMOOTHING_STEPS, 2, deriv=1, delta=dt))
            jerk.append(savgol_filter(v, SMOOTHING_STEPS, 2, deriv=2, delta=dt))
    empty = [np.zeros(0)]
    return np.concatenate(speed or empty), np.concatenate(accel or empty), np.concatenate(jerk or empty)


def _frame(scene: Scene, rows: np.ndarray, step: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Longitudinal and lateral offsets ``(V, V)`` (m) of every row from every row in the latter's heading frame at
    ``step``, and the bumper gap ``(V, V)`` (m; longitudinal offset minus both half lengths)."""
    tracks = scene.tracks
    p, h = tracks.position[rows, step], tracks.heading[rows, step]
    rel = p[None] - p[:, None]  # [i, j] = j relative to i
    c, s = np.cos(h)[:, None], np.sin(h)[:, None]
    lon = rel[..., 0] * c + rel[..., 1] * s
    lat = -rel[..., 0] * s + rel[..., 1] * c
    half = tracks.size[rows, step, 0] / 2.0
    return lon, lat, np.abs(lon) - half[:, None] - half[None]


def headways(scene: Scene, rows: np.ndarray) -> np.ndarray:
    """Time headways (s) of ``rows`` every :data:`SAMPLE_EVERY` steps (see the module docstring)."""
    tracks = scene.tracks
    out = []
    for step in range(0, tracks.num_steps, SAMPLE_EVERY):
        here = rows[tracks.valid[rows, step]]
        if len(here) < 2:
            continue
        lon, lat, gap = _frame(scene, here, step)
        ahead = (lon > 0) & (np.abs(lat) < LANE_HALF_WIDTH) & (lon < GAP_SEARCH)
        lead_gap = np.where(ahead, gap, np.inf).min(1)
        v = tracks.speed[here, step]
        ok = np.isfinite(lead_gap) & (v > HEADWAY_MIN_SPEED)
        th = np.maximum(lead_gap[ok], 0.0) / v[ok]
        out.append(th[th < HEADWAY_MAX])
    return np.concatenate(out) if out else np.zeros(0)


def lane_changes(scene: Scene, rows: np.ndarray) -> tuple[int, float, np.ndarray]:
    """Lane changes of ``rows``, vehicle-minutes observed, and the accepted gaps (m) (see the module docstring)."""
    tracks, every = scene.tracks, max(int(round(1.0 / scene.dt)), 1)
    steps = np.arange(0, tracks.num_steps, every)
    minutes = float(tracks.valid[rows].sum()) * scene.dt / 60.0
    if not len(rows) or not len(steps):
        return 0, minutes, np.zeros(0)
    pts = tracks.position[rows][:, steps].reshape(-1, 2)
    lane, dist = nearest_lanes(scene.map, pts, tracks.heading[rows][:, steps].ravel(), max_distance=LANE_MATCH_DISTANCE)
    lane = np.where(dist < LANE_MATCH_DISTANCE, lane, -1).reshape(len(rows), len(steps))
    lane = np.where(tracks.valid[rows][:, steps], lane, -1)
    pairs = np.concatenate([scene.map.left_neighbors, scene.map.right_neighbors]).reshape(-1, 2)
    neighbour = np.zeros((scene.map.num_lanes + 1, scene.map.num_lanes + 1), bool)
    neighbour[pairs[:, 0], pairs[:, 1]] = True
    before, after = lane[:, :-1], lane[:, 1:]
    change = (before >= 0) & (after >= 0) & neighbour[before, after]
    gaps = []
    for i, k in zip(*np.nonzero(change), strict=True):
        step = int(steps[k + 1])
        others = np.flatnonzero((lane[:, k + 1] == after[i, k]) & (np.arange(len(rows)) != i))  # in its new lane
        if not len(others):
            continue
        h = tracks.heading[rows[i], step]
        rel = tracks.position[rows[others], step] - tracks.position[rows[i], step]
        lon = rel[:, 0] * np.cos(h) + rel[:, 1] * np.sin(h)
        gap = np.abs(lon) - (tracks.size[rows[others], step, 0] + tracks.size[rows[i], step, 0]) / 2.0
        lead = np.where((lon > 0) & (lon < GAP_SEARCH), gap, np.inf).min()
        follow = np.where((lon < 0) & (lon > -GAP_SEARCH), gap, np.inf).min()
        if np.isfinite(lead) and np.isfinite(follow):
            gaps.append(max(lead, 0.0) + max(follow, 0.0) + float(tracks.size[rows[i], step, 0]))
    return int(change.sum()), minutes, np.asarray(gaps, float)


def traffic_statistics(scene: Scene) -> TrafficStatistics:
    """Every statistic of one scene's vehicles."""
    rows = vehicle_rows(scene)
    speed, accel, jerk = kinematics(scene, rows)
    count, minutes, gaps = lane_changes(scene, rows)
    return TrafficStatistics(speed, accel, jerk, headways(scene, rows), gaps, count, minutes)
