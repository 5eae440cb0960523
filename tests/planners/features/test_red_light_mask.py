"""PLUTO's red-light cut of the ego's GT future: known-answer cases on the T-junction."""

from __future__ import annotations

import numpy as np
from feature_scenes import CURRENT, T, constant_velocity, sample_from, t_junction_map

from planners.features import PlutoFeaturizer
from planners.features.red_light import red_light_entry
from planners.features.types import PlutoFeatureConfig
from surround_aug.datatypes.enums import TrafficLight


def _sample(x0: float, light: int, route=(0, 1, 3)):
    """Ego at (x0, 0) driving +x at 5 m/s towards connector 1 (which starts at x = 0)."""
    m = t_junction_map()
    lights = np.full((m.num_lanes, T), TrafficLight.UNKNOWN, np.int8)
    lights[1] = light
    return sample_from([constant_velocity(x0, 0.0, 5.0)], m, route=route, lights=lights, heading=np.zeros((1, T)))


def test_the_future_is_cut_where_the_ego_enters_the_red_connector():
    # ego at x = -10 at 5 m/s: x(k) = -10 + 0.5 (k + 1) for future index k; connector 1 starts at x = 0 -> k = 19
    s = _sample(-10.0, TrafficLight.RED)
    assert red_light_entry(s) == 19
    f = PlutoFeaturizer(PlutoFeatureConfig(max_ref_points=60, ref_line_spacing=2.0))(s)
    assert f.ego_target_valid[:19].all() and not f.ego_target_valid[19:].any()
    assert (f.ego_target[19:] == 0).all()
    off = PlutoFeaturizer(PlutoFeatureConfig(max_ref_points=60, ref_line_spacing=2.0, mask_red_light_future=False))(s)
    assert off.ego_target_valid.all()


def test_no_cut_on_green_off_route_or_when_already_inside():
    assert red_light_entry(_sample(-10.0, TrafficLight.GREEN)) is None
    # connector 1 is red but the route turns left through connector 2: the ego's route has no red lane
    assert red_light_entry(_sample(-10.0, TrafficLight.RED, route=(0, 2, 4))) is None
    # the ego is already inside the red connector at the current step: past the stop line, no cut
    inside = _sample(5.0, TrafficLight.RED)
    assert inside.tracks.position[0, CURRENT, 0] == 5.0
    assert red_light_entry(inside) is None
