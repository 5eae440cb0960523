"""What regenerates a folder of procedural scenes: ``generator.json`` beside the ``.scene.npz`` files.

A scene is a pure function of (seed, index, :class:`ProceduralConfig`), so the seed, the indices and the config
rebuild any folder bit for bit. ``surround-aug generate`` writes the manifest, ``surround-aug curate-hard`` copies it
into a split's ``meta.generator``, and ``surround-aug generate --for-split SPLIT`` rebuilds just that split's
scenes from it. Scene loaders treat the manifest as a companion file of the cache, not as an unknown file.
"""

from __future__ import annotations

import dataclasses
import json
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from surround_aug.io.procedural.generator import NoiseConfig, ProceduralConfig
from surround_aug.io.scene_cache import MANIFEST

#: ``procedural-<kind>-s<seed>-i<index>``, the id of every generated scene.
SCENE_ID = re.compile(r"^procedural-[a-z]+-s(?P<seed>\d+)-i(?P<index>\d+)$")


def config_to_dict(config: ProceduralConfig) -> dict[str, Any]:
    """Every field of ``config`` as JSON-ready values (tuples as lists, the noise as a dict)."""
    return json.loads(json.dumps(dataclasses.asdict(config)))


def config_from_dict(data: dict[str, Any], where: str = "<manifest>") -> ProceduralConfig:
    """The :class:`ProceduralConfig` of :func:`config_to_dict`'s output; an error names an unknown field."""
    known = {f.name: f for f in dataclasses.fields(ProceduralConfig)}
    unknown = sorted(set(data) - set(known))
    if unknown:
        raise ValueError(f"{where}: unknown ProceduralConfig field(s) {unknown}")
    values: dict[str, Any] = {}
    for name, value in data.items():
        if name == "noise":
            noise_fields = {f.name for f in dataclasses.fields(NoiseConfig)}
            if not isinstance(value, dict) or set(value) - noise_fields:
                raise ValueError(f"{where}: 'noise' must hold NoiseConfig fields {sorted(noise_fields)}, got {value}")
            values[name] = NoiseConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in value.items()})
        else:
            values[name] = tuple(value) if isinstance(value, list) else value
    try:
        return ProceduralConfig(**values)
    except (TypeError, ValueError) as err:
        raise ValueError(f"{where}: {err}") from err


def manifest(seed: int, indices: Sequence[int], config: ProceduralConfig) -> dict[str, Any]:
    """The manifest of scenes ``indices`` of ``seed`` under ``config``; a contiguous ``0 .. n - 1`` is stored as
    ``n``."""
    indices = [int(i) for i in indices]
    record: dict[str, Any] = {"generator": "surround_aug.io.procedural", "seed": int(seed)}
    if indices == list(range(len(indices))):
        record["n"] = len(indices)
    else:
        record["indices"] = indices
    record["config"] = config_to_dict(config)
    return record


def write_manifest(folder: str | Path, record: dict[str, Any]) -> Path:
    path = Path(folder) / MANIFEST
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(record, indent=1) + "\n")
    return path


def read_manifest(path: str | Path) -> dict[str, Any]:
    """A manifest file (or the one in a folder), checked: ``seed``, ``n`` or ``indices``, and a valid ``config``."""
    path = Path(path)
    if path.is_dir():
        path = path / MANIFEST
    try:
        record = json.loads(path.read_text())
    except (OSError, ValueError) as err:
        raise ValueError(f"{path}: not a readable generator manifest ({err})") from err
    check_manifest(record, str(path))
    return record


def check_manifest(record: Any, where: str) -> None:
    if not isinstance(record, dict) or "seed" not in record or "config" not in record:
        raise ValueError(f"{where}: a generator manifest needs 'seed' and 'config'")
    if ("n" in record) == ("indices" in record):
        raise ValueError(f"{where}: a generator manifest needs exactly one of 'n' and 'indices'")
    config_from_dict(record["config"], where)


def split_indices(scene_ids: Sequence[str], where: str = "<split>") -> tuple[int, list[int]]:
    """``(seed, sorted unique indices)`` of procedural scene ids; an error names an id of another form or a second
    seed."""
    seeds, indices = set(), set()
    for scene_id in scene_ids:
        match = SCENE_ID.match(scene_id)
        if match is None:
            raise ValueError(f"{where}: scene id {scene_id!r} is not a procedural one (procedural-<kind>-s<seed>-i<n>)")
        seeds.add(int(match["seed"]))
        indices.add(int(match["index"]))
    if len(seeds) != 1:
        raise ValueError(f"{where}: the scenes come from {len(seeds)} seeds {sorted(seeds)}; expected one")
    return seeds.pop(), sorted(indices)


def split_generator(path: str | Path) -> tuple[int, list[int], ProceduralConfig]:
    """``(seed, indices, config)`` that rebuild the scenes a split file names, from its ``meta.generator``; an error
    names the file and what is missing or inconsistent."""
    import yaml

    path = Path(path)
    try:
        data = yaml.safe_load(path.read_text())
    except (OSError, yaml.YAMLError) as err:
        raise ValueError(f"{path}: not a readable split file ({err})") from err
    record = (data.get("meta") or {}).get("generator") if isinstance(data, dict) else None
    if record is None:
        raise ValueError(f"{path}: no meta.generator (the split was curated from scenes without a {MANIFEST})")
    check_manifest(record, f"{path}: meta.generator")
    try:
        scene_ids = [entry["scene_id"] for entry in data["scenarios"]]
    except (KeyError, TypeError) as err:
        raise ValueError(f"{path}: 'scenarios' must be a list of entries with a scene_id") from err
    seed, indices = split_indices(scene_ids, str(path))
    if seed != record["seed"]:
        raise ValueError(f"{path}: its scenes come from seed {seed}, its meta.generator from seed {record['seed']}")
    return seed, indices, config_from_dict(record["config"], f"{path}: meta.generator.config")


def split_scenes(path: str | Path) -> list:
    """The scenes a split file names, generated in memory from its ``meta.generator`` (index order)."""
    from surround_aug.io.procedural.generator import generate_scene

    seed, indices, config = split_generator(path)
    return [generate_scene(seed, index, config) for index in indices]
