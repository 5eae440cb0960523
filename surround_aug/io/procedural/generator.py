"""Procedural scenes that look like nuPlan logs: the embedded default data.

``generate_scene(seed, index, config)`` is a pure function of its arguments: it draws the map
variant, the signal timing, pedestrians and vehicles from ``np.random.default_rng([seed, index])``,
simulates the traffic (:mod:`surround_aug.io.procedural.traffic`) and returns a validated
:class:`~surround_aug.datatypes.Scene` whose expert (row 0, ``expert_index = 0``) entered on an
entry arm and is observed for the whole scene.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from surround_aug.datatypes import AgentTracks, AgentType, Scene, TrafficLight
from surround_aug.geometry.se2 import wrap_angle
from surround_aug.io.procedural.drivers import DRIVER_STREAM, check_driver_types, draw_driver_types
from surround_aug.io.procedural.maps import (
    EXTRA_KINDS,
    KINDS,
    LANE_WIDTH,
    SPACING,
    TURN_LEFT,
    TURN_STRAIGHT,
    RoadNetwork,
    build_network,
    check_shoulder_width,
)
from surround_aug.io.procedural.situations import (
    SIGNALISED,
    SITUATIONS,
    ExpertPlan,
    PlacedVehicles,
    Situation,
    plan_expert,
    signal_offset,
    situation_vehicles,
)
from surround_aug.io.procedural.traffic import (
    LC_HEADWAY,
    LC_SAFE_DECEL,
    Vehicles,
    light_states,
    pedestrian_plans,
    signal_plan,
    simulate,
)

#: Map variants per kind: (lanes, speed limit m/s) pairs drawn uniformly.
VARIANTS: dict[str, tuple[tuple[int, float], ...]] = {
    "intersection": ((2, 11.1), (2, 13.9), (3, 11.1), (3, 13.9)),
    "tjunction": ((2, 11.1), (2, 13.9)),
    "straight": ((2, 13.9), (2, 16.7), (3, 16.7)),
    "curve": ((2, 13.9), (3, 13.9)),
}
#: Length ranges (m) of cars and trucks/buses, and the length of a bicycle (m).
CAR_LENGTH = (3.9, 5.6)
TRUCK_LENGTH = (8.0, 12.5)
BIKE_LENGTH = 1.8
#: Highest desired speed relative to the limit (the top of the speed-factor range).
MAX_SPEED_FACTOR = 1.1
#: Third seed word of the generator of a scene's situation draws (``[seed, index, SITUATION_STREAM]``), so the
#: scenes of a config without situations are exactly those of before situations existed.
SITUATION_STREAM = 1
#: ... and of whether a signalized scene's lefts are permissive (``ProceduralConfig.permissive_left``).
PERMISSIVE_STREAM = 3
#: The expert starts between these fractions of min(entry-lane length, EXPERT_SPAN) from the border.
EXPERT_START = (0.1, 0.5)
EXPERT_SPAN = 120.0


@dataclass(frozen=True)
class NoiseConfig:
    """Sensor-like noise on the non-expert agents (the paper notes their tracks are noisier than the ego's).

    Attributes:
        position_std: m, Gaussian jitter of each box centre per step.
        heading_std: rad, Gaussian jitter of each heading per step.
        dropout_rate: probability per agent and step that a dropout (``valid = False``) starts.
        dropout_steps: (min, max) length of a dropout, steps.
    """

    position_std: float = 0.0
    heading_std: float = 0.0
    dropout_rate: float = 0.0
    dropout_steps: tuple[int, int] = (1, 5)

    def __post_init__(self) -> None:
        if min(self.position_std, self.heading_std, self.dropout_rate) < 0 or self.dropout_rate > 1:
            raise ValueError(f"noise parameters must be non-negative (dropout_rate <= 1), got {self}")
        if not 1 <= self.dropout_steps[0] <= self.dropout_steps[1]:
            raise ValueError(f"dropout_steps must be 1 <= min <= max, got {self.dropout_steps}")

    @property
    def enabled(self) -> bool:
        return self.position_std > 0 or self.heading_std > 0 or self.dropout_rate > 0

    @classmethod
    def sensor_like(cls) -> NoiseConfig:
        """Typical perception noise: 0.15 m, 0.03 rad, a 1-5 step dropout every ~100 steps."""
        return cls(position_std=0.15, heading_std=0.03, dropout_rate=0.01)


@dataclass(frozen=True)
class ProceduralConfig:
    """What to generate.

    Attributes:
        kinds: map kinds to draw from (:data:`~surround_aug.io.procedural.maps.KINDS`).
        kind_weights: relative frequency of each kind (same length as ``kinds``).
        duration_s: s; 12 s (121 steps) covers a 2 s + 8 s training window with margin; use 17+ s for closed loop.
        dt: s, step length.
        sim_dt: s, how often the vehicles re-decide (IDM, lane changes, arrivals); a multiple of ``dt``.
            States are exact at every ``dt`` step (constant acceleration in between).
        vehicle_gap_m: m, mean free gap between the vehicles placed at the start (exponential above ``s0``).
        arrival_rate: vehicles per second entering each entry lane during the scene.
        turn_weights: relative weights of (straight, left, right) routes.
        lane_change_prob: share of cars that want one lane change during the scene.
        truck_prob: share of vehicles that are trucks/buses (8-12.5 m long).
        bicycle_prob: share of the vehicles on rightmost lanes that are bicycles.
        pedestrian_rate: mean pedestrians per crosswalk and walk phase.
        parked_prob: share of the map's parking spots that hold a parked car.
        green_s, yellow_s, all_red_s, walk_s, clearance_s: s, signal timing (split phasing + pedestrian phase).
        noise: :class:`NoiseConfig`; off by default.
        situations: names of :data:`~surround_aug.io.procedural.situations.SITUATIONS` to build scenes for, one
            drawn per scene by ``situation_weights`` (empty: none, every scene as drawn from the settings above;
            the default, and the embedded default data).
        situation_weights: relative frequency of each situation (empty: equal).
        shoulder_width: m of paved shoulder in the drivable area beyond each carriageway's outer lane and on the
            outside of every intersection connector (a right turn's curb return). 0 (the default) keeps the maps
            every archived result was generated on; the shipped closed-loop splits use 1.0, where the LQR-tracked
            log of a tight right turn otherwise leaves the lanes (``benchmarks/shoulder_effect.py``).
        driver_types: names of :data:`~surround_aug.io.procedural.drivers.DRIVER_TYPES` (cautious, normal,
            aggressive) that cars are drawn from (empty, the default: one set of ranges for every car, as every
            archived result was generated).
        driver_type_weights: relative frequency of each driver type (empty: each type's default share).
        permissive_left: share of the intersection and T-junction scenes whose signal plan has no protected left
            phase: left turns go on the oncoming traffic's green and yield to it (gap acceptance, ``traffic.py``).
            0 (the default) keeps the protected phases of every archived result.
    """

    kinds: tuple[str, ...] = KINDS
    kind_weights: tuple[float, ...] = (0.5, 0.3, 0.2)
    duration_s: float = 12.0
    dt: float = 0.1
    sim_dt: float = 0.4
    vehicle_gap_m: float = 35.0
    arrival_rate: float = 0.08
    turn_weights: tuple[float, float, float] = (0.4, 0.3, 0.3)
    lane_change_prob: float = 0.3
    truck_prob: float = 0.07
    bicycle_prob: float = 0.1
    pedestrian_rate: float = 1.5
    parked_prob: float = 0.3
    green_s: float = 6.0
    yellow_s: float = 3.0
    all_red_s: float = 1.0
    walk_s: float = 6.0
    clearance_s: float = 3.0
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    situations: tuple[str, ...] = ()
    situation_weights: tuple[float, ...] = ()
    shoulder_width: float = 0.0
    driver_types: tuple[str, ...] = ()
    driver_type_weights: tuple[float, ...] = ()
    permissive_left: float = 0.0

    def __post_init__(self) -> None:
        unknown = set(self.kinds) - set(KINDS + EXTRA_KINDS)
        if unknown or not self.kinds:
            raise ValueError(f"kinds must be a non-empty subset of {KINDS + EXTRA_KINDS}, got {self.kinds}")
        if len(self.kind_weights) != len(self.kinds) or min(self.kind_weights) < 0 or sum(self.kind_weights) <= 0:
            raise ValueError(
                f"kind_weights {self.kind_weights} must give one non-negative weight per kind {self.kinds}"
            )
        if not (self.dt > 0 and self.duration_s >= self.dt):
            raise ValueError(f"need dt > 0 and duration_s >= dt, got dt={self.dt}, duration_s={self.duration_s}")
        if self.substeps < 1 or abs(self.substeps * self.dt - self.sim_dt) > 1e-9:
            raise ValueError(f"sim_dt={self.sim_dt} must be a positive integer multiple of dt={self.dt}")
        for name in ("lane_change_prob", "truck_prob", "bicycle_prob", "parked_prob", "permissive_left"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        if self.vehicle_gap_m <= 0 or self.arrival_rate < 0 or self.pedestrian_rate < 0 or min(self.turn_weights) < 0:
            raise ValueError("vehicle_gap_m must be positive; rates and turn weights non-negative")
        check_shoulder_width(self.shoulder_width)
        check_driver_types(self.driver_types, self.driver_type_weights)
        unknown = [name for name in self.situations if name not in SITUATIONS]
        if unknown:
            raise ValueError(f"unknown situations {unknown}; known: {sorted(SITUATIONS)}")
        if self.situation_weights and (
            len(self.situation_weights) != len(self.situations) or min(self.situation_weights) < 0
        ):
            raise ValueError(
                f"situation_weights {self.situation_weights} must give one non-negative weight per situation"
            )
        for name in self.situations:  # the extra kinds (a curved road) serve their situations whatever ``kinds`` is
            if not set(SITUATIONS[name].kinds) & set(self.kinds + EXTRA_KINDS):
                raise ValueError(f"situation {name!r} needs a map kind in {SITUATIONS[name].kinds}, not {self.kinds}")

    @property
    def num_steps(self) -> int:
        return int(round(self.duration_s / self.dt)) + 1

    @property
    def substeps(self) -> int:
        return int(round(self.sim_dt / self.dt))

    def with_kinds(self, kinds: tuple[str, ...]) -> ProceduralConfig:
        """The same config restricted to ``kinds``, keeping their relative weights."""
        weights = dict(zip(self.kinds, self.kind_weights, strict=True))
        return replace(self, kinds=tuple(kinds), kind_weights=tuple(weights.get(k, 1.0) for k in kinds))


def arm_length(kind: str, speed_limit: float, duration_s: float) -> float:
    """Arm (or road) length (m) that keeps the expert on the map for ``duration_s`` at its top speed."""
    reach = MAX_SPEED_FACTOR * speed_limit * duration_s + 10.0
    need = reach / 0.75 if kind in ("straight", "curve") else (reach - 15.0) / 1.5
    return float(max(100.0, 20.0 * math.ceil(need / 20.0)))


def _route_choice(net: RoadNetwork, lane: int, turn_weights, rng, n: int, kind: int = 0) -> np.ndarray | None:
    """``n`` routes through ``lane`` drawn by turn weight; bicycles (kind 2) never turn left and trucks
    (kind 1, whose rigid 8-12.5 m box would sweep the next lane in a tight turn) only go straight.
    None if no route through the lane suits the kind."""
    options = net.routes_with_lane[lane]
    options = options[options >= 0]
    turn = net.route_turn[options]
    w = np.asarray(turn_weights, float)[turn]
    if kind == 1:
        w = w * (turn == TURN_STRAIGHT)
    elif kind == 2:
        w = w * (turn != TURN_LEFT)
    if w.sum() <= 0:
        if kind != 0:
            return None
        w = np.ones(len(options))
    cdf = np.cumsum(w / w.sum())
    return options[np.minimum(np.searchsorted(cdf, rng.random(n), side="right"), len(options) - 1)]


def _vehicle_params(kind: np.ndarray, rng: np.random.Generator) -> dict[str, np.ndarray]:
    """Sizes and IDM parameters for ``kind`` (0 car, 1 truck/bus, 2 bicycle), ``(n,)`` arrays."""
    n = len(kind)
    car, truck, bike = kind == 0, kind == 1, kind == 2
    length = np.where(
        truck,
        rng.uniform(*TRUCK_LENGTH, n),
        np.where(bike, BIKE_LENGTH, np.clip(rng.normal(4.7, 0.35, n), *CAR_LENGTH)),
    )
    width = np.where(truck, 2.5, np.where(bike, 0.7, rng.uniform(1.75, 2.05, n)))
    return {
        "length": length,
        "width": width,
        "speed_factor": np.where(truck, rng.uniform(0.8, 0.95, n), rng.uniform(0.85, MAX_SPEED_FACTOR, n)),
        "speed_cap": np.where(bike, rng.uniform(4.0, 6.5, n), np.inf),
        "lateral_bias": np.where(bike, -(LANE_WIDTH / 2 - 0.6), 0.0),  # bicycles: 0.6 m from the right edge
        "a_max": np.where(car, rng.uniform(1.2, 2.0, n), rng.uniform(0.8, 1.1, n)),
        "b_comf": np.where(car, rng.uniform(1.8, 2.8, n), 1.8),
        "s0": rng.uniform(1.5, 2.5, n),
        "headway": rng.uniform(1.0, 1.8, n),
        "v_init_factor": rng.uniform(0.7, 1.0, n),
        "lc_headway": np.full(n, LC_HEADWAY),
        "lc_safe_decel": np.full(n, LC_SAFE_DECEL),
    }


@dataclass(frozen=True)
class _SituationDraw:
    """A scene's situation with what was drawn for it: the expert's plan and length (m), the vehicles it places,
    and the generator of every further situation draw."""

    situation: Situation
    plan: ExpertPlan
    expert_length: float
    placed: PlacedVehicles
    rng: np.random.Generator


def _place_vehicles(
    net: RoadNetwork,
    config: ProceduralConfig,
    lights0: np.ndarray,
    rng: np.random.Generator,
    drawn: _SituationDraw | None = None,
    driver_rng: np.random.Generator | None = None,
) -> tuple[Vehicles, np.ndarray]:
    """Initial vehicles on every travel lane plus the arrivals at the border. Row 0 is the expert; with a
    situation (``drawn``) the expert starts as planned and the situation's vehicles follow it (rows 1..K), the
    lanes they need kept clear of the others. With ``driver_rng`` (``config.driver_types`` on) every car's IDM
    and lane-change parameters are drawn by driver type before the situation sets its own. Returns the vehicles
    and their kind ``(A,)`` (0 car, 1 truck, 2 bicycle)."""
    lanes = net.map
    if drawn is None:
        weights = np.asarray(config.turn_weights, float)[net.route_turn]
        expert_route = int(rng.choice(net.num_routes, p=weights / weights.sum()))
        first = net.routes[expert_route][0]
        expert_s = rng.uniform(*EXPERT_START) * min(net.lane_length[first], EXPERT_SPAN)
        clear: tuple[tuple[int, float, float], ...] = ()
        gap_m = config.vehicle_gap_m
    else:
        expert_route, expert_s = drawn.plan.route, drawn.plan.s
        first = net.routes[expert_route][0]
        clear = drawn.placed.clear
        gap_m = drawn.situation.vehicle_gap_m or config.vehicle_gap_m
    routes, ss, kinds, arrivals, prev = [expert_route], [expert_s], [0], [0.0], [-1]
    if drawn is not None:  # the situation's vehicles: rows 1..K
        placed = drawn.placed
        routes += placed.route.tolist()
        ss += placed.s.tolist()
        kinds += placed.kind.tolist()
        arrivals += [0.0] * len(placed.route)
        prev += [-1] * len(placed.route)
    merging = np.bincount(lanes.successors[:, 1], minlength=lanes.num_lanes)[lanes.successors[:, 1]] > 1
    merge_lanes = set(lanes.successors[merging, 0].tolist())
    entries = set(net.entry_lanes.tolist())
    # vehicles already inside the intersection, on green connectors: at most one per approach lane
    busy = set()
    green = np.flatnonzero((net.lane_phase >= 0) & (lights0 == TrafficLight.GREEN))
    green = green[~net.connector_yield[green].any(1)]  # never a permissive left already across oncoming traffic
    for src in np.unique(net.approach_lane[green]).tolist():
        if rng.random() < 0.9 and src != first:
            conn = int(rng.choice(green[net.approach_lane[green] == src]))
            r = _route_choice(net, conn, config.turn_weights, rng, 1)
            routes.append(int(r[0]))
            ss.append(float(net.lane_start[r[0], conn] + rng.uniform(3.0, max(3.5, 0.25 * net.lane_length[conn]))))
            kinds.append(0)
            arrivals.append(0.0)
            prev.append(-1)
            busy.add(src)
    for lane in range(lanes.num_lanes):
        if lanes.is_connector[lane] or net.routes_with_lane[lane, 0] < 0:
            continue
        length = net.lane_length[lane]
        top = length - (40.0 if lane in merge_lanes else 9.0 if lane in busy else 3.0)
        bottom = 0.0 if lane in entries else 8.0
        n_max = int(length / 6.0) + 1
        rightmost = net.right_lane[lane] < 0
        draw = rng.random(n_max)
        kind = np.where(draw < config.truck_prob, 1, 0)
        kind = np.where(rightmost & (draw > 1.0 - config.bicycle_prob), 2, kind)
        size = np.where(kind == 1, TRUCK_LENGTH[1], np.where(kind == 2, BIKE_LENGTH, CAR_LENGTH[1]))
        # centre spacing: both half lengths, 2.5 m standstill gap and an exponential free gap
        spacing = (size[1:] + size[:-1]) / 2 + 2.5 + rng.exponential(gap_m, n_max - 1)
        u = top - size[0] / 2 - rng.uniform(0.0, gap_m) - np.concatenate([[0.0], np.cumsum(spacing)])
        keep = u >= bottom + size / 2
        if lane == first:
            keep &= np.abs(u - expert_s) > (size + TRUCK_LENGTH[1]) / 2 + 3.0
        for clear_lane, lo, hi in clear:
            if clear_lane == lane:
                keep &= (u + size / 2 < lo) | (u - size / 2 > hi)
        u, kind, size = u[keep], kind[keep], size[keep]
        for k in (1, 2, 0):
            sel = kind == k
            r = _route_choice(net, lane, config.turn_weights, rng, int(sel.sum()), k) if sel.any() else None
            if r is None and sel.any():  # no suitable route for a truck/bicycle here: make them cars
                kind[sel] = 0
            elif r is not None:
                routes.extend(r.tolist())
                ss.extend((net.lane_start[r, lane] + u[sel]).tolist())
                kinds.extend([k] * int(sel.sum()))
                arrivals.extend([0.0] * int(sel.sum()))
                prev.extend([-1] * int(sel.sum()))
    rate = config.arrival_rate
    if drawn is not None and drawn.situation.arrival_rate is not None:
        rate = drawn.situation.arrival_rate
    for lane in net.entry_lanes.tolist():
        if rate <= 0:
            break
        times = np.cumsum(rng.exponential(1.0 / rate, 8))
        times = times[times < config.duration_s]
        if not len(times):
            continue
        kind = np.zeros(len(times), np.int64)
        r = _route_choice(net, lane, config.turn_weights, rng, len(times))
        straight = net.route_turn[r] == TURN_STRAIGHT
        kind[straight & (rng.random(len(times)) < config.truck_prob)] = 1
        base = len(routes)
        routes.extend(r.tolist())
        ss.extend([0.0] * len(times))
        kinds.extend(kind.tolist())
        arrivals.extend(times.tolist())
        prev.extend([-1] + list(range(base, base + len(times) - 1)))
    route = np.asarray(routes, np.int64)
    kind = np.asarray(kinds, np.int64)
    kind[0] = 0
    p = _vehicle_params(kind, rng)
    if driver_rng is not None:  # cars re-drawn by driver type; trucks, buses and bicycles keep their draws
        _, typed = draw_driver_types(kind == 0, config.driver_types, config.driver_type_weights, driver_rng)
        for name, values in typed.items():
            p[name] = np.where(kind == 0, values, p[name])
    s = np.asarray(ss, float)
    n = len(route)
    if drawn is not None:
        _situation_params(p, drawn, n)
    idx = np.clip((s / SPACING).astype(np.int64), 0, net.points.shape[1] - 1)
    v = np.minimum(
        p["speed_factor"] * net.speed_limit[route, idx], np.minimum(net.curve_speed[route, idx], p["speed_cap"])
    )
    v = v * p["v_init_factor"]
    # slow enough to stop comfortably behind the next vehicle on the same lane, or at a red/yellow stop line
    lane = net.sample_lane[route, idx]
    u = s - net.lane_start[route, lane]
    same = (lane[:, None] == lane[None]) & (u[None] > u[:, None])
    gap = np.where(same, u[None] - u[:, None] - (p["length"][:, None] + p["length"][None]) / 2, np.inf).min(1)
    has_sig = net.signal_lane[route] >= 0
    to_stop = net.stop_s[route] - s - p["length"] / 2
    red = has_sig & (lights0[np.maximum(net.signal_lane[route], 0)] != TrafficLight.GREEN) & (to_stop > 0)
    gap = np.minimum(gap, np.where(red, to_stop, np.inf))
    v = np.minimum(v, np.sqrt(2.0 * 2.0 * np.maximum(gap - p["s0"], 0.0)))
    if drawn is not None:  # as the situation placed them (a lead and its follower start at the same speed)
        k = len(drawn.placed.route)
        v[1 : 1 + k] = drawn.placed.v
        if drawn.plan.v is not None:
            v[0] = drawn.plan.v
    arrival = np.asarray(arrivals, float)
    is_car = kind == 0
    wants = is_car & (rng.random(n) < config.lane_change_prob)
    lc_time = np.where(wants, rng.uniform(-3.0, config.duration_s, n), np.inf)
    lc_left = rng.random(n) < 0.5
    if drawn is not None:
        k = len(drawn.placed.route)
        lc_time[1 : 1 + k] = drawn.placed.lc_time  # a lead or a queue stays in its lane; a cut-in changes
        lc_left[1 : 1 + k] = drawn.placed.lc_left
        lc_time[0] = np.inf
        if drawn.situation.expert_lane_change:
            lc_time[0] = drawn.rng.uniform(*drawn.situation.lane_change_time)
            left, right = net.left_lane[first] >= 0, net.right_lane[first] >= 0
            lc_left[0] = bool(left and (not right or drawn.rng.random() < 0.5))
    veh = Vehicles(
        route=route,
        s=s,
        v=np.where(arrival > 0, 0.0, v),
        length=p["length"],
        width=p["width"],
        speed_factor=p["speed_factor"],
        speed_cap=p["speed_cap"],
        lateral_bias=p["lateral_bias"],
        a_max=p["a_max"],
        b_comf=p["b_comf"],
        s0=p["s0"],
        headway=p["headway"],
        arrival=arrival,
        queue_prev=np.asarray(prev, np.int64),
        lc_time=lc_time,
        lc_left=lc_left,
        lc_pick=rng.random(n),
        lc_duration=rng.uniform(3.0, 5.0, n),
        lc_headway=p["lc_headway"],
        lc_safe_decel=p["lc_safe_decel"],
    )
    return veh, kind


def _situation_params(p: dict[str, np.ndarray], drawn: _SituationDraw, n: int) -> None:
    """Set, in place, what the situation fixes of the vehicle parameters ``p`` (``(n,)`` arrays): the expert's
    length, its placed vehicles' lengths, widths and desired speeds, and every vehicle's headway and desired speed
    factor where the situation draws them."""
    placed, situation, rng = drawn.placed, drawn.situation, drawn.rng
    k = len(placed.route)
    p["length"][0] = drawn.expert_length
    rows = slice(1, 1 + k)
    p["length"][rows] = placed.length
    p["width"][rows] = np.where(placed.kind == 1, 2.5, p["width"][rows])
    p["width"][rows] = np.where(np.isnan(placed.width), p["width"][rows], placed.width)
    p["lateral_bias"][rows] = np.where(placed.lateral != 0.0, placed.lateral, p["lateral_bias"][rows])
    p["speed_cap"][rows] = placed.speed_cap
    if situation.headway is not None:
        p["headway"][:] = rng.uniform(*situation.headway, n)
    if situation.expert_headway is not None:
        p["headway"][0] = rng.uniform(*situation.expert_headway)
    if situation.speed_factor is not None:
        p["speed_factor"][:] = rng.uniform(*situation.speed_factor, n)
        p["v_init_factor"][:] = 1.0
    if situation.lead is not None:  # the expert keeps up with its lead, whatever its own desired speed
        p["speed_factor"][0] = max(p["speed_factor"][0], 1.0)
    if drawn.plan.v is not None:
        p["v_init_factor"][0] = 1.0
    if situation.queue is not None:  # queued no closer than its standstill gap: it does not creep up
        p["s0"][0] = min(p["s0"][0], situation.queue.gap[0] - 0.2)


def _poses_from_sim(net: RoadNetwork, route, s, lateral, rate, v):
    """Box centres ``(A, T, 2)``, headings ``(A, T)`` and velocities ``(A, T, 2)`` from route coordinates."""
    f = s / SPACING
    i0 = np.clip(np.floor(f).astype(np.int64), 0, net.points.shape[1] - 2)
    frac = np.clip(f - i0, 0.0, 1.0)[..., None]
    p = net.points[route, i0] * (1 - frac) + net.points[route, i0 + 1] * frac
    h0 = net.heading[route, i0]
    turn = wrap_angle(net.heading[route, i0 + 1] - h0)
    h = h0 + turn * frac[..., 0]
    tangent = np.stack([np.cos(h), np.sin(h)], -1)
    normal = np.stack([-tangent[..., 1], tangent[..., 0]], -1)
    position = p + normal * lateral[..., None]
    # a path offset by `lateral` from the route is (1 - curvature * lateral) times as long
    along = v * (1.0 - turn / SPACING * lateral)
    velocity = tangent * along[..., None] + normal * rate[..., None]
    heading = wrap_angle(h + np.arctan2(rate, np.maximum(along, 1.0)))
    return position, heading, velocity


def _expert_route(net: RoadNetwork, route: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Lanes the expert drives through, in order, continued to the end of its final route."""
    idx = np.clip((s / SPACING).astype(np.int64), 0, net.points.shape[1] - 1)
    visited = net.sample_lane[route, idx]
    keep = np.concatenate([[True], visited[1:] != visited[:-1]])
    lanes = list(dict.fromkeys(visited[keep].tolist()))
    final = net.routes[int(route[-1])]
    lanes += [ln for ln in final[final.index(lanes[-1]) + 1 :] if ln not in lanes]
    return np.asarray(lanes, np.int64)


def _apply_noise(tracks: AgentTracks, noise: NoiseConfig, rng: np.random.Generator) -> AgentTracks:
    """Jitter and dropouts on every row but 0 (the expert)."""
    a, t = tracks.valid.shape
    others = np.zeros((a, t), bool)
    others[1:] = True
    position = tracks.position + rng.normal(0.0, noise.position_std, (a, t, 2)) * others[..., None]
    heading = wrap_angle(tracks.heading + rng.normal(0.0, noise.heading_std, (a, t)) * others)
    starts = (rng.random((a, t)) < noise.dropout_rate) & others
    lengths = rng.integers(noise.dropout_steps[0], noise.dropout_steps[1] + 1, (a, t))
    # a step is dropped if a dropout started within the last `length` steps (vectorized over lags)
    dropped = np.zeros((a, t), bool)
    for lag in range(noise.dropout_steps[1]):
        hit = starts[:, : t - lag] & (lengths[:, : t - lag] > lag)
        dropped[:, lag:] |= hit
    return tracks.replace(position=position, heading=heading, valid=tracks.valid & ~dropped)


def generate_scene(seed: int, index: int, config: ProceduralConfig | None = None) -> Scene:
    """Scene ``index`` of the stream ``seed``: a pure function of ``(seed, index, config)``.

    The scene id is ``procedural-<kind>-s<seed>-i<index>``; the expert is row 0."""
    config = config or ProceduralConfig()
    rng = np.random.default_rng([int(seed), int(index)])
    situation, srng = None, None
    kinds, weights = config.kinds, config.kind_weights
    if config.situations:
        srng = np.random.default_rng([int(seed), int(index), SITUATION_STREAM])
        sw = np.asarray(config.situation_weights or [1.0] * len(config.situations), float)
        situation = SITUATIONS[config.situations[int(srng.choice(len(sw), p=sw / sw.sum()))]]
        given = dict(zip(config.kinds, config.kind_weights, strict=True))
        pairs = [(k, given.get(k, 1.0)) for k in situation.kinds if k in given or k in EXTRA_KINDS]
        kinds, weights = tuple(k for k, _ in pairs), tuple(w if w > 0 else 1.0 for _, w in pairs)
    w = np.asarray(weights, float)
    kind = kinds[int(rng.choice(len(kinds), p=w / w.sum()))]
    variants = VARIANTS[kind]
    if situation is not None and situation.lanes is not None:
        limits = sorted({limit for _, limit in variants})
        variants = tuple((n, limit) for n in situation.lanes for limit in limits)
    lanes_n, limit = variants[int(rng.integers(len(variants)))]
    permissive = kind in SIGNALISED and (
        (situation is not None and situation.permissive_left)
        or (
            config.permissive_left > 0.0
            and np.random.default_rng([int(seed), int(index), PERMISSIVE_STREAM]).random() < config.permissive_left
        )
    )
    net = build_network(
        kind, lanes_n, limit, arm_length(kind, limit, config.duration_s), config.shoulder_width, permissive
    )
    drawn = _draw_situation(net, situation, srng) if situation is not None else None
    t_num, dt = config.num_steps, config.dt
    times = np.arange(t_num) * dt
    lights = np.full((net.map.num_lanes, t_num), TrafficLight.UNKNOWN, np.int8)
    timing = {
        "green": situation.green_s if situation is not None and situation.green_s is not None else config.green_s,
        "yellow": config.yellow_s,
        "all_red": config.all_red_s,
        "walk": config.walk_s,
        "clearance": config.clearance_s,
    }
    if net.num_phases:
        cycle, _ = signal_plan(net.num_phases, **timing)
        offset = rng.uniform(0.0, cycle)
        if drawn is not None:
            offset = _situation_offset(net, drawn, timing, offset)
        states, _ = light_states(times, net.num_phases, offset, **timing)
        conn = np.flatnonzero(net.lane_phase >= 0)
        lights[conn] = states[net.lane_phase[conn]]
        # an approach lane shows the most permissive light of its connectors (GREEN < YELLOW < RED)
        lights[np.unique(net.approach_lane[conn])] = TrafficLight.RED
        np.minimum.at(lights, net.approach_lane[conn], lights[conn])
        walk_start = net.num_phases * (config.green_s + config.yellow_s + config.all_red_s)
        k = np.arange(math.floor((-30.0 + offset - walk_start) / cycle), math.ceil((times[-1] + offset) / cycle) + 1)
        begin = walk_start - offset + k * cycle
        rate = config.pedestrian_rate
        if drawn is not None and drawn.situation.pedestrian_rate is not None:
            rate = drawn.situation.pedestrian_rate
        peds = pedestrian_plans(net, times, np.stack([begin, begin + config.walk_s], -1), rate, rng)
    else:
        peds = pedestrian_plans(net, times, np.zeros((0, 2)), 0.0, rng)
    driver_rng = np.random.default_rng([int(seed), int(index), DRIVER_STREAM]) if config.driver_types else None
    veh, vkind = _place_vehicles(net, config, lights[:, 0], rng, drawn, driver_rng)
    sim = simulate(net, veh, lights, peds, dt, t_num, config.substeps)
    seen = sim.valid.any(1)
    seen[0] = True
    rows = np.flatnonzero(seen)
    position, heading, velocity = _poses_from_sim(
        net, sim.route[rows], sim.s[rows], sim.lateral[rows], sim.lateral_rate[rows], sim.v[rows]
    )
    vsize = np.broadcast_to(np.stack([veh.length[rows], veh.width[rows]], -1)[:, None], (len(rows), t_num, 2))
    vtype = np.where(vkind[rows] == 2, AgentType.BICYCLE, AgentType.VEHICLE)
    spots = net.parking[rng.random(len(net.parking)) < config.parked_prob]
    n_park = len(spots)
    park_size = np.stack([np.clip(rng.normal(4.6, 0.3, n_park), 3.9, 5.4), rng.uniform(1.75, 2.0, n_park)], -1)
    n_ped = len(peds.crosswalk)
    tracks = AgentTracks(
        position=np.concatenate([position, np.broadcast_to(spots[:, None, :2], (n_park, t_num, 2)), peds.position]),
        heading=np.concatenate([heading, np.broadcast_to(spots[:, None, 2], (n_park, t_num)), peds.heading]),
        velocity=np.concatenate([velocity, np.zeros((n_park, t_num, 2)), peds.velocity]),
        size=np.concatenate(
            [vsize, np.broadcast_to(park_size[:, None], (n_park, t_num, 2)), np.full((n_ped, t_num, 2), 0.6)]
        ),
        valid=np.concatenate([sim.valid[rows], np.ones((n_park, t_num), bool), peds.valid]),
        agent_type=np.concatenate(
            [vtype, np.full(n_park, AgentType.VEHICLE), np.full(n_ped, AgentType.PEDESTRIAN)]
        ).astype(np.int8),
        track_id=np.asarray(
            [f"veh{i}" for i in rows] + [f"parked{i}" for i in range(n_park)] + [f"ped{i}" for i in range(n_ped)]
        ),
    )
    tracks = tracks.replace(heading=wrap_angle(tracks.heading))
    if config.noise.enabled:
        tracks = _apply_noise(tracks, config.noise, rng)
    return Scene(
        scene_id=f"procedural-{kind}-s{seed}-i{index}",
        source="procedural",
        dt=dt,
        timestamps=times,
        tracks=tracks,
        map=net.map,
        traffic_lights=lights,
        expert_index=0,
        route_lanes=_expert_route(net, sim.route[0], sim.s[0]),
        tags=(kind, f"lanes{lanes_n}", f"limit{limit:g}")
        + ((f"situation:{situation.name}",) if situation else ())
        + ((f"shoulder:{config.shoulder_width:g}",) if config.shoulder_width > 0 else ())
        + (("lefts:permissive",) if permissive else ()),
    )


def _draw_situation(net: RoadNetwork, situation: Situation, rng: np.random.Generator) -> _SituationDraw:
    """The expert's plan and the situation's vehicles on ``net`` (an error naming the situation when the map
    has no route for it: the kinds of :data:`SITUATIONS` guarantee one)."""
    expert_length = float(rng.uniform(4.5, 5.0))
    plan = plan_expert(net, situation, expert_length, rng)
    if plan is None:
        raise ValueError(f"situation {situation.name!r}: no expert route on this {net.kind} map")
    plan, placed = situation_vehicles(net, situation, plan, expert_length, rng)
    return _SituationDraw(situation, plan, expert_length, placed, rng)


def _situation_offset(net: RoadNetwork, drawn: _SituationDraw, timing: dict[str, float], drawn_offset: float) -> float:
    """The signal-cycle offset (s) the situation needs: green at the expert's stop line from 1 s before its
    arrival to 2 s after, or red over the first 10 s for a queue (with the walk phase over ``situation.walk`` when
    set); ``drawn_offset`` when it needs neither."""
    situation, plan = drawn.situation, drawn.plan
    if situation.queue is not None:
        state, at = TrafficLight.RED, (0.0, 10.0)
    elif situation.light is not None and plan.arrival is not None:
        state = TrafficLight.GREEN if situation.light == "green" else TrafficLight.RED
        at = (max(plan.arrival - 1.0, 0.0), plan.arrival + 2.0)
    else:
        return drawn_offset
    offset = signal_offset(net, plan.route, state, at, timing, drawn.rng, walk=situation.walk)
    if offset is None:
        raise ValueError(
            f"situation {situation.name!r}: no signal offset gives {state.name} over {at} s (walk over "
            f"{situation.walk} s) with timing {timing}"
        )
    return offset


def parked_rows(scene: Scene) -> np.ndarray:
    """Rows ``(K,)`` of the parked vehicles of a generated scene (track ids ``parked*``)."""
    return np.flatnonzero(np.char.startswith(scene.tracks.track_id.astype(str), "parked"))


def generate_scenes(n: int, seed: int, config: ProceduralConfig | None = None) -> Iterator[Scene]:
    """Stream scenes ``0 .. n - 1`` of ``seed``."""
    for index in range(n):
        yield generate_scene(seed, index, config)


def _cache_chunk(args) -> list[Path]:
    from surround_aug.io.scene_cache import write_scene

    folder, seed, indices, config = args
    return [write_scene(generate_scene(seed, i, config), folder) for i in indices]


#: Scenes per task of :func:`cache_scenes` (a progress step, and the unit spread over worker processes).
_CHUNK = 16


def cache_scenes(
    folder: str | Path,
    n: int,
    seed: int,
    config: ProceduralConfig | None = None,
    workers: int = 1,
    indices: Sequence[int] | None = None,
    progress: bool | None = False,
) -> list[Path]:
    """Generate scenes ``0 .. n - 1`` of ``seed`` (or just ``indices``, when given) and write them to
    ``folder/<scene_id>.scene.npz``, with the folder's ``generator.json`` (:mod:`surround_aug.io.procedural.manifest`:
    what regenerates it).

    ``workers > 1`` spreads chunks of 16 indices over processes; the files are the same either way. ``progress``:
    a tqdm bar on stderr (None: only on a terminal). Returns the paths in index order."""
    from tqdm import tqdm

    from surround_aug.io.procedural.manifest import manifest, write_manifest

    folder = Path(folder)
    config = config or ProceduralConfig()
    order = [int(i) for i in (range(n) if indices is None else indices)]
    if len(set(order)) != len(order) or min(order, default=0) < 0:
        raise ValueError(f"scene indices must be distinct and >= 0, got {order[:10]}{'...' if len(order) > 10 else ''}")
    folder.mkdir(parents=True, exist_ok=True)
    tasks = [(folder, seed, order[i : i + _CHUNK], config) for i in range(0, len(order), _CHUNK)]
    paths: list[Path] = []
    disable = None if progress is None else not progress
    with tqdm(total=len(order), desc="generate", unit="scene", disable=disable) as bar:
        if workers <= 1:
            done = map(_cache_chunk, tasks)
        else:
            pool = ProcessPoolExecutor(workers)
            done = pool.map(_cache_chunk, tasks)  # in order
        try:
            for written in done:
                paths += written
                bar.update(len(written))
        finally:
            if workers > 1:
                pool.shutdown()
    write_manifest(folder, manifest(seed, order, config))
    return paths
