"""Vectorized traffic simulation on a :class:`~surround_aug.io.procedural.maps.RoadNetwork`.

Vehicles (and bicycles) move along routes: arc length ``s`` (m) with IDM speed control
(leader = the nearest vehicle ahead on any route sharing a lane with theirs, ordered through
:attr:`RoadNetwork.pair_offset`; stop points at red/yellow stop lines, at an intersection still
occupied by another approach, and before crosswalks with a pedestrian in their way), lane
changes with a safe-gap test and a smooth lateral offset (a quintic over the distance covered in
``lc_duration`` s at the speed of the decision, so lateral motion stops when the vehicle does), and
arrivals at the scene border when their entry is clear. A vehicle with a desired speed of 0 is a blocker (a stopped
car partly in its lane): it stays stopped, no lane change goes into the lane behind it, and one that leaves its
lane passes it instead of following it. On a permissive signal plan a left turn yields to the oncoming traffic at
a yield point inside the box (:data:`GAP_ACCEPT`). Every decision step is a fixed set of
array operations over all vehicles and over the sparse list of interacting vehicle pairs; the loop
over steps is the simulation.
Pedestrians follow closed-form crossing plans (:func:`pedestrian_plans`) computed beforehand.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from surround_aug.datatypes import TrafficLight
from surround_aug.io.procedural.maps import LANE_WIDTH, SPACING, RoadNetwork

#: Maximum braking (m/s^2), the deceleration a yellow light may ask of a vehicle before it proceeds (m/s^2).
MAX_BRAKE = 8.0
YELLOW_DECEL = 3.5
#: Lane-change safety: minimum bumper gaps are ``LC_GAP + LC_HEADWAY * speed`` (m), and the new follower
#: may not have to brake harder than ``LC_SAFE_DECEL`` (m/s^2) (MOBIL's safety criterion).
LC_GAP = 2.0
LC_HEADWAY = 0.6
LC_SAFE_DECEL = 2.0
#: Drivers look for a lane-change gap every this many decision steps.
LC_CHECK_EVERY = 2
#: Lane changes need at least this speed (m/s) and take at least this distance (m).
LC_MIN_SPEED = 4.0
LC_MIN_DISTANCE = 15.0
#: A permissive left turn waits at its yield point (inside the box) while an oncoming vehicle it yields to is on its
#: connector or will reach it within this many s (the critical headway of a left turn from a major street, 4.1 s for a
#: two-lane road, raised for multi-lane opposing traffic: HCM 2010 Exhibit 19-10).
GAP_ACCEPT = 4.5
#: A pedestrian this close (m, along the crosswalk) to a vehicle's crossing point makes it yield.
YIELD_DISTANCE = 4.0


@dataclass(frozen=True, eq=False)
class Vehicles:
    """Per-vehicle parameters and initial state, ``(A,)`` arrays.

    Attributes:
        route: int64 route index; s: float64 m, initial arc length; v: float64 m/s, initial speed.
        length, width: float64 m. speed_factor: float64, desired speed / speed limit.
        speed_cap: float64 m/s, absolute desired-speed cap (bicycles). lateral_bias: float64 m, lateral
            offset from the lane centre (positive left; bicycles ride on the right edge).
        a_max, b_comf, s0, headway: IDM parameters (m/s^2, m/s^2, m, s).
        arrival: float64 s, time the vehicle enters at ``s = 0`` (<= 0: present at the start).
        queue_prev: int64, the vehicle that must have entered before it (same entry lane), -1 if none.
        lc_time: float64 s, when it starts wanting a lane change (inf: never).
        lc_left: bool, prefers the left neighbour. lc_pick: float64 in [0, 1), which target-lane route it takes.
        lc_duration: float64 s, duration of the lateral motion at the speed of the decision.
        lc_headway: float64 s, the time headway a lane change needs to the new leader and follower (on top of
            :data:`LC_GAP`); lc_safe_decel: float64 m/s^2, the most braking it may ask of the new follower. Both
            are the changer's own (:data:`LC_HEADWAY` and :data:`LC_SAFE_DECEL` for every vehicle unless driver
            types are drawn: :mod:`surround_aug.io.procedural.drivers`).
    """

    route: np.ndarray
    s: np.ndarray
    v: np.ndarray
    length: np.ndarray
    width: np.ndarray
    speed_factor: np.ndarray
    speed_cap: np.ndarray
    lateral_bias: np.ndarray
    a_max: np.ndarray
    b_comf: np.ndarray
    s0: np.ndarray
    headway: np.ndarray
    arrival: np.ndarray
    queue_prev: np.ndarray
    lc_time: np.ndarray
    lc_left: np.ndarray
    lc_pick: np.ndarray
    lc_duration: np.ndarray
    lc_headway: np.ndarray
    lc_safe_decel: np.ndarray

    def __len__(self) -> int:
        return len(self.route)


@dataclass(frozen=True, eq=False)
class PedestrianPlans:
    """Pedestrians crossing on crosswalks, ``P`` of them over ``T`` steps.

    Attributes:
        position: ``(P, T, 2)`` float64 m; velocity: ``(P, T, 2)`` float64 m/s; heading: ``(P, T)`` rad.
        valid: ``(P, T)`` bool. crosswalk: ``(P,)`` int64.
        q: ``(P, T)`` float64 m, coordinate along the crosswalk axis. on_road: ``(P, T)`` bool, on (or stepping
            onto) the road part of the crosswalk.
    """

    position: np.ndarray
    velocity: np.ndarray
    heading: np.ndarray
    valid: np.ndarray
    crosswalk: np.ndarray
    q: np.ndarray
    on_road: np.ndarray


@dataclass(frozen=True, eq=False)
class SimResult:
    """Simulated vehicle states, ``(A, T)``: route (int64), s (m), v (m/s), lateral offset (m),
    lateral rate (m/s) and valid (bool: entered and not yet left the map)."""

    route: np.ndarray
    s: np.ndarray
    v: np.ndarray
    lateral: np.ndarray
    lateral_rate: np.ndarray
    valid: np.ndarray


def signal_plan(num_phases: int, green: float, yellow: float, all_red: float, walk: float, clearance: float):
    """Fixed-time plan: each phase in turn gets green, yellow and all-red, then a pedestrian walk phase
    and its clearance (all vehicles red). Returns ``(cycle, starts)``: cycle length (s) and the
    ``(G,)`` green start time (s) of each phase within it; the walk starts at ``G * (green + yellow + all_red)``."""
    per = green + yellow + all_red
    return num_phases * per + walk + clearance, np.arange(num_phases) * per


def light_states(
    times: np.ndarray,
    num_phases: int,
    offset: float,
    *,
    green: float,
    yellow: float,
    all_red: float,
    walk: float,
    clearance: float,
) -> tuple[np.ndarray, np.ndarray]:
    """Light of each signal phase ``(G, T)`` int8 and pedestrian walk flag ``(T,)`` bool at ``times`` (s),
    the cycle shifted by ``offset`` s."""
    cycle, starts = signal_plan(num_phases, green, yellow, all_red, walk, clearance)
    tau = np.mod(times[None] + offset - starts[:, None], cycle)
    state = np.where(
        tau < green, TrafficLight.GREEN, np.where(tau < green + yellow, TrafficLight.YELLOW, TrafficLight.RED)
    ).astype(np.int8)
    walk_start = num_phases * (green + yellow + all_red)
    walking = (np.mod(times + offset, cycle) >= walk_start) & (np.mod(times + offset, cycle) < walk_start + walk)
    return state, walking


def pedestrian_plans(
    net: RoadNetwork, times: np.ndarray, walk_windows: np.ndarray, rate: float, rng: np.random.Generator
) -> PedestrianPlans:
    """Closed-form crossings: per crosswalk and walk window, ``Poisson(rate)`` pedestrians wait at a
    random end (1-10 s), cross at 1.0-1.7 m/s once the walk starts (start spread over the window)
    and walk on 2 s past the far end. ``walk_windows`` ``(W, 2)`` s."""
    c_num = len(net.crosswalk_center)
    counts = rng.poisson(rate, size=(c_num, len(walk_windows))) if c_num else np.zeros((0, len(walk_windows)), int)
    cw, win = np.nonzero(counts)
    cw, win = np.repeat(cw, counts[cw, win]), np.repeat(win, counts[cw, win])
    p = len(cw)
    t_num = len(times)
    if p == 0:
        z = np.zeros((0, t_num))
        return PedestrianPlans(
            np.zeros((0, t_num, 2)),
            np.zeros((0, t_num, 2)),
            z,
            z.astype(bool),
            np.zeros(0, np.int64),
            z,
            z.astype(bool),
        )
    start = rng.uniform(walk_windows[win, 0], walk_windows[win, 1])
    wait = rng.uniform(1.0, 10.0, p)
    speed = rng.uniform(1.0, 1.7, p)
    sign = np.where(rng.random(p) < 0.5, 1.0, -1.0)
    half = net.crosswalk_half_length[cw]
    side = rng.uniform(-1.1, 1.1, p)
    travel = 2 * half + 2.0 * speed
    elapsed = np.clip(times[None] - start[:, None], 0.0, travel[:, None])  # (P, T)
    q = sign[:, None] * (-half[:, None] + elapsed)
    axis = net.crosswalk_axis[cw]
    normal = np.stack([-axis[:, 1], axis[:, 0]], -1)
    position = net.crosswalk_center[cw][:, None] + q[..., None] * axis[:, None] + (side[:, None] * normal)[:, None]
    walking = (times[None] > start[:, None]) & (elapsed < travel[:, None])
    velocity = np.where(walking[..., None], (sign * speed)[:, None, None] * axis[:, None], 0.0)
    heading = np.broadcast_to(np.arctan2(sign[:, None] * axis[:, 1:], sign[:, None] * axis[:, :1]), (p, t_num)).copy()
    valid = (times[None] >= (start - wait)[:, None]) & (times[None] <= (start + travel)[:, None])
    on_road = valid & (np.abs(q) <= (net.crosswalk_road_half_length[cw] + 0.8)[:, None])
    return PedestrianPlans(position, velocity, heading, valid, cw.astype(np.int64), q, on_road)


def idm_accel(v, v0, gap, dv, a_max, b_comf, s0, headway):
    """IDM acceleration (m/s^2): speed ``v``, desired ``v0`` (m/s), bumper gap (m), approach rate ``dv`` (m/s)."""
    s_star = s0 + np.maximum(0.0, v * headway + v * dv / (2.0 * np.sqrt(a_max * b_comf)))
    return a_max * (1.0 - (v / np.maximum(v0, 0.1)) ** 4 - (s_star / np.maximum(gap, 0.1)) ** 2)


def _smoothstep(tau):
    """Quintic 0 -> 1 with zero first and second derivatives at both ends, and its derivative."""
    return tau**3 * (10 - 15 * tau + 6 * tau**2), 30 * tau**2 * (1 - tau) ** 2


def _advance(s, v, acc, tau):
    """Constant acceleration ``acc`` for ``tau`` s from ``(s, v)``, stopping at zero speed (never reversing)."""
    stops = v + acc * tau < 0.0
    t_eff = np.where(stops, v / np.maximum(-acc, 1e-9), tau)
    return s + v * t_eff + 0.5 * acc * t_eff**2, np.where(stops, 0.0, v + acc * tau)


@dataclass
class _RouteView:
    """Per-vehicle copies of the route tables, rebuilt only when a route changes (lane changes).

    The interacting vehicle pairs (routes sharing a lane) are kept sparse: ``E`` pairs ``(i, j)``
    sorted by ``i``, with their offsets and validity windows, so a step costs ``O(E)``, not ``O(A^2)``."""

    i: np.ndarray  # (E,) query vehicle
    j: np.ndarray  # (E,) occupant vehicle
    off: np.ndarray  # (E,) s_j + off is j's position in i's route coordinates, m
    lo: np.ndarray  # (E,) j counts once its front is past lo, m
    hi: np.ndarray  # (E,) ... and until its centre passes hi, m
    half_sum: np.ndarray  # (E,) half lengths of i and j, m
    pair_row: np.ndarray  # (E,) index of i in rows
    rows: np.ndarray  # (K,) vehicles with at least one pair
    starts: np.ndarray  # (K,) first pair of each of them
    stop_s: np.ndarray
    signal_lane: np.ndarray
    span0: np.ndarray
    span1: np.ndarray
    connector: np.ndarray
    length: np.ndarray

    @classmethod
    def build(cls, net: RoadNetwork, route: np.ndarray, half_len: np.ndarray) -> _RouteView:
        off = net.pair_offset[route[:, None], route[None]]
        np.fill_diagonal(off, np.nan)
        i, j = np.nonzero(np.isfinite(off))
        rows, starts, pair_row = np.unique(i, return_index=True, return_inverse=True)
        span = net.connector_span[route]
        return cls(
            i,
            j,
            off[i, j],
            net.pair_lo[route[i], route[j]],
            net.pair_hi[route[i], route[j]],
            half_len[i] + half_len[j],
            pair_row,
            rows,
            starts,
            net.stop_s[route],
            net.signal_lane[route],
            span[:, 0],
            span[:, 1],
            net.route_connector[route],
            net.length[route],
        )


def simulate(
    net: RoadNetwork,
    veh: Vehicles,
    lights: np.ndarray,
    peds: PedestrianPlans,
    dt: float,
    num_steps: int,
    substeps: int = 1,
) -> SimResult:
    """Roll the traffic forward to ``num_steps`` output steps of ``dt`` s; ``lights``: ``(L, T)`` int8.

    Decisions and accelerations are updated every ``substeps * dt`` s (constant acceleration in
    between, evaluated exactly at every output step); lane-change lateral offsets are exact at every
    output step. Deterministic: all randomness is in ``veh`` (drawn by the caller)."""
    a = len(veh)
    h = substeps * dt
    coarse = (num_steps - 1 + substeps - 1) // substeps + 1
    route = veh.route.copy()
    s, v = veh.s.astype(float).copy(), veh.v.astype(float).copy()
    active = veh.arrival <= 0.0
    done = np.zeros(a, bool)
    entered = active.copy()
    changed = np.zeros(a, bool)
    lc_start = np.full(a, np.inf)
    lc_s = np.zeros(a)  # arc length (new route) where the lateral motion starts, m
    lc_dist = np.ones(a)  # and its length, m
    lc_offset0 = np.zeros(a)
    origin_route = np.zeros(a, np.int64)
    origin_delta = np.zeros(a)
    half_len = veh.length / 2
    n_samples = net.points.shape[1]
    is_connector = net.map.is_connector
    view = _RouteView.build(net, route, half_len)
    rec_route = np.zeros((a, coarse), np.int64)
    rec_s, rec_v, rec_acc = np.zeros((a, coarse)), np.zeros((a, coarse)), np.zeros((a, coarse))
    rec_active = np.zeros((a, coarse), bool)
    can_change = np.isfinite(veh.lc_time)
    has_prev = veh.queue_prev >= 0
    prev = np.maximum(veh.queue_prev, 0)
    sqrt_ab2 = 2.0 * np.sqrt(veh.a_max * veh.b_comf)
    blocker = veh.speed_cap <= 0.0  # stopped vehicles partly in a lane (a situation's; none by default)
    signals = net.num_phases > 0
    red, yellow = int(TrafficLight.RED), int(TrafficLight.YELLOW)
    gives_way = net.connector_yield.astype(np.float64)
    permissive = bool(net.connector_yield.any())
    # at the stop line, a vehicle waits while another is on a connector crossing its own, except the pairs where
    # one yields to the other (the yielding one waits at its yield point inside the box instead)
    crossing = (net.connector_conflict & ~net.connector_yield & ~net.connector_yield.T).astype(np.float64)
    yield_peds = len(peds.crosswalk) > 0
    for k in range(coarse):
        now = k * h
        step = min(k * substeps, num_steps - 1)
        changing = changed & (s < lc_s + lc_dist)
        idx = np.minimum((s * (1.0 / SPACING)).astype(np.int64), n_samples - 1)
        lane = net.sample_lane[route, idx]
        u = s - net.lane_start[route, lane]
        # lane-change decisions (vectorized over candidates), taken every LC_CHECK_EVERY decision steps
        cand = active & can_change & ~changed & (now >= veh.lc_time) if k % LC_CHECK_EVERY == 0 else None
        if cand is not None and cand.any():
            left, right = net.left_lane[lane], net.right_lane[lane]
            target = np.where(veh.lc_left, np.where(left >= 0, left, right), np.where(right >= 0, right, left))
            room = net.lane_length[lane] - u
            cand &= (target >= 0) & ~is_connector[lane] & (v >= LC_MIN_SPEED)
            cand &= room >= np.maximum(LC_MIN_DISTANCE, v * veh.lc_duration) + 10.0
            cand &= u >= 5.0
            ci = np.flatnonzero(cand)
            if len(ci):
                # gaps on the target lane, through the route tables (so vehicles still on a predecessor or
                # connector of the target lane count), for the route the vehicle would switch to
                tl = target[ci]
                n_opts = (net.routes_with_lane[tl] >= 0).sum(1)
                new_r = net.routes_with_lane[tl, (veh.lc_pick[ci] * n_opts).astype(np.int64)]
                new_s = net.lane_start[new_r, tl] + u[ci]
                occ = np.flatnonzero(active)
                occ_r, occ_s = route[occ], s[occ]
                ch = np.flatnonzero(changing)
                if len(ch):
                    occ = np.concatenate([occ, ch])
                    occ_r = np.concatenate([occ_r, origin_route[ch]])
                    occ_s = np.concatenate([occ_s, s[ch] + origin_delta[ch]])
                qi, oj = new_r[:, None], occ_r[None]
                g = occ_s[None] + net.pair_offset[qi, oj] - new_s[:, None]
                front_j = occ_s[None] + half_len[occ][None]
                rel = (
                    (front_j >= net.pair_lo[qi, oj]) & (occ_s[None] <= net.pair_hi[qi, oj]) & (occ[None] != ci[:, None])
                )
                half = half_len[ci][:, None] + half_len[occ][None]
                rows = np.arange(len(ci))
                lead = np.where(rel & (g >= 0), g - half, np.inf)
                kl = lead.argmin(1)
                lead_gap = lead[rows, kl]
                fol = np.where(rel & (g < 0), -g - half, np.inf)
                kf = fol.argmin(1)
                fol_gap = fol[rows, kf]
                f = occ[kf]
                fv, vi = v[f], v[ci]
                closing = np.maximum(vi - np.where(np.isfinite(lead_gap), v[occ[kl]], vi), 0.0)
                lc_h = veh.lc_headway[ci]
                ok_lead = lead_gap >= LC_GAP + lc_h * vi + 1.5 * closing
                ok_lead &= ~(np.isfinite(lead_gap) & blocker[occ[kl]])  # never into the lane behind a blocker
                f_acc = idm_accel(fv, 15.0, fol_gap, fv - vi, veh.a_max[f], veh.b_comf[f], veh.s0[f], veh.headway[f])
                ok_fol = ~np.isfinite(fol_gap) | ((fol_gap >= LC_GAP + lc_h * fv) & (f_acc >= -veh.lc_safe_decel[ci]))
                accept = np.flatnonzero(ok_lead & ok_fol)
                if len(accept):
                    _, first = np.unique(tl[accept], return_index=True)  # one change into a lane per step
                    accept = accept[first]
                    acc_i = ci[accept]
                    origin_route[acc_i], origin_delta[acc_i] = route[acc_i], s[acc_i] - new_s[accept]
                    lc_offset0[acc_i] = np.where(tl[accept] == net.right_lane[lane[acc_i]], LANE_WIDTH, -LANE_WIDTH)
                    route[acc_i], s[acc_i] = new_r[accept], new_s[accept]
                    lc_start[acc_i] = now
                    lc_s[acc_i] = new_s[accept]
                    lc_dist[acc_i] = np.maximum(LC_MIN_DISTANCE, v[acc_i] * veh.lc_duration[acc_i])
                    changed[acc_i] = True
                    changing[acc_i] = True
                    idx[acc_i] = np.clip((new_s[accept] / SPACING).astype(np.int64), 0, n_samples - 1)
                    view = _RouteView.build(net, route, half_len)
        rec_route[:, k], rec_s[:, k], rec_v[:, k], rec_active[:, k] = route, s, v, active
        if k == coarse - 1:
            break
        # leader of every vehicle among the active ones, on any route sharing a lane with its own
        due = ~active & ~done & ~entered & (~has_prev | entered[prev]) & (now + h >= veh.arrival)
        front = s + half_len
        lead_gap, lead_v = np.full(a, np.inf), np.zeros(a)
        if len(view.i):
            s_j = s[view.j]
            gap = s_j + view.off - s[view.i]
            ahead = gap > 0
            if due.any():  # a waiting arrival also sees a vehicle still at the border
                ahead |= (gap >= 0) & due[view.i]
            ok = ahead & (front[view.j] >= view.lo) & (s_j <= view.hi) & active[view.j]
            bumper = np.where(ok, gap - view.half_sum, np.inf)
            best = np.minimum.reduceat(bumper, view.starts)
            lead_gap[view.rows] = best
            # the leader's speed: the fastest among the pairs at the smallest gap
            at_best = np.where(bumper == best[view.pair_row], v[view.j], -np.inf)
            lead_v[view.rows] = np.where(np.isfinite(best), np.maximum.reduceat(at_best, view.starts), 0.0)
        ch = np.flatnonzero(changing)
        if len(ch):  # a lane changer still occupies its origin lane, and still follows its leader there
            o_s = s[ch] + origin_delta[ch]
            o_r = origin_route[ch]
            # others behind it on the origin lane
            g_in = o_s[None] + net.pair_offset[route[:, None], o_r[None]] - s[:, None]
            ok_in = (g_in > 0) & (o_s[None] + half_len[ch][None] >= net.pair_lo[route[:, None], o_r[None]])
            ok_in &= (o_s[None] <= net.pair_hi[route[:, None], o_r[None]]) & (np.arange(a)[:, None] != ch[None])
            b_in = np.where(ok_in, g_in - half_len[:, None] - half_len[ch][None], np.inf)
            kin = b_in.argmin(1)
            b_best = b_in[np.arange(a), kin]
            better = b_best < lead_gap
            lead_gap, lead_v = np.where(better, b_best, lead_gap), np.where(better, v[ch[kin]], lead_v)
            # its own leader on the origin lane
            g_out = s[None] + net.pair_offset[o_r[:, None], route[None]] - o_s[:, None]
            ok_out = (g_out > 0) & (front[None] >= net.pair_lo[o_r[:, None], route[None]])
            ok_out &= (
                (s[None] <= net.pair_hi[o_r[:, None], route[None]]) & active[None] & (np.arange(a)[None] != ch[:, None])
            )
            ok_out &= ~blocker[None]  # a blocker at the curb is steered around, not followed
            b_out = np.where(ok_out, g_out - half_len[ch][:, None] - half_len[None], np.inf)
            kout = b_out.argmin(1)
            b_best = b_out[np.arange(len(ch)), kout]
            better = b_best < lead_gap[ch]
            lead_gap[ch] = np.where(better, b_best, lead_gap[ch])
            lead_v[ch] = np.where(better, v[kout], lead_v[ch])
        # stop points: signals, an intersection held by another approach, pedestrians on a crosswalk ahead
        stop_gap = None
        if signals:
            on_conn = active & (front > view.span0) & (s - half_len < view.span1)
            held = np.bincount(view.connector[on_conn], minlength=len(crossing)).astype(np.float64)
            blocked = (crossing @ held)[view.connector] > 0  # a vehicle is on a connector crossing mine
            if permissive:  # ... or a yielding turner is past its yield point into mine (it has taken its gap)
                past = on_conn & (front > view.span0 + net.yield_s[view.connector])  # NaN yield_s: False
                taken = np.bincount(view.connector[past], minlength=len(crossing)).astype(np.float64)
                blocked |= (gives_way.T @ taken)[view.connector] > 0

            to_stop = view.stop_s - front
            light = lights[view.signal_lane, step]
            must = (to_stop > -0.3) & (
                (light == red) | ((light == yellow) & (to_stop > v * v * (0.5 / YELLOW_DECEL))) | blocked
            )
            stop_gap = np.where(must, to_stop, np.inf)  # NaN stop_s (no signal) compares False
            if permissive:  # a permissive left pulls in to its yield point and waits there for a gap
                to_conn = view.span0 - front
                coming = active & (to_conn > 0.0) & (to_conn < GAP_ACCEPT * np.maximum(v, 0.1))
                near = np.bincount(view.connector[coming], minlength=len(crossing)).astype(np.float64)
                wait = (gives_way @ (held + near))[view.connector] > 0
                to_yield = view.span0 + net.yield_s[view.connector] - front
                stop_gap = np.minimum(stop_gap, np.where(wait & (to_yield > -0.3), to_yield, np.inf))
        if yield_peds:
            walking = np.flatnonzero(peds.on_road[:, step])
            if len(walking):
                cw = peds.crosswalk[walking]
                s_in = net.crossing_s[route[:, None], cw[None]]
                conflict = (
                    np.abs(peds.q[walking, step][None] - net.crossing_q[route[:, None], cw[None]]) < YIELD_DISTANCE
                )
                conflict &= front[:, None] < s_in - 0.2
                ped_gap = np.where(conflict, s_in - 1.0 - front[:, None], np.inf).min(1)
                stop_gap = ped_gap if stop_gap is None else np.minimum(stop_gap, ped_gap)
        v0 = np.minimum(
            np.minimum(veh.speed_factor * net.speed_limit[route, idx], net.curve_speed[route, idx]), veh.speed_cap
        )
        free = np.maximum(1.0 - (v / np.maximum(v0, 0.1)) ** 4, -2.0)
        free = np.where(v0 > 0.0, free, -2.0)  # a desired speed of 0 (a stopped blocker) stays stopped
        vt = v * veh.headway
        s_lead = veh.s0 + np.maximum(0.0, vt + v * (v - lead_v) / sqrt_ab2)
        inter = (s_lead / np.maximum(lead_gap, 0.1)) ** 2  # an infinite gap gives 0
        if stop_gap is not None:
            s_stop = veh.s0 + vt + v * v / sqrt_ab2
            inter = np.maximum(inter, (s_stop / np.maximum(stop_gap, 0.1)) ** 2)
        acc = np.where(active, np.clip(veh.a_max * (free - inter), -MAX_BRAKE, veh.a_max), 0.0)
        rec_acc[:, k] = acc
        s, v = _advance(s, v, acc, h)
        # leaving at the far end, entering at the border when the entry is clear
        left_map = active & (s >= view.length - 0.5)
        if left_map.any():
            active &= ~left_map
            done |= left_map
        if due.any():
            room = lead_gap - veh.s0 - 4.0
            due &= room > 0
            v[due] = np.minimum(v0[due], room[due] / 1.5)
            active |= due
            entered |= due
    # exact states at every output step: constant acceleration inside each decision step
    t_idx = np.arange(num_steps)
    kc, tau = t_idx // substeps, (t_idx % substeps) * dt
    out_route = rec_route[:, kc]
    out_s, out_v = _advance(rec_s[:, kc], rec_v[:, kc], rec_acc[:, kc], tau[None])
    valid = rec_active[:, kc] & (out_s < net.length[out_route] - 0.5)
    # lane changes start at decision steps: compare step indices, not float times
    lc_step = np.where(np.isfinite(lc_start), np.round(lc_start / dt), np.inf)
    tau_lc = np.clip((out_s - lc_s[:, None]) / lc_dist[:, None], 0.0, 1.0)
    q, dq = _smoothstep(tau_lc)
    in_lc = (t_idx[None] >= lc_step[:, None]) & (tau_lc < 1.0)
    lateral = veh.lateral_bias[:, None] + np.where(in_lc, lc_offset0[:, None] * (1.0 - q), 0.0)
    rate = np.where(in_lc, -lc_offset0[:, None] * dq * out_v / lc_dist[:, None], 0.0)
    return SimResult(out_route, out_s, out_v, lateral, rate, valid)
