"""Situations: what a generated scene is built to show, so that every nuPlan scenario type the tagger knows
(:data:`planners.scenarios.tagger.SCENARIO_TYPES`) is generated, not left to chance.

A :class:`Situation` fixes the expert's route and where it starts (:func:`plan_expert`), the signal timing it
meets (:func:`signal_offset`), and the vehicles placed around it (:func:`situation_vehicles`): a lead, a truck,
queues at a red light, dense traffic, a cut-in. The rest of the scene (other lanes, arrivals, pedestrians, parked
cars) is generated as without one. Each situation is named after the nuPlan type it is built for (``cut_in``: after
the event it stages); the tagger decides which types a scene shows (a scene built for one type often shows others
too: a queue is also low speed).

Not generated: ``on_pickup_dropoff`` (nuPlan tags it from map pickup / drop-off zones, which the procedural maps do
not have); see docs/procedural.md. ``high_lateral_acceleration`` uses the ``curve`` map kind (an S-bend), which only
its situation draws.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surround_aug.datatypes import TrafficLight
from surround_aug.io.procedural.maps import (
    CURVE_RADIUS,
    LANE_WIDTH,
    SPACING,
    TURN_LEFT,
    TURN_RIGHT,
    TURN_STRAIGHT,
    RoadNetwork,
)
from surround_aug.io.procedural.traffic import light_states


@dataclass(frozen=True)
class Lead:
    """A vehicle placed ahead of the expert on its route.

    Attributes:
        gap: (min, max) m, bumper-to-bumper gap to the expert at the start.
        speed: (min, max) m/s, its desired speed (it drives at it from the start; the expert starts at it too).
        length: (min, max) m, its length (a truck or bus when above 8 m).
    """

    gap: tuple[float, float]
    speed: tuple[float, float]
    length: tuple[float, float] = (4.3, 5.1)


@dataclass(frozen=True)
class Queue:
    """Stopped vehicles at the red stop line of the expert's approach, on its lane and every same-direction lane.

    Attributes:
        length: (min, max) vehicles per lane.
        gap: (min, max) m, bumper-to-bumper gap between queued vehicles.
        expert_position: (min, max) 0-based place of the expert in its lane's queue, stopped (None: the expert
            approaches the queue from behind at ``approach_speed``).
        approach_speed: (min, max) m/s, the expert's speed when it approaches.
    """

    length: tuple[int, int]
    gap: tuple[float, float] = (2.0, 3.0)
    expert_position: tuple[int, int] | None = None
    approach_speed: tuple[float, float] = (6.0, 9.0)


@dataclass(frozen=True)
class Blocker:
    """A stopped vehicle ahead of the expert at the curb side of its lane, partly in the lane (a double-parked car
    or a delivery van): what is left of the lane is narrower than a car, so the expert changes lane past it, and
    the traffic behind it in that lane queues until a lane change lets it by.

    Attributes:
        gap: (min, max) m, from the expert's front bumper to the blocker's rear at the start.
        into_lane: (min, max) m of the lane's width the blocker covers, from the lane's right edge.
        length: (min, max) m. width: m.
    """

    gap: tuple[float, float] = (60.0, 85.0)
    into_lane: tuple[float, float] = (1.6, 2.1)
    length: tuple[float, float] = (4.6, 6.5)
    width: float = 2.0


@dataclass(frozen=True)
class Situation:
    """What one generated scene is built to show.

    Attributes:
        name: the nuPlan scenario type it is built for.
        kinds: map kinds it can use (:data:`~surround_aug.io.procedural.maps.KINDS`).
        turn: the expert's route turn (``TURN_*``), None for any.
        arrive: (min, max) s, the expert reaches its stop line this long after the start at its initial speed
            (None: it starts where it would without a situation).
        enter_curve: (min, max) s, the expert enters its route's first curve this long after the start, at the
            curve speed (None: no such placement).
        light: the expert's signal at that arrival (``"green"``, ``"red"``; None: as drawn).
        walk: (start, end) s, the pedestrian walk phase is on over this interval (None: as drawn).
        pedestrian_rate: mean pedestrians per crosswalk and walk phase (None: the config's).
        lead: a vehicle ahead of the expert (:class:`Lead`), or None.
        cut_in: a vehicle in a neighbour lane, ahead of the expert (``gap``: its rear bumper to the expert's front,
            m; ``speed``: its speed / the expert's), that changes into the expert's lane ``cut_in_time`` s after the
            start (when the gap passes the lane-change safety test), or None.
        queue: queues at a red light on the expert's approach (:class:`Queue`), or None (implies ``light="red"``).
        vehicle_gap_m: m, mean free gap of the vehicles placed at the start (None: the config's).
        headway: (min, max) s, the IDM time headway of every vehicle (None: as drawn).
        expert_headway: (min, max) s, the expert's (None: as the others').
        speed_factor: (min, max), every vehicle's desired speed / limit (None: as drawn).
        expert_lane_change: the expert wants a lane change, ``lane_change_time`` s after the start (both neighbour
            lanes are kept clear from 20 m behind it to 30 m ahead at the start: a gap to change into).
        lane_change_time: (min, max) s; the default 2-5 s falls inside the scenario window (from 2 s).
        clear_ahead: m of the expert's lane kept clear ahead of it at the start.
        permissive_left: the map's signal plan has no protected left phase (the expert's left turn, if any, yields
            to the oncoming traffic on a shared green).
        arrival_rate: vehicles per second entering each entry lane (None: the config's).
        green_s: s of green per phase (None: the config's).
        blocker: a stopped vehicle partly blocking the expert's lane ahead (:class:`Blocker`; the expert starts in
            a rightmost lane with a left neighbour), or None.
        lanes: lanes per direction the map has (None: any of the kind's variants; else these, at the kind's limits).
    """

    name: str
    kinds: tuple[str, ...]
    turn: int | None = None
    arrive: tuple[float, float] | None = None
    enter_curve: tuple[float, float] | None = None
    light: str | None = None
    walk: tuple[float, float] | None = None
    pedestrian_rate: float | None = None
    lead: Lead | None = None
    cut_in: Lead | None = None
    cut_in_time: tuple[float, float] = (0.5, 2.0)
    queue: Queue | None = None
    vehicle_gap_m: float | None = None
    headway: tuple[float, float] | None = None
    expert_headway: tuple[float, float] | None = None
    speed_factor: tuple[float, float] | None = None
    expert_lane_change: bool = False
    lane_change_time: tuple[float, float] = (2.0, 5.0)
    clear_ahead: float = 0.0
    lanes: tuple[int, ...] | None = None
    blocker: Blocker | None = None
    permissive_left: bool = False
    arrival_rate: float | None = None
    green_s: float | None = None


SIGNALISED = ("intersection", "tjunction")
#: One situation per generated nuPlan type (tuned so that the tagger finds the type in most scenes built for it,
#: tests/procedural/test_situations.py).
SITUATIONS: dict[str, Situation] = {
    s.name: s
    for s in (
        Situation("starting_left_turn", SIGNALISED, turn=TURN_LEFT, arrive=(1.0, 3.0), light="green"),
        Situation("starting_right_turn", SIGNALISED, turn=TURN_RIGHT, arrive=(1.0, 3.0), light="green"),
        # a left turn on the oncoming traffic's green, through a stream of it (tagged starting_left_turn)
        Situation(
            "unprotected_left_turn",
            SIGNALISED,
            turn=TURN_LEFT,
            arrive=(1.0, 3.0),
            light="green",
            permissive_left=True,
            vehicle_gap_m=15.0,
            arrival_rate=0.3,
            clear_ahead=80.0,
        ),
        Situation(
            "starting_straight_traffic_light_intersection_traversal",
            ("intersection",),
            turn=TURN_STRAIGHT,
            arrive=(1.0, 4.0),
            light="green",
        ),
        Situation(
            "following_lane_with_lead",
            ("straight",),
            lead=Lead(gap=(4.0, 6.5), speed=(4.5, 6.5)),
            expert_headway=(0.6, 0.9),
        ),
        Situation(
            "behind_long_vehicle",
            ("straight",),
            lead=Lead(gap=(4.0, 8.0), speed=(3.0, 6.0), length=(10.0, 18.0)),
            expert_headway=(0.8, 1.2),
        ),
        Situation("stopping_with_lead", ("intersection",), turn=TURN_STRAIGHT, queue=Queue(length=(2, 5))),
        Situation(
            "stationary_in_traffic",
            ("intersection",),
            turn=TURN_STRAIGHT,
            queue=Queue(length=(6, 9), expert_position=(2, 4)),
            lanes=(3,),
        ),
        Situation(
            "waiting_for_pedestrian_to_cross",
            ("intersection",),
            turn=TURN_STRAIGHT,
            queue=Queue(length=(1, 1), expert_position=(0, 0)),
            walk=(3.5, 6.5),
            pedestrian_rate=6.0,
            lanes=(3,),
        ),
        Situation("low_magnitude_speed", ("straight",), lead=Lead(gap=(2.5, 4.0), speed=(0.6, 1.0))),
        Situation(
            "near_multiple_vehicles",
            ("straight",),
            vehicle_gap_m=6.0,
            headway=(0.5, 0.7),
            speed_factor=(0.6, 0.7),
            lanes=(4,),
        ),
        Situation("high_lateral_acceleration", ("curve",), enter_curve=(3.5, 4.5), clear_ahead=200.0),
        Situation("changing_lane", ("straight",), expert_lane_change=True),
        # not a nuPlan type: an event that makes following hard (tagged as the types the scene shows)
        Situation(
            "cut_in",
            ("straight",),
            cut_in=Lead(gap=(10.0, 16.0), speed=(0.9, 1.0)),
            speed_factor=(0.6, 0.8),
        ),
        Situation("high_magnitude_speed", ("straight",), speed_factor=(0.95, 1.1), clear_ahead=100.0),
        # not a nuPlan type: a hazard (a stopped vehicle partly in the lane) that the expert changes lane around
        # (it decides early, 0.5-1 s: a lane change still follows its leader on the lane it leaves, so one decided
        # late would stop behind the blocker half-way across)
        Situation(
            "blocked_lane", ("straight",), blocker=Blocker(), expert_lane_change=True, lane_change_time=(0.5, 1.0)
        ),
    )
}


@dataclass(frozen=True)
class ExpertPlan:
    """Where the expert starts: route index, arc length ``s`` (m, box centre) and speed ``v`` (m/s; None: as
    drawn), and ``arrival`` (s) at its stop line (None when the situation has no arrival)."""

    route: int
    s: float
    v: float | None
    arrival: float | None


def situation_routes(net: RoadNetwork, situation: Situation) -> np.ndarray:
    """Route indices ``(K,)`` the expert may take: the situation's turn, a stop line where it needs one, a lane
    neighbour where it changes lane, neighbours on both sides inside a queue, straight on behind a lead or a
    queue."""
    ok = np.ones(net.num_routes, bool)
    if situation.turn is not None:
        ok &= net.route_turn == situation.turn
    if situation.arrive is not None or situation.queue is not None:
        ok &= np.isfinite(net.stop_s) & (net.signal_lane >= 0)
    first = np.asarray([r[0] for r in net.routes])
    if situation.expert_lane_change or situation.cut_in is not None:
        ok &= (net.left_lane[first] >= 0) | (net.right_lane[first] >= 0)
    if situation.blocker is not None:  # at the right curb, with a lane to pass in on the left
        ok &= (net.left_lane[first] >= 0) & (net.right_lane[first] < 0)
    if situation.queue is not None and situation.queue.expert_position is not None:
        ok &= (net.left_lane[first] >= 0) & (net.right_lane[first] >= 0)  # queued on both sides
    if situation.lead is not None or situation.queue is not None:
        ok &= net.route_turn == TURN_STRAIGHT
    return np.flatnonzero(ok)


def plan_expert(
    net: RoadNetwork, situation: Situation, expert_length: float, rng: np.random.Generator
) -> ExpertPlan | None:
    """The expert's route, start and speed for ``situation`` on ``net`` (None if no route suits it)."""
    routes = situation_routes(net, situation)
    if not len(routes):
        return None
    route = int(rng.choice(routes))
    first = net.routes[route][0]
    limit = float(net.speed_limit[route, 0])
    if situation.queue is not None:
        return ExpertPlan(route, float(net.stop_s[route]), 0.0, 0.0)  # placed in the queue by situation_vehicles
    if situation.arrive is not None:
        v = limit * rng.uniform(0.8, 1.0)
        arrival = rng.uniform(*situation.arrive)
        s = float(net.stop_s[route]) - expert_length / 2 - v * arrival
        # no faster than the route's curve speed there (it already slows for the turn ahead at CURVE_DECEL): a
        # turn entered at the limit is left at braking the sim cannot follow smoothly, nor a tracker
        for _ in range(2):
            index = int(np.clip(max(s, expert_length) / SPACING, 0, net.points.shape[1] - 1))
            v = min(v, float(net.curve_speed[route, index]))
            s = float(net.stop_s[route]) - expert_length / 2 - v * arrival
        return ExpertPlan(route, max(s, expert_length), v, arrival)
    if situation.enter_curve is not None:
        curvature = np.abs(np.gradient(np.unwrap(net.heading[route]), SPACING))
        bend = np.flatnonzero(curvature > 0.5 / CURVE_RADIUS)
        if not len(bend):
            return None
        v = float(net.curve_speed[route, bend[0]]) * rng.uniform(0.95, 1.0)
        s = bend[0] * SPACING - v * rng.uniform(*situation.enter_curve)
        return ExpertPlan(route, max(s, expert_length), v, None)
    s = rng.uniform(0.1, 0.3) * min(float(net.lane_length[first]), 120.0)
    v = rng.uniform(*situation.lead.speed) if situation.lead is not None else None
    if situation.cut_in is not None or situation.blocker is not None:
        v = limit * rng.uniform(0.6, 0.8)
    return ExpertPlan(route, s, v, None)


def signal_offset(
    net: RoadNetwork,
    route: int,
    state: TrafficLight,
    at: tuple[float, float],
    timing: dict[str, float],
    rng: np.random.Generator,
    num: int = 256,
    walk: tuple[float, float] | None = None,
) -> float | None:
    """A signal-cycle offset (s) under which the light of ``route``'s stop line is ``state`` over the whole
    interval ``at`` (s), and the pedestrian walk phase on over ``walk`` (s) when given, drawn uniformly among ``num``
    evenly spaced offsets; None if none is."""
    cycle = net.num_phases * (timing["green"] + timing["yellow"] + timing["all_red"])
    cycle += timing["walk"] + timing["clearance"]
    phase = int(net.lane_phase[net.signal_lane[route]])
    offsets = np.arange(num) * (cycle / num)
    # every offset at once: the cycle shifted by an offset is the unshifted one at shifted times
    times = (offsets[:, None] + np.linspace(at[0], at[1], 9)[None]).ravel()
    states, _ = light_states(times, net.num_phases, 0.0, **timing)
    ok = (states[phase].reshape(num, -1) == state).all(1)
    if walk is not None:
        walk_times = (offsets[:, None] + np.linspace(walk[0], walk[1], 9)[None]).ravel()
        _, walking = light_states(walk_times, net.num_phases, 0.0, **timing)
        ok &= walking.reshape(num, -1).all(1)
    good = np.flatnonzero(ok)
    return float(offsets[rng.choice(good)]) if len(good) else None


@dataclass(frozen=True)
class PlacedVehicles:
    """Vehicles a situation puts on the map: ``(K,)`` arrays of route, arc length ``s`` (m, box centre), speed
    ``v`` (m/s), length (m), desired speed ``speed_cap`` (m/s; inf: the limit's; 0: it stays stopped), kind (0 car,
    1 truck), when each wants a lane change ``lc_time`` (s; inf: never) and to which side ``lc_left``, its
    ``lateral`` offset from the lane centre (m, positive left) and ``width`` (m; NaN: as drawn), and the ``clear``
    arcs ``(lane, lo, hi)`` (m along the lane) where no other vehicle is placed at the start."""

    route: np.ndarray
    s: np.ndarray
    v: np.ndarray
    length: np.ndarray
    speed_cap: np.ndarray
    kind: np.ndarray
    lc_time: np.ndarray
    lc_left: np.ndarray
    lateral: np.ndarray
    width: np.ndarray
    clear: tuple[tuple[int, float, float], ...]


def _lane_routes(net: RoadNetwork, lane: int) -> np.ndarray:
    """Straight routes through ``lane`` (any route if none is straight)."""
    options = net.routes_with_lane[lane]
    options = options[options >= 0]
    straight = options[net.route_turn[options] == TURN_STRAIGHT]
    return straight if len(straight) else options


def situation_vehicles(
    net: RoadNetwork, situation: Situation, plan: ExpertPlan, expert_length: float, rng: np.random.Generator
) -> tuple[ExpertPlan, PlacedVehicles]:
    """The vehicles ``situation`` places around the expert, and the expert's plan updated (its place in a queue)."""
    first = net.routes[plan.route][0]
    rows: list[tuple[int, float, float, float, float, int]] = []
    clear: list[tuple[int, float, float]] = []
    lc: list[tuple[int, float, bool]] = []  # (row, when it wants to change lane (s), toward the left)
    side_of: dict[int, tuple[float, float]] = {}  # row -> (lateral offset m, width m) where not as drawn
    start = float(net.lane_start[plan.route, first])
    u = plan.s - start  # the expert's place along its first lane, m
    if situation.clear_ahead > 0:
        clear.append((first, u - 10.0, u + situation.clear_ahead))
    if situation.expert_lane_change:
        clear += [
            (int(side[first]), u - 20.0, u + 30.0) for side in (net.left_lane, net.right_lane) if side[first] >= 0
        ]
    if situation.lead is not None:
        lead = situation.lead
        length = rng.uniform(*lead.length)
        gap = rng.uniform(*lead.gap)
        s = plan.s + expert_length / 2 + gap + length / 2
        speed = float(plan.v if plan.v is not None else rng.uniform(*lead.speed))
        rows.append((plan.route, s, speed, length, speed, 1 if length > 8.0 else 0))
        clear.append((first, plan.s - start - 20.0, s - start + length / 2 + 30.0))
    if situation.queue is not None:
        queue = situation.queue
        lanes = [first]
        for side in (net.left_lane, net.right_lane):
            lane = int(side[first])
            while lane >= 0:
                lanes.append(lane)
                lane = int(side[lane])
        stop_u = float(net.lane_length[first]) - 1.0  # the stop line is at the end of the approach lane
        for lane in lanes:
            count = int(rng.integers(queue.length[0], queue.length[1] + 1))
            routes = _lane_routes(net, lane)
            lengths = rng.uniform(4.3, 5.1, count)
            gaps = rng.uniform(*queue.gap, count)
            front = stop_u - np.concatenate([[0.0], np.cumsum(lengths[:-1] + gaps[:-1])])  # front bumpers
            centres = front - lengths / 2
            clear.append((lane, float(centres[-1] - lengths[-1] - 5.0), float(net.lane_length[lane])))
            if lane == first and queue.expert_position is not None:
                k = min(int(rng.integers(queue.expert_position[0], queue.expert_position[1] + 1)), count - 1)
                plan = ExpertPlan(plan.route, start + float(centres[k]), 0.0, 0.0)
                keep = np.arange(count) != k
                centres, lengths = centres[keep], lengths[keep]
            for c, length in zip(centres.tolist(), lengths.tolist(), strict=True):
                r = int(rng.choice(routes))
                rows.append((r, float(net.lane_start[r, lane]) + c, 0.0, length, np.inf, 0))
            if lane == first and queue.expert_position is None:
                v = rng.uniform(*queue.approach_speed)
                tail = start + float(centres[-1] - lengths[-1] / 2)  # the last queued vehicle's rear bumper
                # IDM-like comfortable stop (about 1.5 m/s^2) ending 2-3 m behind the queue
                s = tail - expert_length / 2 - 2.5 - v**2 / (2.0 * 1.5)
                plan = ExpertPlan(plan.route, max(s, expert_length), v, None)
                clear.append((first, plan.s - start - 30.0, float(net.lane_length[first])))
    if situation.cut_in is not None:
        cut = situation.cut_in
        sides = [(int(side[first]), left) for side, left in ((net.left_lane, False), (net.right_lane, True))]
        sides = [(lane, toward_left) for lane, toward_left in sides if lane >= 0]
        lane, toward_left = sides[int(rng.integers(len(sides)))]
        routes = _lane_routes(net, lane)
        r = int(rng.choice(routes))
        length = rng.uniform(*cut.length)
        centre = u + expert_length / 2 + rng.uniform(*cut.gap) + length / 2  # along the expert's lane (parallel)
        speed = float(plan.v) * rng.uniform(*cut.speed)
        rows.append((r, float(net.lane_start[r, lane]) + centre, speed, length, speed, 0))
        lc.append((len(rows) - 1, rng.uniform(*situation.cut_in_time), toward_left))
        clear.append((lane, u - 20.0, centre + length / 2 + 30.0))
        clear.append((first, u - 10.0, u + 60.0))
    if situation.blocker is not None:
        block = situation.blocker
        length = rng.uniform(*block.length)
        s = plan.s + expert_length / 2 + rng.uniform(*block.gap) + length / 2
        rows.append((plan.route, s, 0.0, length, 0.0, 0))
        # its right side at the lane's right edge less what it covers: -(W / 2) + into_lane - width / 2 from the centre
        side_of[len(rows) - 1] = (-LANE_WIDTH / 2 + rng.uniform(*block.into_lane) - block.width / 2, block.width)
        clear.append((first, u - 20.0, s - start + length / 2 + 10.0))
    lc_time = np.full(len(rows), np.inf)
    lc_left = np.zeros(len(rows), bool)
    for row, when, left in lc:
        lc_time[row], lc_left[row] = when, left
    lateral, width = np.zeros(len(rows)), np.full(len(rows), np.nan)
    for row, (offset, w) in side_of.items():
        lateral[row], width[row] = offset, w
    if not rows:
        empty = np.zeros(0)
        placed = PlacedVehicles(
            empty.astype(np.int64),
            empty,
            empty,
            empty,
            empty,
            empty.astype(np.int64),
            empty,
            empty.astype(bool),
            empty,
            empty,
            tuple(clear),
        )
        return plan, placed
    route, s, v, length, cap, kind = (np.asarray(x) for x in zip(*rows, strict=True))
    placed = PlacedVehicles(
        route.astype(np.int64),
        s.astype(float),
        v.astype(float),
        length.astype(float),
        cap.astype(float),
        kind.astype(np.int64),
        lc_time,
        lc_left,
        lateral,
        width,
        tuple(clear),
    )
    return plan, placed
