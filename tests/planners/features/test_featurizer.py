"""PlutoFeaturizer on hand-built scenes: shapes, dtypes, frames, difference features, targets, map flags."""

from __future__ import annotations

import numpy as np
import pytest
from feature_scenes import CURRENT, DT, T, constant_velocity, highway_sample, line, sample_from
from hypothesis import given, settings
from hypothesis import strategies as st

from planners.collate import collate
from planners.features import NoReferenceLineError, PlutoFeatureConfig, PlutoFeaturizer, SkipInvalid
from planners.features.types import ARRAY_FIELDS
from surround_aug.datatypes import StaticObjects
from surround_aug.datatypes.builders import map_from_centerlines, straight_road
from surround_aug.datatypes.enums import AgentType, TrafficLight
from surround_aug.geometry.se2 import make_transform
from surround_aug.reframe import reframe

FEATURIZER = PlutoFeaturizer()
# map points 20 m apart from x = -97.3: none falls on the validity square's edge (|x| = 120), where rounding decides
SAMPLE = sample_from(
    [constant_velocity(0.0, 0.0, 10.0), constant_velocity(16.0, 0.0, 8.0), constant_velocity(-15.0, 3.5, 12.0)],
    straight_road(2, x0=-97.3),
)
REFERENCE = FEATURIZER(SAMPLE)

EXPECTED_DTYPES = {
    "agent_type": np.int64,
    "map_polygon_type": np.int64,
    "map_polygon_tl_status": np.int64,
    "static_type": np.int64,
    "agent_valid": np.bool_,
    "agent_target_valid": np.bool_,
    "ego_target_valid": np.bool_,
    "map_polygon_on_route": np.bool_,
    "map_polygon_has_speed_limit": np.bool_,
    "map_valid": np.bool_,
    "static_valid": np.bool_,
    "reference_valid": np.bool_,
}


def test_shapes_and_dtypes():
    f = FEATURIZER(highway_sample())
    n, h, fut, p = 3, 20, 80, 20
    shapes = {
        "ego_state": (7,),
        "agent_history": (n, h, 9),
        "agent_position": (n, 2),
        "agent_heading": (n,),
        "agent_velocity": (n, 2),
        "agent_shape": (n, 2),
        "agent_type": (n,),
        "agent_valid": (n,),
        "agent_target": (n, fut, 6),
        "agent_target_valid": (n, fut),
        "ego_target": (fut, 6),
        "ego_target_valid": (fut,),
        "map_point_position": (2, 3, p, 2),
        "map_point_vector": (2, 3, p, 2),
        "map_point_orientation": (2, 3, p),
        "map_polygon_center": (2, 3),
        "map_polygon_position": (2, 2),
        "map_polygon_orientation": (2,),
        "map_polygon_type": (2,),
        "map_polygon_on_route": (2,),
        "map_polygon_tl_status": (2,),
        "map_polygon_speed_limit": (2,),
        "map_polygon_has_speed_limit": (2,),
        "map_valid": (2, p),
        "static_position": (0, 2),
        "static_heading": (0,),
        "static_shape": (0, 2),
        "static_type": (0,),
        "static_valid": (0,),
        # two lines on the two-lane road: the ego's lane and its neighbour (the route rule)
        "reference_position": (2, 120, 2),
        "reference_vector": (2, 120, 2),
        "reference_orientation": (2, 120),
        "reference_valid": (2, 120),
        "reference_future_projection": (2, 8, 2),
    }
    assert set(shapes) == set(ARRAY_FIELDS)
    for name, shape in shapes.items():
        arr = getattr(f, name)
        assert arr.shape == shape, name
        assert arr.dtype == EXPECTED_DTYPES.get(name, np.float32), name
    assert f.scene_id == "test" and f.augmented is False


def test_agents_nearest_first_and_capped():
    s = highway_sample()  # agents at distances 16, 15.4, 40.2 from the ego
    f = FEATURIZER(s)
    np.testing.assert_allclose(f.agent_position, [[-15.0, 3.5], [16.0, 0.0], [-40.0, 3.5]], atol=1e-5)
    capped = PlutoFeaturizer(PlutoFeatureConfig(max_agents=2, agent_radius=16.5))(s)
    np.testing.assert_allclose(capped.agent_position, [[-15.0, 3.5], [16.0, 0.0]], atol=1e-5)
    radius = PlutoFeaturizer(PlutoFeatureConfig(agent_radius=15.5))(s)
    assert radius.num_agents == 1
    np.testing.assert_allclose(f.agent_shape, [[2.0, 4.8]] * 3)
    np.testing.assert_array_equal(f.agent_valid, True)


def test_difference_features_constant_velocity_in_a_rotated_scene():
    """Everything rotated by 90 deg and shifted: the ego frame undoes it, so dx = v dt along the ego's x."""
    s = sample_from(
        [constant_velocity(0.0, 0.0, 10.0), constant_velocity(10.0, 3.0, 8.0, 1.0)],
        straight_road(2),
    )
    pose = make_transform(100.0, -50.0, np.pi / 2)
    f = FEATURIZER(reframe(s, pose))  # the featurizer re-centres the sample on the ego
    hist = f.agent_history[0]
    np.testing.assert_allclose(hist[:, 0:2], np.tile([0.8, 0.1], (20, 1)), atol=1e-5)
    np.testing.assert_allclose(hist[:, 2:4], 0.0, atol=1e-5)  # constant velocity
    np.testing.assert_allclose(hist[:, 4:6], np.tile([1.0, 0.0], (20, 1)), atol=1e-6)  # constant heading
    np.testing.assert_allclose(hist[:, 6:9], np.tile([2.0, 4.8, 1.0], (20, 1)), atol=1e-6)
    np.testing.assert_allclose(f.agent_position[0], [10.0, 3.0], atol=1e-5)
    np.testing.assert_allclose(f.agent_velocity[0], [8.0, 1.0], atol=1e-5)
    np.testing.assert_allclose(f.agent_heading[0], np.arctan2(1.0, 8.0), atol=1e-6)
    # agent target: displacement from its current position, in the ego frame
    k = np.arange(1, 81)[:, None] * DT
    np.testing.assert_allclose(f.agent_target[0, :, 0:2], k * [8.0, 1.0], atol=1e-4)
    np.testing.assert_allclose(f.agent_target[0, :, 2:4], np.tile([1.0, 0.0], (80, 1)), atol=1e-6)


def test_invalid_history_steps_are_zeroed():
    valid = np.ones((2, T), bool)
    valid[1, :5] = False  # the agent appears at step 5
    valid[1, 12] = False
    agents = [constant_velocity(0.0, 0.0, 10.0), constant_velocity(10.0, 3.0, 8.0)]
    s = sample_from(agents, straight_road(2), valid=valid)
    hist = FEATURIZER(s).agent_history[0]
    pair_valid = valid[1, 1:21] & valid[1, :20]
    np.testing.assert_array_equal(hist[:, 8], pair_valid.astype(np.float32))
    np.testing.assert_array_equal(hist[~pair_valid], 0.0)
    np.testing.assert_allclose(hist[pair_valid, 0], 0.8, atol=1e-5)


def test_ego_targets_start_from_the_origin():
    f = FEATURIZER(highway_sample(ego_speed=10.0))
    k = np.arange(1, 81) * DT * 10.0
    np.testing.assert_allclose(f.ego_target[:, 0], k, atol=1e-4)
    np.testing.assert_allclose(f.ego_target[:, 1], 0.0, atol=1e-5)
    np.testing.assert_allclose(f.ego_target[:, 2:4], np.tile([1.0, 0.0], (80, 1)), atol=1e-6)
    np.testing.assert_allclose(f.ego_target[:, 4:6], np.tile([10.0, 0.0], (80, 1)), atol=1e-4)
    assert f.ego_target_valid.all()
    np.testing.assert_allclose(f.ego_state, [0, 0, 0, 10.0, 0, 0, 0], atol=1e-4)
    # the GT future at 1..8 s projected on the (straight) reference line: arc = 10 t, lateral 0
    np.testing.assert_allclose(
        f.reference_future_projection[0], np.stack([10.0 * np.arange(1, 9), np.zeros(8)], -1), atol=1e-4
    )


def test_on_route_traffic_lights_speed_limits_and_validity():
    m = map_from_centerlines([line(-100, 300), line(-100, 300, 3.5)], speed_limit=[15.0, np.nan])
    lights = np.full((2, T), TrafficLight.UNKNOWN, np.int8)
    lights[1, CURRENT] = TrafficLight.RED
    lights[1, CURRENT + 1 :] = TrafficLight.GREEN
    s = sample_from([constant_velocity(20.0, 0.0, 10.0)], m, route=(0,), lights=lights)
    f = PlutoFeaturizer(PlutoFeatureConfig(map_radius=50.0))(s)
    np.testing.assert_array_equal(f.map_polygon_on_route, [True, False])
    np.testing.assert_array_equal(f.map_polygon_tl_status, [TrafficLight.UNKNOWN, TrafficLight.RED])
    np.testing.assert_array_equal(f.map_polygon_has_speed_limit, [True, False])
    np.testing.assert_allclose(f.map_polygon_speed_limit, [15.0, 0.0])
    np.testing.assert_array_equal(f.map_polygon_type, [0, 0])
    # 21 points every 20 m from x = -100 (scene) = -120 (ego frame): segment starts -40 .. 40 are inside (-50, 50)
    starts = -120.0 + 20.0 * np.arange(20)
    np.testing.assert_array_equal(f.map_valid[0], np.abs(starts) < 50.0)
    np.testing.assert_allclose(f.map_point_position[0, 0, :, 0], starts, atol=1e-4)
    np.testing.assert_allclose(f.map_point_position[1, 1, :, 1], 3.5 + 1.75, atol=1e-5)  # left boundary of lane 1
    np.testing.assert_allclose(f.map_point_vector[0, 0], np.tile([20.0, 0.0], (20, 1)), atol=1e-4)
    np.testing.assert_allclose(f.map_polygon_center[0], [80.0, 0.0, 0.0], atol=1e-4)
    np.testing.assert_allclose(f.map_polygon_position[1], [-120.0, 3.5], atol=1e-4)


def test_polygons_outside_the_square_are_dropped_and_connectors_typed():
    m = map_from_centerlines(
        [line(-50, 50), line(50, 80), line(500, 600)], successors=[(0, 1)], is_connector=[False, True, False]
    )
    f = FEATURIZER(sample_from([constant_velocity(0.0, 0.0, 5.0)], m))
    np.testing.assert_array_equal(f.map_polygon_type, [0, 1])
    max_one = PlutoFeaturizer(PlutoFeatureConfig(max_polygons=1))(sample_from([constant_velocity(60.0, 0.0, 5.0)], m))
    np.testing.assert_array_equal(max_one.map_polygon_type, [1])  # the connector holds the nearest point


def test_former_ego_becomes_a_vehicle_and_static_objects_on_road_are_kept():
    statics = StaticObjects(
        position=np.asarray([[30.0, 0.5], [30.0, 40.0], [200.0, 0.0]]),
        heading=np.zeros(3),
        size=np.asarray([[1.0, 0.5]] * 3),
        object_type=np.asarray([2, 1, 3], np.int8),
    )
    m = map_from_centerlines([line(-100, 300)], static_objects=statics)
    s = sample_from(
        [constant_velocity(0.0, 0.0, 10.0), constant_velocity(10.0, 0.0, 10.0)],
        m,
        agent_type=[AgentType.VEHICLE, AgentType.EGO],
    )
    f = FEATURIZER(s)
    np.testing.assert_array_equal(f.agent_type, [AgentType.VEHICLE])
    # kept: the cone on the road; dropped: the barrier 40 m off the road and the object beyond 120 m
    np.testing.assert_allclose(f.static_position, [[30.0, 0.5]], atol=1e-5)
    np.testing.assert_allclose(f.static_shape, [[0.5, 1.0]])
    np.testing.assert_array_equal(f.static_type, [2])


def test_no_reference_line_raises_and_skip_invalid_counts():
    m = map_from_centerlines([line(-100, 300)])
    backwards = sample_from([constant_velocity(0.0, 0.0, -10.0)], m)  # against the lane direction
    with pytest.raises(NoReferenceLineError, match="scene 'test'.*reference_lines"):
        FEATURIZER(backwards)
    skip = SkipInvalid(FEATURIZER)
    items = [skip(backwards), skip(highway_sample())]
    assert items[0] is None and skip.skipped == 1
    batch = collate(items)
    assert batch.batch_size == 1 and batch.num_skipped == 1


@settings(max_examples=15, deadline=None)
@given(st.floats(-1e4, 1e4), st.floats(-1e4, 1e4), st.floats(-np.pi, np.pi))
def test_featurizer_does_not_mutate_and_is_frame_invariant(x, y, theta):
    """Features depend only on the scene, not on the frame it is stored in."""
    s = SAMPLE
    before = s.tracks.position.copy()
    b = FEATURIZER(reframe(s, make_transform(x, y, theta)))
    np.testing.assert_array_equal(s.tracks.position, before)
    for name in ARRAY_FIELDS:
        np.testing.assert_allclose(getattr(REFERENCE, name), getattr(b, name), atol=2e-4, err_msg=name)
