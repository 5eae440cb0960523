"""Scene cache: exact round trip, atomic naming, and clear errors on broken files."""

from __future__ import annotations

import dataclasses
import io
import zipfile
import zlib

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from surround_aug.datatypes import AgentType, Polylines, StaticObjects, TrafficLight
from surround_aug.datatypes.builders import scene_from_tracks, straight_road, tracks_from_positions
from surround_aug.errors import DataFormatError
from surround_aug.io.scene_cache import SUFFIX, _read_npy, read_scene, scene_to_arrays, write_scene, write_scenes


def rich_scene(scene_id: str = "rich/scene 1"):
    """A scene with every optional map layer filled, so each array takes part in the round trip."""
    t = 12
    xs = np.arange(t) * 1.5
    pos = np.stack(
        [
            np.stack([xs, np.zeros(t)], -1),
            np.stack([xs + 10, np.full(t, 3.5)], -1),
            np.stack([np.full(t, 5.0), np.linspace(-3, 3, t)], -1),
        ]
    )
    valid = np.ones((3, t), bool)
    valid[1, 8:] = False
    tracks = tracks_from_positions(
        pos, 0.1, valid=valid, agent_type=[AgentType.VEHICLE, AgentType.VEHICLE, AgentType.PEDESTRIAN]
    )
    tracks = tracks.replace(track_id=np.asarray(["ego", "car-7", "ped"]))
    base = straight_road(2)
    m = base.replace(
        is_connector=np.array([False, True]),
        speed_limit=np.array([13.4, np.nan]),
        successors=np.array([[0, 1]]),
        crosswalks=Polylines.from_list([np.array([[0, -2], [2, -2], [2, 6], [0, 6.0]])]),
        stop_lines=np.array([[[20.0, -1.75], [20.0, 1.75]]]),
        stop_line_lane=np.array([0]),
        drivable_areas=Polylines.from_list([np.array([[-5, -5], [5, -5], [5, 5.0]])]),
        static_objects=StaticObjects(
            np.array([[3.0, 4.0]]), np.array([0.3]), np.array([[0.5, 0.5]]), np.array([2], np.int8)
        ),
    )
    lights = np.full((2, t), TrafficLight.UNKNOWN, np.int8)
    lights[0, :5] = TrafficLight.RED
    return scene_from_tracks(
        tracks,
        m,
        0.1,
        expert_index=0,
        scene_id=scene_id,
        source="commonroad",
        traffic_lights=lights,
        route_lanes=np.array([0, 1]),
        world_from_scene=np.array([100.0, -20.0, 0.5]),
        source_file="/x/y.xml.gz",
        tags=("urban", "intersection"),
    )


def assert_same_scene(a, b):
    arrays_a, scalars_a = scene_to_arrays(a)
    arrays_b, scalars_b = scene_to_arrays(b)
    assert scalars_a == scalars_b
    assert arrays_a.keys() == arrays_b.keys()
    for key in arrays_a:
        assert arrays_a[key].dtype == arrays_b[key].dtype, key
        np.testing.assert_array_equal(arrays_a[key], arrays_b[key], err_msg=key)


def test_round_trip_is_exact(tmp_path):
    scene = rich_scene()
    path = write_scene(scene, tmp_path / f"s{SUFFIX}")
    back = read_scene(path)
    assert_same_scene(scene, back)
    assert back.tags == ("urban", "intersection") and isinstance(back.dt, float)
    assert back.tracks.track_id.tolist() == ["ego", "car-7", "ped"]
    # every dataclass array field took part (no field silently left out)
    arrays, _ = scene_to_arrays(scene)
    assert {
        "tracks.position",
        "map.centerlines.offsets",
        "map.static_objects.object_type",
        "traffic_lights",
        "map.stop_line_lane",
        "route_lanes",
        "world_from_scene",
    } <= arrays.keys()


def test_folder_target_and_write_scenes(tmp_path):
    scene = rich_scene()
    path = write_scene(scene, tmp_path)
    assert path == tmp_path / f"rich_scene_1{SUFFIX}"
    paths = write_scenes([rich_scene("a"), rich_scene("b")], tmp_path / "out")
    assert [p.name for p in paths] == ["a.scene.npz", "b.scene.npz"]
    assert [read_scene(p).scene_id for p in paths] == ["a", "b"]
    assert not list((tmp_path / "out").glob(".*tmp"))  # no temporary leftovers


def test_write_scenes_refuses_name_collisions(tmp_path):
    with pytest.raises(ValueError, match="would both be cached"):
        write_scenes([rich_scene("a/b"), rich_scene("a_b")], tmp_path)


def test_bad_suffix(tmp_path):
    with pytest.raises(ValueError, match=r"must end with '\.scene\.npz'"):
        write_scene(rich_scene(), tmp_path / "x.npz")


def test_truncated_file_names_the_file(tmp_path):
    path = write_scene(rich_scene(), tmp_path / f"s{SUFFIX}")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(DataFormatError, match=r"file '.*s\.scene\.npz', element 'npz'"):
        read_scene(path)


def test_missing_array_is_named(tmp_path):
    path = write_scene(rich_scene(), tmp_path / f"s{SUFFIX}")
    broken = tmp_path / f"broken{SUFFIX}"
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(broken, "w") as dst:
        for item in src.infolist():
            if item.filename != "tracks.heading.npy":
                dst.writestr(item, src.read(item.filename))
    with pytest.raises(DataFormatError, match=r"broken\.scene\.npz', element 'tracks\.heading': array missing"):
        read_scene(broken)


def test_corrupt_member_is_named(tmp_path):
    path = write_scene(rich_scene(), tmp_path / f"s{SUFFIX}")
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as z:
        info = z.getinfo("tracks.velocity.npy")
    start = info.header_offset + 30 + len(info.filename) + 200  # inside the member's data
    data[start : start + 8] = b"\xff" * 8
    path.write_bytes(bytes(data))
    with pytest.raises(DataFormatError, match=r"element 'tracks\.velocity'"):
        read_scene(path)


def test_a_compressed_archive_reads_through_zipfile_and_arrays_are_writable_views(tmp_path):
    """The stored members of ``np.savez`` are sliced from the file's bytes; a deflated archive (``np.savez_compressed``
    or a re-zip) goes through ``zipfile`` and reads the same scene. The arrays are aligned and writable, and writing
    one leaves the others as they were."""
    scene = rich_scene()
    path = write_scene(scene, tmp_path / f"s{SUFFIX}")
    deflated = tmp_path / f"deflated{SUFFIX}"
    with zipfile.ZipFile(path) as src, zipfile.ZipFile(deflated, "w", zipfile.ZIP_DEFLATED) as dst:
        for item in src.infolist():
            dst.writestr(item.filename, src.read(item.filename))
    stored, compressed = read_scene(path), read_scene(deflated)
    for got in (stored, compressed):
        np.testing.assert_array_equal(got.tracks.position, scene.tracks.position)
        np.testing.assert_array_equal(got.map.centerlines.points, scene.map.centerlines.points)
    for got in (stored, compressed):
        for arr in (got.tracks.position, got.tracks.heading, got.map.centerlines.points, got.tracks.valid):
            assert arr.flags.aligned and arr.flags.writeable
    heading = stored.tracks.heading.copy()
    stored.tracks.position[...] = 1e6
    np.testing.assert_array_equal(stored.tracks.heading, heading)


def test_foreign_npz(tmp_path):
    path = tmp_path / f"foreign{SUFFIX}"
    np.savez(path, a=np.zeros(3))
    with pytest.raises(DataFormatError, match="element '__header__'"):
        read_scene(path)


def test_fields_follow_the_dataclasses():
    scene = rich_scene()
    arrays, scalars = scene_to_arrays(scene)
    n_leaf = sum(1 for f in dataclasses.fields(scene) if f.name not in ("tracks", "map"))
    assert len(scalars) + sum(1 for k in arrays if "." not in k) == n_leaf


_DTYPES = ["<f8", "<f4", "<i8", "|i1", "|b1", "<U7", ">f8", "<u2"]


@settings(max_examples=60, deadline=None)
@given(
    dtype=st.sampled_from(_DTYPES),
    shape=st.lists(st.integers(0, 4), min_size=0, max_size=3).map(tuple),
    fortran=st.booleans(),
    seed=st.integers(0, 2**31 - 1),
)
def test_the_fast_member_reader_equals_numpys(dtype, shape, fortran, seed):
    """Every array ``np.save`` writes (any plain dtype and byte order, empty and 0-d shapes, C or Fortran order)
    reads back equal, with its dtype and shape, and writable, as ``np.load`` gives it."""
    rng = np.random.default_rng(seed)
    raw = rng.integers(0, 100, size=shape)
    array = raw.astype(str).astype(dtype) if dtype.startswith("<U") else raw.astype(dtype)
    if fortran:
        array = np.asfortranarray(array)
    buffer = io.BytesIO()
    np.save(buffer, array, allow_pickle=False)
    got = _read_npy(buffer.getvalue())
    want = np.load(io.BytesIO(buffer.getvalue()), allow_pickle=False)
    assert got.dtype == want.dtype and got.shape == want.shape and got.flags.writeable
    np.testing.assert_array_equal(got, want)


def test_the_fast_member_reader_refuses_object_and_truncated_arrays_and_reads_structured_ones():
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.array([{"a": 1}], dtype=object), allow_pickle=True)
    with pytest.raises(ValueError, match="pickle"):
        _read_npy(buffer.getvalue())
    buffer = io.BytesIO()
    np.save(buffer, np.arange(10.0))
    with pytest.raises(EOFError, match="truncated"):
        _read_npy(buffer.getvalue()[:-8])
    with pytest.raises(ValueError, match="magic"):
        _read_npy(b"not an array")
    structured = np.array([(1, 2.5)], dtype=[("a", "<i4"), ("b", "<f8")])
    buffer = io.BytesIO()
    np.save(buffer, structured)
    np.testing.assert_array_equal(_read_npy(buffer.getvalue()), structured)  # numpy's own reader for the rest


def test_the_struct_directory_equals_zipfiles_and_other_archives_fall_back(tmp_path):
    """The central directory parsed with ``struct`` lists what ``zipfile`` lists (names, CRC-32, sizes, offsets); an
    archive with a comment (or zip64 records) is left to ``zipfile`` and reads the same scene."""
    from surround_aug.io.scene_cache import _stored_members

    scene = rich_scene()
    path = write_scene(scene, tmp_path / f"s{SUFFIX}")
    members = _stored_members(memoryview(path.read_bytes()))
    with zipfile.ZipFile(path) as z:
        infos = {i.filename[:-4]: i for i in z.infolist()}
    assert members is not None and members.keys() == infos.keys()
    for name, member in members.items():
        info = infos[name]
        assert (member.crc, member.size, member.header_offset) == (info.CRC, info.file_size, info.header_offset)
        assert (member.method, member.flags) == (info.compress_type, info.flag_bits)
    with zipfile.ZipFile(path, "a") as z:
        z.comment = b"a comment"
    assert _stored_members(memoryview(path.read_bytes())) is None
    assert_same_scene(read_scene(path), scene)
    assert _stored_members(memoryview(b"PK\x05\x06" + bytes(10))) is None  # too short for an end record


def test_a_scene_read_without_validation_is_the_validated_one_and_skips_the_validation_and_crcs(tmp_path):
    from surround_aug.datatypes import Scene
    from surround_aug.errors import SceneValidationError

    scene = rich_scene()
    path = write_scene(scene, tmp_path / f"s{SUFFIX}")
    assert_same_scene(read_scene(path, validate=False), read_scene(path))
    with np.load(path) as z:  # the same archive with a NaN where the first agent is observed
        arrays = {k: z[k] for k in z.files}
    arrays["tracks.position"][0, 0, 0] = np.nan
    np.savez(path, **arrays)
    with pytest.raises(SceneValidationError, match="tracks.position"):
        read_scene(path)
    assert np.isnan(read_scene(path, validate=False).tracks.position[0, 0, 0])
    with pytest.raises(TypeError, match="no field"):
        Scene.unvalidated(scene_id="x", nonsense=1)
    path = write_scene(scene, path)  # a byte of a member's data changed: the CRC-32 check reports it, if it runs
    data = bytearray(path.read_bytes())
    with zipfile.ZipFile(path) as z:
        info = z.getinfo("tracks.heading.npy")
    npy = data.index(b"\x93NUMPY", info.header_offset)  # the member's .npy: magic, version, header length
    data[npy + 10 + int.from_bytes(data[npy + 8 : npy + 10], "little")] ^= 0xFF  # its first data byte
    path.write_bytes(bytes(data))
    with pytest.raises(DataFormatError, match="bad CRC-32"):
        read_scene(path)
    assert not np.array_equal(read_scene(path, validate=False).tracks.heading, scene.tracks.heading)


def test_a_cached_dataset_validates_at_listing_and_again_only_files_changed_since(tmp_path, monkeypatch):
    """Listing validates every file once; items read unchanged files without validating them again; a file
    rewritten after the listing (another size or modification time) is validated on its read and reported with
    its name."""
    import os

    from surround_aug.datasets import CachedSceneDataset
    from surround_aug.datatypes import Scene
    from surround_aug.errors import SceneValidationError

    paths = [write_scene(rich_scene(f"scene-{i}"), tmp_path / f"s{i}{SUFFIX}") for i in range(3)]
    calls = []
    original = Scene.validate
    monkeypatch.setattr(Scene, "validate", lambda self: (calls.append(self.scene_id), original(self))[1])
    dataset = CachedSceneDataset(paths, cache_size=1)
    assert sorted(calls) == ["scene-0", "scene-1", "scene-2"]
    calls.clear()
    assert [dataset.scene(i).scene_id for i in (0, 1, 0, 2)] == ["scene-0", "scene-1", "scene-0", "scene-2"]
    assert calls == []  # four reads from disk (cache of 1), none validated again
    with np.load(paths[1]) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["tracks.position"][0, 0, 0] = np.nan
    np.savez(paths[1], **arrays)
    stat = paths[1].stat()
    os.utime(paths[1], ns=(stat.st_atime_ns, stat.st_mtime_ns + 10**9))
    with pytest.raises(SceneValidationError, match=r"s1\.scene\.npz"):
        dataset.scene(1)
    assert calls == ["scene-1"]
    assert dataset.subset([0]).scene(0).scene_id == "scene-0" and calls == ["scene-1"]


def test_scenes_of_one_map_share_the_map_object_read_with_a_table(tmp_path):
    """Read with a :class:`SharedMaps`, scenes whose files store the same map get one map object (its derived caches
    computed once), scenes of another map their own; each scene equals the one read without the table; the table
    keeps its ``size`` most recently used maps."""
    from surround_aug.datatypes.builders import straight_road
    from surround_aug.io.scene_cache import SharedMaps

    one = [write_scene(rich_scene(f"one-{i}"), tmp_path / f"one{i}{SUFFIX}") for i in range(3)]
    base = rich_scene("other")
    lights = np.concatenate([base.traffic_lights, base.traffic_lights[:1]])  # one row per lane of the 3-lane road
    other_scene = dataclasses.replace(base, map=straight_road(3), traffic_lights=lights, route_lanes=np.array([0]))
    other = write_scene(other_scene, tmp_path / f"other{SUFFIX}")
    table = SharedMaps(size=2)
    first = read_scene(one[0], maps=table)
    roadblocks = first.map.roadblocks  # computed once, kept by the shared object
    for path in one[1:]:
        got = read_scene(path, validate=False, maps=table)
        assert got.map is first.map and got.map.__dict__["roadblocks"] is roadblocks
        assert_same_scene(got, read_scene(path))
    assert read_scene(one[2], maps=table).map is first.map  # validated read: shared too
    separate = read_scene(other, maps=table)
    assert separate.map is not first.map and separate.map.num_lanes == 3 and len(table) == 2
    assert_same_scene(separate, read_scene(other))
    table_of_one = SharedMaps(size=1)
    a = read_scene(one[0], maps=table_of_one)
    read_scene(other, maps=table_of_one)  # evicts the first map
    assert read_scene(one[1], maps=table_of_one).map is not a.map and len(table_of_one) == 1
    with pytest.raises(ValueError, match="size must be >= 1"):
        SharedMaps(size=0)


def test_a_map_is_shared_by_its_digest_which_a_validated_read_checks(tmp_path):
    """A validated read hashes the map's arrays (a corrupt map member is named by its CRC-32 check first) and
    refuses a header whose ``map_digest`` is not theirs; a trusted read takes the recorded digest (its file was
    validated before), so a table hit touches none of the map's arrays."""
    import json

    from surround_aug.io.scene_cache import SharedMaps

    paths = [write_scene(rich_scene(f"s{i}"), tmp_path / f"s{i}{SUFFIX}") for i in range(2)]
    table = SharedMaps()
    shared = read_scene(paths[0], maps=table).map
    data = bytearray(paths[1].read_bytes())
    with zipfile.ZipFile(paths[1]) as z:
        info = z.getinfo("map.centerlines.points.npy")
    npy = data.index(b"\x93NUMPY", info.header_offset)
    data[npy + 10 + int.from_bytes(data[npy + 8 : npy + 10], "little")] ^= 0xFF
    paths[1].write_bytes(bytes(data))
    with pytest.raises(DataFormatError, match=r"map\.centerlines\.points.*bad CRC-32"):
        read_scene(paths[1], maps=table)
    assert read_scene(paths[1], validate=False, maps=table).map is shared
    with np.load(paths[0]) as z:
        arrays = {k: z[k] for k in z.files}
    header = json.loads(bytes(arrays.pop("__header__")).decode())
    header["map_digest"] = "0" * 32
    np.savez(paths[1], __header__=np.frombuffer(json.dumps(header).encode(), np.uint8), **arrays)
    for maps in (None, SharedMaps()):
        with pytest.raises(DataFormatError, match="map_digest 0{32} is not that of the map's arrays"):
            read_scene(paths[1], maps=maps)


def test_a_cached_dataset_shares_the_map_of_scenes_read_again(tmp_path):
    from surround_aug.datasets import CachedSceneDataset

    paths = [write_scene(rich_scene(f"scene-{i}"), tmp_path / f"s{i}{SUFFIX}") for i in range(3)]
    dataset = CachedSceneDataset(paths, cache_size=1)
    maps = [dataset.scene(i).map for i in (0, 1, 2, 0)]  # each read from disk (a scene cache of 1)
    assert all(m is maps[0] for m in maps)
    assert dataset.subset([1, 2]).scene(0).map is not maps[0]  # a subset's table is its own
    with pytest.raises(ValueError, match="size must be >= 1"):
        CachedSceneDataset(paths, map_cache_size=0)


def _header(path):
    import json

    with np.load(path) as z:
        return json.loads(bytes(z["__header__"]).decode("utf-8"))


def test_version_2_files_align_every_array_record_where_it_lies_and_np_load_reads_them(tmp_path):
    """The header comes first and its layout gives each array's data offset, which is a multiple of 64 bytes and is
    where ``zipfile`` finds the member; ``np.load`` reads the same arrays; the same scene gives the same bytes."""
    from surround_aug.io.scene_cache import FORMAT_VERSION

    scene = rich_scene()
    path = write_scene(scene, tmp_path / f"s{SUFFIX}")
    header = _header(path)
    assert header["version"] == FORMAT_VERSION == 2 and header["file_size"] == path.stat().st_size
    arrays, _ = scene_to_arrays(scene)
    data = path.read_bytes()
    with zipfile.ZipFile(path) as z, np.load(path) as loaded:
        assert z.infolist()[0].filename == "__header__.npy"
        for name, array in arrays.items():
            offset, npy_header, dtype, shape, fortran = header["layout"][name]
            info = z.getinfo(f"{name}.npy")
            local_extra = int.from_bytes(data[info.header_offset + 28 : info.header_offset + 30], "little")
            assert offset == info.header_offset + 30 + len(info.filename) + local_extra + npy_header
            assert offset % 64 == 0 and data[offset - npy_header : offset - npy_header + 6] == b"\x93NUMPY"
            assert (dtype, tuple(shape)) == (array.dtype.str, array.shape) and not fortran
            np.testing.assert_array_equal(loaded[name], array)
    assert write_scene(scene, tmp_path / f"again{SUFFIX}").read_bytes() == data


def test_a_trusted_read_of_a_version_2_file_takes_views_at_the_recorded_offsets(tmp_path, monkeypatch):
    import surround_aug.io.scene_cache as scene_cache

    scene = rich_scene()
    path = write_scene(scene, tmp_path / f"s{SUFFIX}")
    monkeypatch.setattr(scene_cache, "_stored_members", lambda data: pytest.fail("the directory was parsed"))
    trusted = read_scene(path, validate=False)
    monkeypatch.undo()
    assert_same_scene(trusted, scene)
    for array in (trusted.tracks.position, trusted.map.centerlines.points, trusted.tracks.valid):
        assert array.flags.aligned and array.flags.writeable and not array.flags.owndata  # a view of the file's bytes


def test_version_1_files_still_read(tmp_path):
    """A file as version 1 wrote it (``np.savez``, no layout) reads the same scene, trusted or validated."""
    import json

    scene = rich_scene()
    arrays, scalars = scene_to_arrays(scene)
    header = {"format": "surround-aug scene", "version": 1, "scalars": scalars, "arrays": sorted(arrays)}
    path = tmp_path / f"v1{SUFFIX}"
    with open(path, "wb") as fh:
        np.savez(fh, __header__=np.frombuffer(json.dumps(header).encode(), np.uint8), **arrays)
    assert_same_scene(read_scene(path), scene)
    assert_same_scene(read_scene(path, validate=False), scene)


def test_a_layout_that_does_not_match_its_archive_is_refused_by_a_validated_read(tmp_path):
    """A header whose layout moved one array (the file's size unchanged) would mislead a trusted read: the
    validated read, which every file gets before it is trusted, names the array. Another format version is refused
    with the versions that are read."""
    import json

    path = write_scene(rich_scene(), tmp_path / f"s{SUFFIX}")
    data = bytearray(path.read_bytes())
    layout = _header(path)["layout"]
    offset = layout["tracks.heading"][0]
    old, new = f'"tracks.heading": [{offset},', f'"tracks.heading": [{offset + 64},'
    assert len(old) == len(new)
    at = data.index(old.encode())
    data[at : at + len(old)] = new.encode()
    with zipfile.ZipFile(path) as z:  # the header member's CRC-32, in its local header and its directory entry
        info = z.getinfo("__header__.npy")
    body = info.header_offset + 30 + len(info.filename)
    crc = zlib.crc32(data[body : body + info.file_size]).to_bytes(4, "little")
    data[info.header_offset + 14 : info.header_offset + 18] = crc
    name = info.filename.encode()
    entry = next(
        i for i in range(len(data)) if data[i : i + 4] == b"PK\x01\x02" and data[i + 46 : i + 46 + len(name)] == name
    )
    data[entry + 16 : entry + 20] = crc
    path.write_bytes(bytes(data))
    with pytest.raises(DataFormatError, match=r"element 'tracks\.heading'.*layout puts the data at byte"):
        read_scene(path)
    path = write_scene(rich_scene(), path)
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    header = json.loads(bytes(arrays.pop("__header__")).decode())
    header["version"] = 3
    np.savez(path, __header__=np.frombuffer(json.dumps(header).encode(), np.uint8), **arrays)
    with pytest.raises(DataFormatError, match=r"version 3, expected one of \(1, 2\)"):
        read_scene(path)
