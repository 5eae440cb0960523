"""Scenario tagger: the nuPlan scenario types a scenario window shows, from the expert's track and its context.

nuPlan tags a frame (the "event") and starts the 15 s scenario 3 s before it. Here the event is
``EVENT_OFFSET_S`` after ``start_step``; state types (speed, lead, neighbours) are tested over
``EVENT_SPAN_S`` around the event and hold when true on at least half of its steps; manoeuvre
types (turns, lane changes, traversals) are tested over the whole window. Thresholds follow
nuPlan's scenario-type descriptions (its scenario_taxonomy docs, quoted from memory: they are
not in NUPLAN_SCHEMA.md) and are module constants.

"Gap" is the longitudinal bumper-to-bumper distance (centre distance along the expert's heading
minus both half lengths); "nearby" uses the centre distance minus both half lengths.
"""

from __future__ import annotations

import numpy as np
import shapely

from planners.metrics.functional import assign_lanes
from surround_aug.datatypes import AgentType, Scene, TrafficLight

EVENT_OFFSET_S = 3.0  # s after the scenario start (nuPlan's extraction offset -3 s)
EVENT_SPAN_S = 1.0  # s either side of the event
TURN_ANGLE = np.deg2rad(45.0)  # rad, net heading change of a turn
STRAIGHT_ANGLE = np.deg2rad(15.0)  # rad, max net heading change of a straight traversal
TURN_START_ANGLE = np.deg2rad(10.0)  # rad, the turn has started once the heading moved this much
LEAD_LATERAL = 1.5  # m, |lateral offset| of a lead in the ego lane
LONG_VEHICLE_LATERAL = 0.5  # m
STOPPED_SPEED = 0.3  # m/s
MOVING_SPEED = 3.5  # m/s, following_lane_with_lead (ego and lead)
FOLLOW_GAP = 7.5  # m
STOP_DECEL = -0.6  # m/s^2
STOP_LEAD_GAP = 6.0  # m
HIGH_SPEED = 9.0  # m/s
LOW_SPEED = (0.3, 1.2)  # m/s
LOW_ACCEL = 1.0  # m/s^2, |accel| of the speed-magnitude types
HIGH_LAT_ACCEL = (1.5, 3.0)  # m/s^2
HIGH_YAW_RATE = 0.2  # rad/s
NEAR_DISTANCE = 8.0  # m
NEAR_COUNT = 6  # strictly more than this many vehicles
NEAR_EGO_SPEED = 6.0  # m/s
NEAR_MOVING = 0.5  # m/s, a moving neighbour
STATIONARY_SPEED = 0.1  # m/s
LONG_VEHICLE_LENGTH = 8.0  # m
LONG_VEHICLE_GAP = (3.0, 10.0)  # m
PEDESTRIAN_DISTANCE = 8.0  # m
WAITING_SPEED = 2.0  # m/s

SCENARIO_TYPES = (
    "starting_left_turn",
    "starting_right_turn",
    "starting_straight_traffic_light_intersection_traversal",
    "stopping_with_lead",
    "following_lane_with_lead",
    "changing_lane",
    "high_lateral_acceleration",
    "high_magnitude_speed",
    "low_magnitude_speed",
    "waiting_for_pedestrian_to_cross",
    "stationary_in_traffic",
    "near_multiple_vehicles",
    "behind_long_vehicle",
)


def _mostly(cond: np.ndarray) -> bool:
    return bool(cond.mean() >= 0.5) if cond.size else False


def tag_scenario(scene: Scene, start_step: int, horizon_steps: int, expert_row: int) -> list[str]:
    """nuPlan types (in :data:`SCENARIO_TYPES` order) shown by ``expert_row`` over steps
    ``[start_step, start_step + horizon_steps]`` of ``scene``."""
    stop = start_step + horizon_steps + 1
    if start_step < 0 or stop > scene.num_steps:
        raise ValueError(f"scene '{scene.scene_id}': window [{start_step}, {stop}) outside its {scene.num_steps} steps")
    tr = scene.tracks.take(steps=slice(start_step, stop))
    if not tr.valid[expert_row].all():
        raise ValueError(f"scene '{scene.scene_id}': expert row {expert_row} is not observed over the window")
    dt, t_len = scene.dt, tr.num_steps
    pos, head = tr.position[expert_row], np.unwrap(tr.heading[expert_row])
    speed = tr.speed[expert_row]
    accel = np.gradient(speed, dt) if t_len > 1 else np.zeros(t_len)
    yaw_rate = np.gradient(head, dt) if t_len > 1 else np.zeros(t_len)
    lat_accel = speed * yaw_rate
    half_len = tr.size[expert_row, :, 0] / 2.0

    event = min(int(round(EVENT_OFFSET_S / dt)), t_len - 1)
    span = int(round(EVENT_SPAN_S / dt))
    ev = slice(max(event - span, 0), min(event + span + 1, t_len))

    # others in the expert's frame, (A, T)
    others = np.ones(tr.num_agents, bool)
    others[expert_row] = False
    rel = tr.position[others] - pos[None]
    c, s = np.cos(head), np.sin(head)
    lon = rel[..., 0] * c + rel[..., 1] * s
    lat = -rel[..., 0] * s + rel[..., 1] * c
    o_len = tr.size[others, :, 0] / 2.0
    o_speed = tr.speed[others]
    o_valid = tr.valid[others]
    o_type = tr.agent_type[others]
    vehicle = (o_type == AgentType.VEHICLE)[:, None] & o_valid
    gap = lon - half_len[None] - o_len
    near = np.linalg.norm(rel, axis=-1) - half_len[None] - o_len < NEAR_DISTANCE

    ahead = vehicle & (lon > 0) & (np.abs(lat) < LEAD_LATERAL)
    lead_gap = np.where(ahead, gap, np.inf).min(0) if len(gap) else np.full(t_len, np.inf)
    lead_idx = np.where(ahead, gap, np.inf).argmin(0) if len(gap) else np.zeros(t_len, int)
    lead_speed = o_speed[lead_idx, np.arange(t_len)] if len(gap) else np.zeros(t_len)

    lane, _ = assign_lanes(scene.map, pos, head)
    tags: list[str] = []
    turn = head[-1] - head[0]
    started = np.abs(head - head[0]) > TURN_START_ANGLE
    turn_starts_early = bool(started[: max(t_len // 2, 1)].any())
    if turn >= TURN_ANGLE and turn_starts_early:
        tags.append("starting_left_turn")
    if turn <= -TURN_ANGLE and turn_starts_early:
        tags.append("starting_right_turn")
    on_lane = lane >= 0
    in_connector = on_lane & scene.map.is_connector[np.maximum(lane, 0)] if scene.map.num_lanes else on_lane
    if abs(turn) < STRAIGHT_ANGLE and in_connector.any() and speed.mean() > STOPPED_SPEED:
        lights = scene.traffic_lights[:, start_step:stop]
        light_at_ego = lights[np.maximum(lane, 0), np.arange(t_len)]
        if ((light_at_ego != TrafficLight.UNKNOWN) & in_connector).any():
            tags.append("starting_straight_traffic_light_intersection_traversal")
    stopped_after = np.flip(np.minimum.accumulate(np.flip(speed))) < STOPPED_SPEED  # stops at or after t
    if ((accel < STOP_DECEL) & stopped_after & (lead_gap < STOP_LEAD_GAP))[ev].any():
        tags.append("stopping_with_lead")
    following = (speed > MOVING_SPEED) & (lead_gap < FOLLOW_GAP) & (lead_speed > MOVING_SPEED)
    if _mostly(following[ev]):
        tags.append("following_lane_with_lead")
    if _changes_lane(scene, lane):
        tags.append("changing_lane")
    lat_ok = (np.abs(lat_accel) > HIGH_LAT_ACCEL[0]) & (np.abs(lat_accel) < HIGH_LAT_ACCEL[1])
    if _mostly((lat_ok & (np.abs(yaw_rate) > HIGH_YAW_RATE))[ev]) and abs(turn) < TURN_ANGLE:
        tags.append("high_lateral_acceleration")
    low_acc = np.abs(accel) < LOW_ACCEL
    if _mostly(((speed > HIGH_SPEED) & low_acc)[ev]):
        tags.append("high_magnitude_speed")
    if _mostly(((speed > LOW_SPEED[0]) & (speed < LOW_SPEED[1]) & low_acc)[ev]):
        tags.append("low_magnitude_speed")
    n_near = (vehicle & near).sum(0)
    in_traffic = (speed < STATIONARY_SPEED) & (n_near > NEAR_COUNT)
    if _waiting_for_pedestrian(scene, tr, others, rel, speed, in_traffic, ev):
        tags.append("waiting_for_pedestrian_to_cross")
    if _mostly(in_traffic[ev]):
        tags.append("stationary_in_traffic")
    n_moving = (vehicle & near & (o_speed > NEAR_MOVING)).sum(0)
    if _mostly(((speed > NEAR_EGO_SPEED) & (n_moving > NEAR_COUNT))[ev]):
        tags.append("near_multiple_vehicles")
    long_lead = (
        vehicle
        & (lon > 0)
        & (np.abs(lat) < LONG_VEHICLE_LATERAL)
        & (2.0 * o_len > LONG_VEHICLE_LENGTH)
        & (gap > LONG_VEHICLE_GAP[0])
        & (gap < LONG_VEHICLE_GAP[1])
    )
    if _mostly(long_lead.any(0)[ev]):
        tags.append("behind_long_vehicle")
    return tags


def _changes_lane(scene: Scene, lane: np.ndarray) -> bool:
    """The lane sequence steps from a lane to its left or right neighbour."""
    on = lane[lane >= 0]
    if len(on) < 2:
        return False
    moves = np.stack([on[:-1], on[1:]], -1)
    moves = moves[moves[:, 0] != moves[:, 1]]
    if not len(moves):
        return False
    nb = np.concatenate([scene.map.left_neighbors, scene.map.right_neighbors]).reshape(-1, 2)
    return bool((moves[:, None, :] == nb[None]).all(-1).any())


def _waiting_for_pedestrian(scene, tr, others, rel, speed, in_traffic, ev) -> bool:
    """A pedestrian within 8 m on a crosswalk while the ego is slow and not stuck in traffic."""
    ped = (tr.agent_type[others] == AgentType.PEDESTRIAN)[:, None] & tr.valid[others]
    if not ped.any() or len(scene.map.crosswalks) == 0:
        return False
    walks = shapely.union_all([shapely.Polygon(p) for p in scene.map.crosswalks if len(p) >= 3])
    p = tr.position[others]
    on_walk = shapely.intersects_xy(walks, p[..., 0], p[..., 1])
    close = np.linalg.norm(rel, axis=-1) < PEDESTRIAN_DISTANCE
    waiting = (speed < WAITING_SPEED) & ~in_traffic
    return bool(((ped & on_walk & close).any(0) & waiting)[ev].any())
