"""Scene cache: one ``.scene.npz`` file per :class:`~surround_aug.datatypes.Scene`.

A cache file is an uncompressed numpy ``savez`` archive: every array of the
scene under its dotted field path (``tracks.position``, ``map.centerlines.points``,
...) plus ``__header__``, a UTF-8 JSON document (as a ``uint8`` array) with the
scalar fields (scene id, source, dt, expert index, source file, tags), the
format version and the list of arrays. Strings (track and lane ids) are stored
as fixed-width unicode arrays, so reading never unpickles anything
(``allow_pickle=False``): a cache file from elsewhere is safe to open.

The layout follows the dataclasses themselves (fields are walked with
:func:`dataclasses.fields`), so a field added to the scene format is cached
without touching this module.
"""

from __future__ import annotations

import dataclasses
import io
import json
import math
import re
import struct
import typing
import zipfile
import zlib
from collections.abc import Iterable
from functools import cache
from pathlib import Path

import numpy as np

from surround_aug.atomic import write_npz_atomic
from surround_aug.datatypes import Scene
from surround_aug.errors import DataFormatError, SceneValidationError

#: File suffix of a cached scene.
SUFFIX = ".scene.npz"
#: A scene folder's generator manifest (``surround_aug.io.procedural.manifest``): a companion, not a scene.
MANIFEST = "generator.json"
#: Bumped when the layout changes incompatibly.
FORMAT_VERSION = 1
_HEADER = "__header__"


@cache
def _nested_types(cls: type) -> dict[str, type]:
    """Dataclass-typed fields of a dataclass ``cls``: field name -> dataclass type."""
    hints = typing.get_type_hints(cls)
    return {f.name: hints[f.name] for f in dataclasses.fields(cls) if dataclasses.is_dataclass(hints[f.name])}


def _flatten(obj, prefix: str, arrays: dict[str, np.ndarray], scalars: dict[str, object]) -> None:
    nested = _nested_types(type(obj))
    for f in dataclasses.fields(obj):
        value = getattr(obj, f.name)
        key = f"{prefix}{f.name}"
        if f.name in nested:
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


def _build(cls: type, prefix: str, arrays, scalars: dict[str, object], file: str):
    nested = _nested_types(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        key = f"{prefix}{f.name}"
        if f.name in nested:
            kwargs[f.name] = _build(nested[f.name], key + ".", arrays, scalars, file)
        elif key in scalars:
            value = scalars[key]
            kwargs[f.name] = tuple(value) if isinstance(value, list) else value
        else:
            if key not in arrays:
                raise DataFormatError(file, key, "array missing from the scene cache (truncated or foreign file?)")
            kwargs[f.name] = arrays[key]
    return cls(**kwargs)


def scene_from_arrays(arrays, scalars: dict[str, object], file: str = "<memory>") -> Scene:
    """Inverse of :func:`scene_to_arrays`; ``arrays`` is any mapping (dict or ``NpzFile``)."""
    return _build(Scene, "", arrays, scalars, file)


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
    header = {"format": "surround-aug scene", "version": FORMAT_VERSION, "scalars": scalars, "arrays": sorted(arrays)}
    if _HEADER in arrays:  # pragma: no cover - a field named like the header would shadow it
        raise ValueError(f"a scene field is named '{_HEADER}'")
    payload = {_HEADER: np.frombuffer(json.dumps(header).encode("utf-8"), np.uint8), **arrays}
    return write_npz_atomic(path, payload)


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


def read_scene(path: str | Path) -> Scene:
    """Read a scene written by :func:`write_scene`.

    Raises :class:`DataFormatError` naming the file and the missing or unreadable
    array (or ``__header__``) for a truncated, corrupt or foreign file. The scene
    is validated on construction like any other.
    """
    path = Path(path)
    file = str(path)
    with open(path, "rb") as fh:  # FileNotFoundError as it is
        data = bytearray(fh.read())  # writable: aligned arrays are views of it
        if data[:6] == _NPY_MAGIC:  # a single .npy renamed .scene.npz
            raise DataFormatError(file, "npz", "a single .npy array, not a scene cache archive")
        try:
            archive = zipfile.ZipFile(fh)  # the directory from the file, not a second copy of its bytes
        except (zipfile.BadZipFile, ValueError, OSError, EOFError) as exc:
            msg = f"not a readable numpy archive ({type(exc).__name__}: {exc})"
            raise DataFormatError(file, "npz", msg) from exc
        with archive:
            return _scene_from_archive(_LoadedArrays(archive, data, file), file)


def _scene_from_archive(arrays: _LoadedArrays, file: str) -> Scene:
    """The scene of an open cache archive's arrays (header checked, the scene validated)."""
    if _HEADER not in arrays:
        raise DataFormatError(file, _HEADER, "missing: not a surround-aug scene cache (or truncated)")
    header_bytes = arrays[_HEADER]
    try:
        header = json.loads(bytes(header_bytes).decode("utf-8"))
    except ValueError as exc:
        raise DataFormatError(file, _HEADER, f"unreadable ({type(exc).__name__}: {exc})") from exc
    if header.get("version") != FORMAT_VERSION:
        msg = f"cache format version {header.get('version')}, expected {FORMAT_VERSION}"
        raise DataFormatError(file, _HEADER, msg)
    scalars = dict(header.get("scalars", {}))
    try:
        return scene_from_arrays(arrays, scalars, file)
    except SceneValidationError as exc:  # name the cache file (the scene records the file it came from)
        if exc.file == file:
            raise
        origin = f" (the scene was cached from '{exc.file}')" if exc.file else ""
        raise SceneValidationError(exc.scene_id, exc.field, exc.message + origin, file) from exc
    except TypeError as exc:
        raise DataFormatError(file, _HEADER, f"fields do not match the scene format: {exc}") from exc


_NPY_MAGIC = b"\x93NUMPY"
#: The header numpy's ``savez`` writes for a plain array (``numpy.lib.format``): dtype string, order and shape.
_NPY_HEADER = re.compile(
    r"\{'descr': '([<>|=][a-zA-Z][0-9]*)', 'fortran_order': (True|False), 'shape': \(([0-9, ]*)\), \} *\n?"
)


def _read_npy(member: bytes | bytearray | memoryview) -> np.ndarray:
    """An array from the bytes of one ``.npy`` member, without numpy's per-array header ``literal_eval``: a plain
    dtype and shape parsed by :data:`_NPY_HEADER`; the data is a view of ``member`` where that is writable (a
    ``bytearray`` or a view of one) and aligned for its dtype, else an aligned, writable copy. Any other header
    (structured dtypes) goes through ``numpy.lib.format`` as ``np.load`` reads it; object arrays are refused as
    ``allow_pickle=False`` refuses them."""
    member = memoryview(member)
    if member[:6] != _NPY_MAGIC:
        raise ValueError("not a .npy member (bad magic)")
    major = member[6]
    size_bytes = 2 if major == 1 else 4
    start = 8 + size_bytes
    length = int.from_bytes(member[8:start], "little")
    header = bytes(member[start : start + length]).decode("latin1")
    m = _NPY_HEADER.fullmatch(header)
    if m is None:
        return np.lib.format.read_array(io.BytesIO(member), allow_pickle=False)
    dtype = np.dtype(m.group(1))
    if dtype.hasobject:
        raise ValueError("object arrays cannot be read without pickle")
    shape = tuple(int(x) for x in m.group(3).replace(" ", "").split(",") if x)
    count = math.prod(shape)
    offset = start + length
    if len(member) - offset < count * dtype.itemsize:
        raise EOFError(f"array data truncated: {len(member) - offset} of {count * dtype.itemsize} bytes")
    flat = np.frombuffer(member[offset : offset + count * dtype.itemsize], dtype=dtype, count=count)
    if member.readonly or not flat.flags.aligned:  # a member at an odd offset of the file: an aligned copy
        flat = flat.copy()
    return flat.reshape(shape, order="F" if m.group(2) == "True" else "C")


#: A zip local file header (``struct``): signature, version, flags, method, time, date, CRC-32, sizes, name length,
#: extra length (the member's data follows the name and the extra field).
_LOCAL_HEADER = struct.Struct("<4sHHHHHIIIHH")
_LOCAL_MAGIC = b"PK\x03\x04"


class _LoadedArrays:
    """Mapping over the members of an open cache archive that turns read failures into :class:`DataFormatError`.

    A stored (uncompressed) member, as ``np.savez`` writes them, is sliced out of ``data`` (the archive's bytes)
    at the offset its local header gives and checked against the central directory's CRC-32, without the
    per-member file objects of :meth:`zipfile.ZipFile.read` (the same bytes, the same checks); any other member is
    read through ``zipfile``."""

    def __init__(self, archive: zipfile.ZipFile, data: bytearray, file: str) -> None:
        self._archive, self._data, self._file = archive, memoryview(data), file
        self._members = {info.filename[:-4]: info for info in archive.infolist() if info.filename.endswith(".npy")}

    def __contains__(self, key: str) -> bool:
        return key in self._members

    def _member(self, info: zipfile.ZipInfo) -> memoryview | bytes:
        if info.compress_type != zipfile.ZIP_STORED or info.flag_bits & 0x1:  # compressed or encrypted
            return self._archive.read(info)
        offset = info.header_offset
        local = self._data[offset : offset + _LOCAL_HEADER.size]
        if len(local) < _LOCAL_HEADER.size:
            raise EOFError("local header truncated")
        magic, *_, name_length, extra_length = _LOCAL_HEADER.unpack(local)
        if magic != _LOCAL_MAGIC:
            raise zipfile.BadZipFile(f"bad local header magic at offset {offset}")
        start = offset + _LOCAL_HEADER.size + name_length + extra_length
        body = self._data[start : start + info.file_size]
        if len(body) != info.file_size:
            raise EOFError(f"member data truncated: {len(body)} of {info.file_size} bytes")
        if zlib.crc32(body) != info.CRC:
            raise zipfile.BadZipFile(f"bad CRC-32 for file '{info.filename}'")
        return body

    def __getitem__(self, key: str) -> np.ndarray:
        try:
            return _read_npy(self._member(self._members[key]))
        except (zipfile.BadZipFile, ValueError, OSError, EOFError, KeyError) as exc:
            raise DataFormatError(self._file, key, f"cannot read the array ({type(exc).__name__}: {exc})") from exc
