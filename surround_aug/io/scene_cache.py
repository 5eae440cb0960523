"""Scene cache: one ``.scene.npz`` file per :class:`~surround_aug.datatypes.Scene`.

A cache file is an uncompressed zip archive of ``.npy`` members, as numpy's ``savez`` writes
(``np.load`` opens it): every array of the scene under its dotted field path (``tracks.position``,
``map.centerlines.points``, ...) plus ``__header__``, a UTF-8 JSON document (as a ``uint8`` array) with the
scalar fields (scene id, source, dt, expert index, source file, tags), the
format version and the list of arrays. Strings (track and lane ids) are stored
as fixed-width unicode arrays, so reading never unpickles anything
(``allow_pickle=False``): a cache file from elsewhere is safe to open.

Version 2 (written since) puts ``__header__`` first, pads each member's local header (a zip extra field, as
Android's ``zipalign`` does) so that every array's data starts at a multiple of 64 bytes of the file, and records
in the header where each array's data lies (``layout``: ``[data offset, .npy header length, dtype, shape,
Fortran order]``) and the file's size. A read that trusts the file (``read_scene(..., validate=False)``, for a
file validated before and unchanged since) then takes every array as an aligned view of the file's bytes at its
recorded offset, without parsing the zip directory or the ``.npy`` headers; a validated read checks that the
layout is the archive's. Version 1 files (no layout) are read as before.

The layout follows the dataclasses themselves (fields are walked with
:func:`dataclasses.fields`), so a field added to the scene format is cached
without touching this module.
"""

from __future__ import annotations

import dataclasses
import functools
import hashlib
import io
import json
import math
import os
import re
import struct
import typing
import zipfile
import zlib
from collections.abc import Iterable
from functools import cache
from pathlib import Path

import numpy as np

from surround_aug.atomic import write_bytes_atomic
from surround_aug.datatypes import MapData, Scene
from surround_aug.errors import DataFormatError, SceneValidationError
from surround_aug.lru import LRUCache

#: File suffix of a cached scene.
SUFFIX = ".scene.npz"
#: A scene folder's generator manifest (``surround_aug.io.procedural.manifest``): a companion, not a scene.
MANIFEST = "generator.json"
#: The version :func:`write_scene` writes; bumped when the layout changes.
FORMAT_VERSION = 2
#: The versions :func:`read_scene` reads (1: no ``layout`` in the header).
READABLE_VERSIONS = (1, 2)
#: Every array's data starts at a multiple of this many bytes of a version-2 file.
_ALIGN = 64
#: Zip extra-field id of the padding record (Android ``zipalign``'s; zip readers skip ids they do not know).
_PADDING_ID = 0xD935
_HEADER = "__header__"
_HEADER_NAME = b"__header__.npy"


@cache
def _nested_types(cls: type) -> dict[str, type]:
    """Dataclass-typed fields of a dataclass ``cls``: field name -> dataclass type."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls) if dataclasses.is_dataclass(hints[f.name])}


@cache
def _field_names(cls: type) -> tuple[str, ...]:
    """The field names of a dataclass ``cls``, in order (read once per class, not once per scene read)."""
    return tuple(f.name for f in dataclasses.fields(cls))


def _flatten(obj, prefix: str, arrays: dict[str, np.ndarray], scalars: dict[str, object]) -> None:
    nested = _nested_types(type(obj))
    for name in _field_names(type(obj)):
        value = getattr(obj, name)
        key = f"{prefix}{name}"
        if name in nested:
            _flatten(value, key + ".", arrays, scalars)
        elif isinstance(value, np.ndarray):
            arrays[key] = value.astype(str) if value.dtype == object else value
        elif isinstance(value, tuple):
            scalars[key] = list(value)
        elif isinstance(value, np.generic):
            scalars[key] = value.item()
        else:
            scalars[key] = value


def scene_to_arrays(scene: Scene) -> tuple[dict[str, np.ndarray], dict[str, object]]:
    """Split a scene into ``{dotted field path: array}`` and ``{field: JSON scalar}``."""
    arrays: dict[str, np.ndarray] = {}
    scalars: dict[str, object] = {}
    _flatten(scene, "", arrays, scalars)
    return arrays, scalars


def _build(
    cls: type,
    prefix: str,
    arrays,
    scalars: dict[str, object],
    file: str,
    validate: bool = True,
    given: dict[str, object] | None = None,
):
    """The ``cls`` of ``arrays`` and ``scalars`` under ``prefix``; ``given``: field values taken as they are (a
    shared map) instead of built."""
    nested = _nested_types(cls)
    kwargs = {}
    for name in _field_names(cls):
        key = f"{prefix}{name}"
        if given is not None and name in given:
            kwargs[name] = given[name]
        elif name in nested:
            kwargs[name] = _build(nested[name], key + ".", arrays, scalars, file)
        elif key in scalars:
            value = scalars[key]
            kwargs[name] = tuple(value) if isinstance(value, list) else value
        else:
            if key not in arrays:
                raise DataFormatError(file, key, "array missing from the scene cache (truncated or foreign file?)")
            kwargs[name] = arrays[key]
    return cls(**kwargs) if validate or cls is not Scene else Scene.unvalidated(**kwargs)


def scene_from_arrays(arrays, scalars: dict[str, object], file: str = "<memory>", validate: bool = True) -> Scene:
    """Inverse of :func:`scene_to_arrays`; ``arrays`` is any mapping (dict or ``NpzFile``). ``validate=False``:
    :meth:`Scene.unvalidated` (arrays validated as this scene before)."""
    return _build(Scene, "", arrays, scalars, file, validate)


def cache_name(scene_id: str) -> str:
    """File name of a scene's cache file: the id with characters outside ``[A-Za-z0-9._-]`` replaced by ``_``."""
    return re.sub(r"[^A-Za-z0-9._-]", "_", scene_id) + SUFFIX


def write_scene(scene: Scene, path: str | Path) -> Path:
    """Write ``scene`` to ``path`` (which must end with ``.scene.npz``; an existing folder gets
    ``<folder>/<scene_id>.scene.npz``). The write is atomic (temporary file, then rename).
    Returns the path written."""
    path = Path(path)
    if path.is_dir():
        path = path / cache_name(scene.scene_id)
    if not path.name.endswith(SUFFIX):
        raise ValueError(f"scene cache path '{path}' must end with '{SUFFIX}'")
    arrays, scalars = scene_to_arrays(scene)
    if _HEADER in arrays:  # pragma: no cover - a field named like the header would shadow it
        raise ValueError(f"a scene field is named '{_HEADER}'")
    header = {"format": "surround-aug scene", "version": FORMAT_VERSION, "scalars": scalars, "arrays": sorted(arrays)}
    header["map_digest"] = map_digest(arrays, [name for name in arrays if name.startswith(_MAP_PREFIX)])
    return write_bytes_atomic(path, archive_bytes(arrays, header))


def _npy_bytes(array: np.ndarray) -> bytes:
    buffer = io.BytesIO()
    np.lib.format.write_array(buffer, np.asanyarray(array), allow_pickle=False)
    return buffer.getvalue()


def _padding(length: int) -> bytes:
    """A zip extra field of ``length`` bytes (0, or at least 4: id, size, zeros)."""
    if length == 0:
        return b""
    return struct.pack("<HH", _PADDING_ID, length - 4) + bytes(length - 4)


def archive_bytes(arrays: dict[str, np.ndarray], header: dict) -> bytes:
    """A version-2 cache archive of ``arrays`` (name -> array) with ``header`` (JSON-able; ``layout`` and
    ``file_size`` are added): ``__header__`` first, then each array as a stored ``.npy`` member whose data starts at
    a multiple of :data:`_ALIGN` bytes of the file. The bytes depend only on the arrays and the header (every
    member dated 1980-01-01), so the same scene always gives the same file."""
    members = [(f"{name}.npy", _npy_bytes(array), array.nbytes) for name, array in arrays.items()]
    header_name = f"{_HEADER}.npy"

    def place(header_size: int) -> tuple[dict[str, list], list[bytes], int]:
        """Where each array's data lies once the header member has ``header_size`` bytes, the extra fields that
        put it there and the file's size."""
        offset = _LOCAL_HEADER.size + len(header_name) + header_size  # after the header member
        directory = _CENTRAL_ENTRY.size + len(header_name)
        layout, extras = {}, []
        for name, npy, nbytes in members:
            npy_header = len(npy) - nbytes
            base = offset + _LOCAL_HEADER.size + len(name) + npy_header
            pad = 0 if base % _ALIGN == 0 else 4 + (-(base + 4)) % _ALIGN
            extras.append(_padding(pad))
            layout[name[:-4]] = [base + pad, npy_header]
            offset = base + pad + nbytes
            directory += _CENTRAL_ENTRY.size + len(name) + pad
        return layout, extras, offset + directory + _END_RECORD.size

    def header_member(layout: dict[str, list], size: int) -> bytes:
        entries = {
            name: [*layout[name], array.dtype.str, list(array.shape), bool(np.isfortran(array))]  # as write_array
            for name, array in arrays.items()
        }
        text = json.dumps({**header, "layout": entries, "file_size": size}).encode("utf-8")
        return _npy_bytes(np.frombuffer(text, np.uint8))

    header_size = 0
    for _ in range(8):  # the header's length moves the offsets it records, which move its length: a fixed point
        layout, extras, size = place(header_size)
        head = header_member(layout, size)
        if len(head) == header_size:
            break
        header_size = len(head)
    else:  # pragma: no cover - the offsets' digits grow by one at most per round
        raise RuntimeError("the scene cache header's length did not settle")
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_STORED) as archive:
        for (name, npy, _), extra in zip([(header_name, head, 0), *members], [b"", *extras], strict=True):
            info = zipfile.ZipInfo(name, date_time=(1980, 1, 1, 0, 0, 0))
            info.compress_type = zipfile.ZIP_STORED
            info.extra = extra
            archive.writestr(info, npy)
    data = buffer.getvalue()
    _check_layout(memoryview(data), layout, size, "<new archive>")  # zipfile wrote what was planned
    return data


def _check_layout(data: memoryview, layout: dict[str, list], size: int, file: str) -> None:
    """Raise :class:`DataFormatError` unless the archive in ``data`` is ``size`` bytes and each array member's data
    starts where ``layout`` says (the checks a trusted layout read relies on)."""
    members = _stored_members(data)
    if len(data) != size or members is None:
        msg = f"the layout does not match the archive ({len(data)} bytes, {size} recorded)"
        raise DataFormatError(file, _HEADER, msg)
    for name, entry in layout.items():
        member = members.get(name)
        if member is None:
            raise DataFormatError(file, name, "in the header's layout but not in the archive")
        name_length, extra_length = _LOCAL_LENGTHS.unpack_from(data, member.header_offset + 26)
        start = member.header_offset + _LOCAL_HEADER.size + name_length + extra_length
        if start + entry[1] != entry[0]:
            msg = f"the header's layout puts the data at byte {entry[0]}, the archive at {start + entry[1]}"
            raise DataFormatError(file, name, msg)


def write_scenes(scenes: Iterable[Scene], folder: str | Path) -> list[Path]:
    """Write each scene to ``folder/<scene_id>.scene.npz`` (folder created). Returns the paths, in order.

    Raises ``ValueError`` if two scenes map to the same file name, rather than overwrite one.
    """
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    written: dict[str, str] = {}
    paths = []
    for scene in scenes:
        name = cache_name(scene.scene_id)
        if name in written:
            raise ValueError(
                f"scenes '{written[name]}' and '{scene.scene_id}' would both be cached as '{folder / name}'"
            )
        written[name] = scene.scene_id
        paths.append(write_scene(scene, folder / name))
    return paths


def read_scene(path: str | Path, validate: bool = True, maps: SharedMaps | None = None) -> Scene:
    """Read a scene written by :func:`write_scene`.

    Raises :class:`DataFormatError` naming the file and the missing or unreadable
    array (or ``__header__``) for a truncated, corrupt or foreign file. The scene
    is validated on construction like any other. ``validate=False`` skips that and the
    CRC-32 of every member (not the archive's structure or the header), for a file read
    and validated before and unchanged since (:class:`~surround_aug.datasets.CachedSceneDataset`).
    A trusted read of a version-2 file takes every array where the header's layout puts it (no zip directory or
    ``.npy`` header parsed). ``maps``: a scene whose map arrays are those of a map in the table (their
    :func:`map_digest`) gets that map object (:class:`SharedMaps`); its map is added to the table otherwise.
    """
    path = Path(path)
    file = str(path)
    with open(path, "rb") as fh:  # FileNotFoundError as it is
        data = bytearray(os.fstat(fh.fileno()).st_size)  # writable: aligned arrays are views of it
        del data[fh.readinto(data) :]  # one copy from the file (not a bytes object copied again)
        data += fh.read()  # whatever a file that grew since the stat has beyond it
        if data[:6] == _NPY_MAGIC:  # a single .npy renamed .scene.npz
            raise DataFormatError(file, "npz", "a single .npy array, not a scene cache archive")
        if not validate:
            scene = _read_by_layout(data, file, maps)
            if scene is not None:
                return scene
        members = _stored_members(memoryview(data))
        if members is not None:  # a plain archive as np.savez writes it: no zipfile objects at all
            loaded = _LoadedArrays(members, None, data, file, validate)
            return _scene_from_archive(loaded, file, validate, maps, len(data))
        try:
            archive = zipfile.ZipFile(fh)  # the directory from the file, not a second copy of its bytes
        except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
            msg = f"not a readable numpy archive ({type(exc).__name__}: {exc})"
            raise DataFormatError(file, "npz", msg) from exc
        with archive:
            members = {
                info.filename[:-4]: _Member(
                    info.CRC, info.file_size, info.header_offset, info.compress_type, info.flag_bits, info
                )
                for info in archive.infolist()
                if info.filename.endswith(".npy")
            }
            loaded = _LoadedArrays(members, archive, data, file, validate)
            return _scene_from_archive(loaded, file, validate, maps, len(data))


def _read_by_layout(data: bytearray, file: str, maps: SharedMaps | None) -> Scene | None:
    """The scene of a version-2 file by its header's layout (every array a view at its recorded offset), or None
    where the file does not have one that fits: a version-1 file, another archive of the same header (a re-zip, an
    ``np.savez`` of its arrays), another size than recorded. A trusted read: nothing is validated beyond that."""
    view = memoryview(data)
    if len(view) < _LOCAL_HEADER.size or view[:4] != _LOCAL_MAGIC:
        return None
    name_length, extra_length = _LOCAL_LENGTHS.unpack_from(view, 26)
    if view[_LOCAL_HEADER.size : _LOCAL_HEADER.size + name_length] != _HEADER_NAME:
        return None
    try:
        header = json.loads(bytes(_read_npy(view, _LOCAL_HEADER.size + name_length + extra_length)).decode("utf-8"))
    except (ValueError, EOFError):
        return None
    if not isinstance(header, dict) or header.get("version") != 2 or header.get("file_size") != len(view):
        return None
    layout = header.get("layout")
    if not isinstance(layout, dict):
        return None
    return _scene_of(_LayoutArrays(view, layout, file), header, file, False, maps)


def _scene_from_archive(
    arrays: _LoadedArrays, file: str, validate: bool = True, maps: SharedMaps | None = None, size: int = 0
) -> Scene:
    """The scene of an open cache archive of ``size`` bytes (header checked, a version-2 layout that fits the size
    checked against the archive where ``validate``, the scene validated; ``maps``: the map shared by content)."""
    if _HEADER not in arrays:
        raise DataFormatError(file, _HEADER, "missing: not a surround-aug scene cache (or truncated)")
    header_bytes = arrays[_HEADER]
    try:
        header = json.loads(bytes(header_bytes).decode("utf-8"))
    except ValueError as exc:
        raise DataFormatError(file, _HEADER, f"unreadable ({type(exc).__name__}: {exc})") from exc
    if not isinstance(header, dict) or header.get("version") not in READABLE_VERSIONS:
        version = header.get("version") if isinstance(header, dict) else None
        msg = f"cache format version {version}, expected one of {READABLE_VERSIONS}"
        raise DataFormatError(file, _HEADER, msg)
    if validate and header.get("version") == 2 and header.get("file_size") == size:
        # a trusted read would take the arrays where the layout says: it must be the archive's
        layout = header.get("layout")
        if not isinstance(layout, dict):
            raise DataFormatError(file, _HEADER, "a version-2 header without its layout")
        _check_layout(arrays.view, layout, size, file)
    return _scene_of(arrays, header, file, validate, maps)


def _scene_of(arrays, header: dict, file: str, validate: bool, maps: SharedMaps | None) -> Scene:
    """The scene of ``arrays`` (a mapping of the archive's arrays) and the scalars of ``header``; ``maps``: its map
    the table's where the map digest is one the table holds (the header's ``map_digest`` in a trusted read, else
    :func:`map_digest` of the arrays, which a validated read also checks against the header's)."""
    scalars = dict(header.get("scalars", {}))
    try:
        recorded = header.get("map_digest")
        key = recorded if isinstance(recorded, str) and not validate else None
        if key is None and (maps is not None or (validate and recorded is not None)):
            names = [name for name in arrays.keys() if name.startswith(_MAP_PREFIX)]  # the archive's, not the header's
            if not names:
                raise DataFormatError(file, _MAP_PREFIX, "no map array in the scene cache")
            key = map_digest(arrays, names)
            if recorded is not None and recorded != key:
                raise DataFormatError(file, _HEADER, f"map_digest {recorded} is not that of the map's arrays ({key})")
        shared = maps.get(key) if maps is not None else None
        if shared is not None:
            return _build(Scene, "", arrays, scalars, file, validate, given={"map": shared})
        scene = scene_from_arrays(arrays, scalars, file, validate)
        if maps is not None:
            maps.put(key, scene.map)
        return scene
    except SceneValidationError as exc:  # name the cache file (the scene records the file it came from)
        if exc.file == file:
            raise
        origin = f" (the scene was cached from '{exc.file}')" if exc.file else ""
        raise SceneValidationError(exc.scene_id, exc.field, exc.message + origin, file) from exc
    except TypeError as exc:
        raise DataFormatError(file, _HEADER, f"fields do not match the scene format: {exc}") from exc


_MAP_PREFIX = "map."


def map_digest(arrays, names: Iterable[str]) -> str:
    """BLAKE2b digest (32 hex digits) of the arrays ``names`` of ``arrays`` (a mapping): each name, dtype, shape
    and C-order bytes, in name order. Of a scene's ``map.*`` arrays it keys :class:`SharedMaps`, and a version-2
    header records it (``map_digest``) so that a trusted read needs not hash the map."""
    h = hashlib.blake2b(digest_size=16)
    for name in sorted(names):
        array = arrays[name]
        h.update(f"{name}|{array.dtype.str}|{array.shape}|".encode())
        h.update(np.ascontiguousarray(array).data)
    return h.hexdigest()


class SharedMaps(LRUCache[str, MapData]):
    """Maps read from scene cache files, shared by content: a bounded table, least recently used out first.

    Scenes of one map (the layouts of procedural scenes, the scenarios of one nuPlan map crop) store the same map
    arrays in every file. Given to :func:`read_scene`, a scene whose map arrays are those of a map read before gets
    that :class:`~surround_aug.datatypes.MapData` object instead of a new one, and with it
    what the map computes on first use (lane index, roadblocks, centreline arc lengths, the drivable-area union):
    the read skips both. The key is :func:`map_digest` of the ``map.*`` arrays (BLAKE2b, 128 bit), as the
    drivable-area union is keyed by content (:mod:`surround_aug.datatypes.map`); a version-2 file records it in its
    header, so a trusted read of one whose map the table holds touches none of the map's arrays.
    A map object is immutable (a frozen dataclass, its arrays never written), as the procedural generator's scenes
    already share one per layout in memory.
    """

    def __init__(self, size: int = 16) -> None:
        super().__init__(size, "SharedMaps")


_NPY_MAGIC = b"\x93NUMPY"
#: The header numpy's ``savez`` writes for a plain array (``numpy.lib.format``): dtype string, order and shape.
_NPY_HEADER = re.compile(
    r"\{'descr': '([<>|=][a-zA-Z][0-9]*)', 'fortran_order': (True|False), 'shape': \(([0-9, ]*)\), \} *\n?"
)


@functools.lru_cache(maxsize=4096)
def _npy_layout(header: bytes) -> tuple[np.dtype, tuple[int, ...], str] | None:
    """``(dtype, shape, order)`` of a plain ``.npy`` header (:data:`_NPY_HEADER`), or None for any other header;
    cached, since the arrays of scenes of one kind repeat their headers."""
    m = _NPY_HEADER.fullmatch(header.decode("latin1"))
    if m is None:
        return None
    shape = tuple(int(x) for x in m.group(3).replace(" ", "").split(",") if x)
    return np.dtype(m.group(1)), shape, "F" if m.group(2) == "True" else "C"


def _read_npy(member: bytes | bytearray | memoryview, start: int = 0, size: int | None = None) -> np.ndarray:
    """An array from the bytes of one ``.npy`` member (``member[start : start + size]``; to the end of ``member``
    where ``size`` is None), without numpy's per-array header ``literal_eval``: a plain dtype and shape parsed by
    :data:`_NPY_HEADER`; the data is a view of ``member`` where that is writable (a ``bytearray`` or a view of one)
    and aligned for its dtype, else an aligned, writable copy. Any other header (structured dtypes) goes through
    ``numpy.lib.format`` as ``np.load`` reads it; object arrays are refused as ``allow_pickle=False`` refuses
    them."""
    member = memoryview(member)
    end = len(member) if size is None else min(start + size, len(member))
    if member[start : start + 6] != _NPY_MAGIC or end - start < 10:
        raise ValueError("not a .npy member (bad magic)")
    if member[start + 6] == 1:  # version 1: a 2-byte header length, else 4 bytes
        length, header_start = _NPY_LENGTH_V1.unpack_from(member, start + 8)[0], start + 10
    else:
        length, header_start = _NPY_LENGTH_V2.unpack_from(member, start + 8)[0], start + 12
    layout = _npy_layout(bytes(member[header_start : header_start + length]))
    if layout is None:
        return np.lib.format.read_array(io.BytesIO(member[start:end]), allow_pickle=False)
    dtype, shape, order = layout
    if dtype.hasobject:
        raise ValueError("object arrays cannot be read without pickle")
    offset = header_start + length
    return _array_at(member, offset, end, dtype, shape, order)


def _array_at(buffer: memoryview, offset: int, end: int, dtype: np.dtype, shape: tuple, order: str) -> np.ndarray:
    """The array of ``dtype`` and ``shape`` whose data starts at byte ``offset`` of ``buffer`` (and must end by
    ``end``): a view where ``buffer`` is writable and the data aligned, else an aligned, writable copy."""
    count = math.prod(shape)
    if offset < 0 or end - offset < count * dtype.itemsize:
        raise EOFError(f"array data truncated: {max(end - offset, 0)} of {count * dtype.itemsize} bytes")
    flat = np.frombuffer(buffer, dtype=dtype, count=count, offset=offset)
    if buffer.readonly or not flat.flags.aligned:  # a member at an odd offset of the file: an aligned copy
        flat = flat.copy()
    return flat.reshape(shape, order=order)


_NPY_LENGTH_V1 = struct.Struct("<H")
_NPY_LENGTH_V2 = struct.Struct("<I")


@functools.lru_cache(maxsize=1024)
def _dtype(text: str) -> np.dtype:
    return np.dtype(text)


class _LayoutArrays:
    """Mapping over the arrays of a version-2 file by its header's layout (:func:`_read_by_layout`)."""

    def __init__(self, view: memoryview, layout: dict[str, list], file: str) -> None:
        self._view, self._layout, self._file = view, layout, file

    def __contains__(self, key: str) -> bool:
        return key in self._layout

    def keys(self):
        return self._layout.keys()

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            offset, _, dtype, shape, fortran = self._layout[key]
            dtype = _dtype(dtype)
            if dtype.hasobject:
                raise ValueError("object arrays cannot be read without pickle")
            return _array_at(self._view, offset, len(self._view), dtype, tuple(shape), "F" if fortran else "C")
        except (ValueError, TypeError, EOFError, KeyError) as exc:
            raise DataFormatError(self._file, key, f"cannot read the array ({type(exc).__name__}: {exc})") from exc


#: A zip local file header (``struct``): signature, version, flags, method, time, date, CRC-32, sizes, name length,
#: extra length (the member's data follows the name and the extra field).
_LOCAL_HEADER = struct.Struct("<4sHHHHHIIIHH")
_LOCAL_MAGIC = b"PK\x03\x04"
#: The name and extra-field lengths of a local header (its last two fields, at byte 26).
_LOCAL_LENGTHS = struct.Struct("<HH")
#: The zip end-of-central-directory record (no archive comment, as ``np.savez`` writes it) and a central directory
#: entry (``zipfile.structEndArchive`` / ``structCentralDir``).
_END_RECORD = struct.Struct("<4s4H2LH")
_END_MAGIC = b"PK\x05\x06"
_CENTRAL_ENTRY = struct.Struct("<4s4B4HL2L5H2L")
_CENTRAL_MAGIC = b"PK\x01\x02"
_ZIP64_MARK = 0xFFFFFFFF


class _Member(typing.NamedTuple):
    """One archive member as the central directory lists it (``info``: its ``ZipInfo`` where zipfile parsed it)."""

    crc: int
    size: int
    header_offset: int
    method: int
    flags: int
    info: zipfile.ZipInfo | None = None


def _stored_members(data: memoryview) -> dict[str, _Member] | None:
    """The ``.npy`` members of a zip archive in ``data`` by name (without ``.npy``), parsed with ``struct`` from
    the central directory, or None where the archive is not the plain kind ``np.savez`` writes (an archive
    comment, zip64 sizes or offsets, a multi-disk archive, a compressed or encrypted member, a directory that does
    not parse): ``zipfile`` reads those, and reports what is wrong with a damaged one."""
    if len(data) < _END_RECORD.size:
        return None
    magic, disk, cd_disk, _, entries, cd_size, cd_offset, comment = _END_RECORD.unpack_from(
        data, len(data) - _END_RECORD.size
    )
    if magic != _END_MAGIC or comment or disk or cd_disk or _ZIP64_MARK in (cd_size, cd_offset) or entries == 0xFFFF:
        return None
    if cd_offset + cd_size > len(data) - _END_RECORD.size:
        return None
    members: dict[str, _Member] = {}
    at = cd_offset
    for _ in range(entries):
        if at + _CENTRAL_ENTRY.size > cd_offset + cd_size:
            return None
        entry = _CENTRAL_ENTRY.unpack_from(data, at)
        if entry[0] != _CENTRAL_MAGIC:
            return None
        flags, method, crc, compressed, size = entry[5], entry[6], entry[9], entry[10], entry[11]
        name_length, extra_length, comment_length, header_offset = entry[12], entry[13], entry[14], entry[18]
        if _ZIP64_MARK in (compressed, size, header_offset):
            return None
        name = bytes(data[at + _CENTRAL_ENTRY.size : at + _CENTRAL_ENTRY.size + name_length])
        at += _CENTRAL_ENTRY.size + name_length + extra_length + comment_length
        text = name.decode("utf-8" if flags & 0x800 else "cp437")
        if text.endswith(".npy"):
            if method != zipfile.ZIP_STORED or flags & 0x1:  # compressed or encrypted: zipfile inflates it
                return None
            members[text[:-4]] = _Member(crc, size, header_offset, method, flags)
    return members


class _LoadedArrays:
    """Mapping over the members of an open cache archive that turns read failures into :class:`DataFormatError`.

    A stored (uncompressed) member, as ``np.savez`` writes them, is sliced out of ``data`` (the archive's bytes)
    at the offset its local header gives and checked against the central directory's CRC-32 (unless
    ``check_crc`` is False), without the per-member file objects of :meth:`zipfile.ZipFile.read` (the same bytes,
    the same checks); any other member is read through ``archive`` (``zipfile``; given where zipfile parsed the
    directory)."""

    def __init__(
        self,
        members: dict[str, _Member],
        archive: zipfile.ZipFile | None,
        data: bytearray,
        file: str,
        check_crc: bool = True,
    ) -> None:
        self._members, self._archive, self._data, self._file = members, archive, memoryview(data), file
        self._check_crc = check_crc

    def __contains__(self, key: str) -> bool:
        return key in self._members

    def keys(self):
        return self._members.keys()

    @property
    def view(self) -> memoryview:
        """The archive's bytes."""
        return self._data

    def _member(self, key: str, member: _Member) -> tuple[memoryview | bytes, int]:
        """``(buffer, start)``: the member's bytes are ``buffer[start : start + member.size]`` (CRC-checked where
        ``check_crc``)."""
        if member.method != zipfile.ZIP_STORED or member.flags & 0x1:  # compressed or encrypted: listed by zipfile
            return self._archive.read(member.info), 0
        offset = member.header_offset
        if offset + _LOCAL_HEADER.size > len(self._data):
            raise EOFError("local header truncated")
        if self._data[offset : offset + 4] != _LOCAL_MAGIC:
            raise zipfile.BadZipFile(f"bad local header magic at offset {offset}")
        name_length, extra_length = _LOCAL_LENGTHS.unpack_from(self._data, offset + 26)
        start = offset + _LOCAL_HEADER.size + name_length + extra_length
        if start + member.size > len(self._data):
            raise EOFError(f"member data truncated: {max(len(self._data) - start, 0)} of {member.size} bytes")
        if self._check_crc and zlib.crc32(self._data[start : start + member.size]) != member.crc:
            raise zipfile.BadZipFile(f"bad CRC-32 for file '{key}.npy'")
        return self._data, start

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            member = self._members[key]
            buffer, start = self._member(key, member)
            return _read_npy(buffer, start, member.size)
        except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
            raise DataFormatError(self._file, key, f"cannot read the array ({type(exc).__name__}: {exc})") from exc
