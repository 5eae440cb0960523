"""PLUTO feature cache: layout, dtypes/shapes, numpy-1 pickles, and both directions on a real NGSIM scene."""

from __future__ import annotations

import gzip
import pickle

import numpy as np
import pytest

import planners.features.pluto_cache_writer as writer
from surround_aug.datatypes import SampleWindow
from surround_aug.errors import DataFormatError
from surround_aug.io import pluto_cache as pc
from surround_aug.io.nuplan import load_nuplan
from surround_aug.io.scenario_filter import ScenarioFilter
from surround_aug.reframe import recenter_on, to_scene_frame
from surround_aug.windows import make_sample

#: key -> (dtype, shape with A/M/R/S/T symbols), NUPLAN_SCHEMA.md §4.2.
TABLE = {
    "current_state": ("float64", (7,)),
    "origin": ("float64", (2,)),
    "agent.position": ("float64", ("A", 101, 2)),
    "agent.heading": ("float64", ("A", 101)),
    "agent.velocity": ("float64", ("A", 101, 2)),
    "agent.shape": ("float64", ("A", 101, 2)),
    "agent.category": ("int8", ("A",)),
    "agent.valid_mask": ("bool", ("A", 101)),
    "agent.target": ("float64", ("A", 80, 3)),
    "static_objects.position": ("float64", ("S", 2)),
    "static_objects.heading": ("float64", ("S",)),
    "static_objects.shape": ("float64", ("S", 2)),
    "static_objects.category": ("float64", ("S",)),
    "static_objects.valid_mask": ("bool", ("S",)),
    "map.point_position": ("float64", ("M", 3, 20, 2)),
    "map.point_vector": ("float64", ("M", 3, 20, 2)),
    "map.point_orientation": ("float64", ("M", 3, 20)),
    "map.point_side": ("int8", ("M", 3)),
    "map.polygon_center": ("float64", ("M", 3)),
    "map.polygon_position": ("float64", ("M", 2)),
    "map.polygon_orientation": ("float64", ("M",)),
    "map.polygon_type": ("int8", ("M",)),
    "map.polygon_on_route": ("bool", ("M",)),
    "map.polygon_tl_status": ("int8", ("M",)),
    "map.polygon_speed_limit": ("float64", ("M",)),
    "map.polygon_has_speed_limit": ("bool", ("M",)),
    "map.polygon_road_block_id": ("int32", ("M",)),
    "map.valid_mask": ("bool", ("M", 20)),
    "reference_line.position": ("float64", ("R", 120, 2)),
    "reference_line.vector": ("float64", ("R", 120, 2)),
    "reference_line.orientation": ("float64", ("R", 120)),
    "reference_line.valid_mask": ("bool", ("R", 120)),
    "reference_line.future_projection": ("float64", ("R", 8, 2)),
    "causal.leading_agent_mask": ("bool", ("A",)),
    "causal.leading_distance": ("float64", ("A",)),
    "causal.interaction_label": ("float64", ("A",)),
    "causal.ego_care_red_light_mask": ("bool", ("M",)),
    "causal.fixed_ego_future_valid_mask": ("bool", (80,)),
    "cost_maps": ("float16", (600, 600, 1)),
}


def _get(d, key):
    for part in key.split("."):
        d = d[part]
    return d


@pytest.fixture(scope="module")
def nuplan_sample(nuplan_fixture):
    scene = next(iter(load_nuplan(nuplan_fixture.db)))
    return make_sample(scene, 20, SampleWindow())


@pytest.fixture(scope="module")
def cache(nuplan_sample, tmp_path_factory):
    root = tmp_path_factory.mktemp("cache")
    entry = writer.write_entry(
        root,
        "2021.07.16.20.45.29_veh-35_01095_01486",
        "starting_left_turn",
        nuplan_sample.provenance.scene_id,
        nuplan_sample,
    )
    return root, entry


def test_written_feature_matches_the_table(cache):
    _, entry = cache
    with gzip.open(entry / "feature.gz", "rb") as fh:
        raw = fh.read()
    assert b"numpy._core" not in raw and b"numpy.core.multiarray" in raw  # loadable by numpy 1.x
    assert raw[:2] == b"\x80\x04"  # protocol 4
    data = pickle.loads(raw)["data"]
    sizes = {}
    for key, (dtype, shape) in TABLE.items():
        arr = _get(data, key)
        assert arr.dtype == np.dtype(dtype), key
        assert arr.ndim == len(shape), key
        for sym, n in zip(shape, arr.shape, strict=True):
            if isinstance(sym, str):
                assert sizes.setdefault(sym, n) == n, f"{key}: inconsistent {sym}"
            else:
                assert n == sym, key
    assert isinstance(data["angle"], np.float64)
    assert isinstance(data["causal"]["is_waiting_for_red_light_without_lead"], bool)
    assert data["reference_line"]["valid_mask"].any()
    assert data["agent"]["category"][0] == 0 and (data["current_state"][:3] == 0).all()
    assert np.allclose(data["map"]["point_side"], [0, 1, 2])
    traj = pickle.loads(gzip.decompress((entry / "trajectory.gz").read_bytes()))["data"]
    assert traj.dtype == np.float32 and traj.shape == (8, 3)
    assert np.allclose(traj[:, :2], data["agent"]["position"][0, 30::10][:8, :2], atol=1e-5)


def test_ego_frame_is_the_rear_axle(cache, nuplan_sample):
    _, entry = cache
    data = pc.read_gz_pickle(entry / "feature.gz")
    s = recenter_on(nuplan_sample, 0)
    # rear axle at the origin: the box centre is 1.461 m ahead along +x
    assert np.allclose(data["agent"]["position"][0, 20], 0.0, atol=1e-9)
    others = data["agent"]["position"][1:, 20]
    d_written = np.linalg.norm(others - [pc.REAR_AXLE_TO_CENTER, 0.0], axis=-1)
    present = np.flatnonzero(s.tracks.valid[1:, 20]) + 1
    d_true = np.sort(np.linalg.norm(s.tracks.position[present, 20], axis=-1))[: len(others)]
    assert np.allclose(d_written, d_true, atol=1e-9)  # nearest first, box-centre distances kept
    # target: displacement from the current pose
    a = data["agent"]
    ok = a["valid_mask"][:, 21:]
    assert np.allclose(a["target"][..., :2][ok], (a["position"][:, 21:] - a["position"][:, 20:21])[ok])
    # cost map: + inside at the ego (it is on a lane), pixel (300, 300 + x/0.2) is x m ahead
    assert data["cost_maps"][300, 300, 0] > 0


def test_read_back_gives_the_sample_in_its_scene_frame(cache, nuplan_sample):
    _, entry = cache
    back = pc.read_entry(entry / "feature.gz")
    assert back.provenance.scene_id == entry.name and back.tags == ("starting_left_turn",)
    world = to_scene_frame(back)
    src = nuplan_sample.tracks
    assert np.allclose(world.tracks.position[0], src.position[0], atol=1e-9)
    assert np.allclose(np.cos(world.tracks.heading[0] - src.heading[0]), 1.0)
    assert np.allclose(world.tracks.velocity[0], src.velocity[0], atol=1e-9)
    # every read agent is a source agent at the same place over the window
    for k in range(1, world.tracks.num_agents):
        v = world.tracks.valid[k]
        gap = np.linalg.norm(src.position[:, v] - world.tracks.position[k, v][None], axis=-1).max(-1)
        j = int(np.argmin(gap))
        assert gap[j] < 1e-9 and (src.valid[j] == v).all()
    # lanes: 21 resampled points on the source centerline, same ends; route kept
    src_map = nuplan_sample.map
    ids = {str(i).split(":")[0] for i in src_map.lane_ids[nuplan_sample.route_lanes]}
    assert {str(i).split(":")[0] for i in back.map.lane_ids[back.route_lanes]} == ids
    starts = world.map.centerlines.points[world.map.centerlines.offsets[:-1]]
    src_starts = src_map.centerlines.points[src_map.centerlines.offsets[:-1]]
    assert np.linalg.norm(starts[:, None] - src_starts[None], axis=-1).min(1).max() < 1e-9
    assert back.traffic_lights.shape == (back.map.num_lanes, 101)
    assert len(back.map.successors) > 0 and len(back.map.static_objects) == 1


def test_rewrite_is_stable(cache, tmp_path):
    _, entry = cache
    first = pc.read_gz_pickle(entry / "feature.gz")
    again, _ = writer.sample_to_feature(pc.read_entry(entry / "feature.gz"))
    for key in (
        "origin",
        "agent.position",
        "agent.heading",
        "agent.velocity",
        "agent.shape",
        "agent.valid_mask",
        "agent.target",
        "map.polygon_type",
        "map.polygon_on_route",
        "map.polygon_road_block_id",
        "map.polygon_tl_status",
        "static_objects.position",
    ):
        a, b = _get(first, key), _get(again, key)
        assert a.shape == b.shape and np.allclose(a, b, atol=1e-6), key
    assert np.allclose(first["angle"], again["angle"])
    pts_a, pts_b = first["map"]["point_position"], again["map"]["point_position"]
    # polylines are resampled a second time by arc length along chords of a curve: cm, not exact
    assert pts_a.shape == pts_b.shape and np.abs(pts_a - pts_b).max() < 0.1
    assert np.abs(pts_a[:, :, 0] - pts_b[:, :, 0]).max() < 1e-6  # first points are kept exactly


def test_dataset_discovery_filter_and_augmentation(cache, nuplan_sample):
    root, entry = cache
    lonely = root / "log2" / "stationary_in_traffic" / "00000000000000aa"
    lonely.mkdir(parents=True)
    (lonely / "feature.gz").write_bytes((entry / "feature.gz").read_bytes())  # no trajectory.gz: skipped
    ds = pc.PlutoCacheDataset(root)
    assert len(ds) == 1 and ds.skipped == 1 and ds.scene_id_of(0) == entry.name
    assert len(pc.PlutoCacheDataset(root, ScenarioFilter(scenario_types=("changing_lane",)))) == 0
    from surround_aug.dataset import SurroundAugDataset
    from surround_aug.policies import PerScene

    aug = SurroundAugDataset(ds, policy=PerScene(2, 0.5), progress=False)
    assert len(aug) >= 2
    item = aug[len(aug) - 1]
    assert item.provenance.augmented and item.tracks.valid[0, item.current]
    writer.sample_to_feature(aug[0])  # an expert sample writes back


def test_reader_refuses_foreign_globals(tmp_path):
    bad = tmp_path / "feature.gz"
    with gzip.open(bad, "wb") as fh:
        pickle.dump({"data": {"x": pytest.approx}}, fh)
    with pytest.raises(DataFormatError, match="refusing global"):
        pc.read_gz_pickle(bad)
    with gzip.open(bad, "wb") as fh:
        pickle.dump({"data": {}}, fh)
    with pytest.raises(DataFormatError, match="element 'agent.position'"):
        pc.read_entry(bad)


def test_resample_polylines_hand_case():
    from surround_aug.datatypes import Polylines

    pl = Polylines.from_list([np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0]]), np.array([[5.0, 5.0], [5.0, 9.0]])])
    out = writer.resample_polylines(pl, 5)
    assert np.allclose(out[0], [[0, 0], [1, 0], [2, 0], [2, 1], [2, 2]])
    assert np.allclose(out[1], [[5, 5], [5, 6], [5, 7], [5, 8], [5, 9]])


def _reduce_payload(module: str, name: str, *args: str) -> bytes:
    """A protocol-4 pickle that calls ``module.name(*args)`` when loaded (STACK_GLOBAL, then REDUCE)."""

    def text(value: str) -> bytes:
        raw = value.encode()
        return b"\x8c" + bytes([len(raw)]) + raw  # SHORT_BINUNICODE

    call_args = b"".join(text(a) for a in args) + (b"}" if name == "runstring" else b"")  # runstring(code, dict)
    tuple_op = {1: b"\x85", 2: b"\x86"}[len(args) + (name == "runstring")]
    return b"\x80\x04" + text(module) + text(name) + b"\x93" + call_args + tuple_op + b"R."


@pytest.mark.parametrize(
    "module, name, code",
    [
        ("numpy.lib._npyio_impl", "os.system", "touch {marker}"),  # a dotted name reaches os through the module
        ("numpy.testing._private.utils", "runstring", "open({marker!r}, 'w').close()"),  # exec
    ],
)
def test_a_cache_file_never_executes_code(tmp_path, module, name, code):
    """Both payloads ran code under a ``numpy.*`` prefix rule; the exact allow-list refuses them, naming the file
    and the global, and the marker file is never created."""
    marker = tmp_path / "pwned"
    payload = _reduce_payload(module, name, code.format(marker=str(marker)))
    bad = tmp_path / "log" / "type" / "token" / "feature.gz"
    bad.parent.mkdir(parents=True)
    with gzip.open(bad, "wb") as fh:
        fh.write(payload)
    with pytest.raises(DataFormatError, match=rf"{bad}.*refusing global {module}\.{name}"):
        pc.read_gz_pickle(bad)
    assert not marker.exists()


def test_every_global_the_writer_emits_is_allowed(tmp_path):
    """What numpy 1 / 2 pickling of arrays, dtypes and scalars emits at protocols 2, 4 and 5 stays readable."""
    import numpy as np

    data = {"data": {"a": np.zeros((3, 2), np.float32), "b": np.array([True]), "c": np.float64(3.0), "d": [np.int8(1)]}}
    for blob in (writer.dumps_numpy1(data), *(pickle.dumps(data, protocol=p) for p in (2, 4, 5))):
        path = tmp_path / "f.gz"
        with gzip.open(path, "wb") as fh:
            fh.write(blob)
        got = pc.read_gz_pickle(path)
        np.testing.assert_array_equal(got["a"], data["data"]["a"])
        assert got["c"] == 3.0 and got["d"][0] == 1 and got["b"].dtype == bool


def _flatten(data: dict, prefix: str = "") -> dict:
    out = {}
    for key, value in data.items():
        if isinstance(value, dict):
            out.update(_flatten(value, f"{prefix}{key}."))
        else:
            out[f"{prefix}{key}"] = value
    return out


def test_the_transform_gives_what_the_cache_holds_key_by_key_inside_loader_workers(cache, nuplan_sample):
    """``SurroundAugDataset(transform=PlutoFeatureTransform())`` yields PLUTO's feature dict: the same keys, dtypes,
    shapes and values as the ``feature.gz`` the writer stored for that sample (read back as PLUTO would), also when
    built in a DataLoader worker; augmented items come out in the selected vehicle's frame, in the same layout."""
    from torch.utils.data import DataLoader

    from surround_aug.dataset import SurroundAugDataset
    from surround_aug.policies import PerScene

    _, entry = cache
    with gzip.open(entry / "feature.gz", "rb") as fh:
        stored = _flatten(pickle.load(fh)["data"])
    transform = writer.PlutoFeatureTransform()
    direct = _flatten(transform(nuplan_sample))
    assert set(direct) == set(stored) and set(TABLE) <= set(stored)
    for key, value in stored.items():
        got = direct[key]
        assert type(got) is type(value), key
        if isinstance(value, np.ndarray):
            assert got.dtype == value.dtype and got.shape == value.shape, key
            np.testing.assert_array_equal(got, value, err_msg=key)
        else:
            assert got == value, key

    aug = SurroundAugDataset([nuplan_sample], policy=PerScene(2, 0.5), transform=transform, progress=False)
    items = [x for batch in DataLoader(aug, batch_size=1, num_workers=1, collate_fn=list) for x in batch]
    assert len(items) == len(aug) >= 2
    first = _flatten(items[0])
    for key in stored:
        assert type(first[key]) is type(stored[key]), key
        if isinstance(stored[key], np.ndarray):
            np.testing.assert_array_equal(first[key], stored[key], err_msg=key)
    other = _flatten(items[1])
    assert {k: (v.dtype, v.ndim) for k, v in other.items() if isinstance(v, np.ndarray)} == {
        k: (v.dtype, v.ndim) for k, v in stored.items() if isinstance(v, np.ndarray)
    }
    assert not np.array_equal(other["map.polygon_center"], first["map.polygon_center"])  # another ego's frame


def test_a_pluto_cache_is_a_closed_loop_test_source(nuplan_sample, tmp_path) -> None:
    """``test_source: pluto_cache``: each cache entry is one closed-loop scenario from its current step (the entry
    holds 2 s of history and 8 s of future, so an episode is at most 8 s)."""
    from planners.datamodule import DrivingDataModule

    log, kind, token = "2021.07.16.20.45.29_veh-35_01095_01486", "starting_left_turn", nuplan_sample.provenance.scene_id
    writer.write_entry(tmp_path, log, kind, token, nuplan_sample)  # a cache of one entry
    data = DrivingDataModule(test_source="pluto_cache", test_paths=[str(tmp_path)])
    (scenario,) = data.test_scenarios()
    assert scenario.scene.source == "pluto_cache" and scenario.scene.num_steps == 101  # 21 history + 80 future
    assert scenario.start_step == 20 and scenario.expert_row == 0  # the cache's ego, at its current step
