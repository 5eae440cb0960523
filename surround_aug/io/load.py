"""Load scenes from any supported source: files and folders in, :class:`Scene` objects out.

Each format is one :class:`Loader` in :data:`LOADERS`; a new adapter (nuPlan ``.db``,
a PLUTO feature cache, ...) is added with one entry. Folders are expanded
recursively and each file's format is detected from its name and content. A
file in a folder that no loader recognises is counted and reported (a warning
naming the first few, and :attr:`FileScan.unknown`); an unrecognised file given
explicitly is an error.
"""

from __future__ import annotations

import logging
from collections.abc import Callable, Iterable, Iterator, Sequence
from dataclasses import dataclass, field
from pathlib import Path

from surround_aug.datatypes import Scene
from surround_aug.io import argoverse2, commonroad, nuplan, pluto_cache, scene_cache

log = logging.getLogger(__name__)


def _never(path: Path) -> bool:
    return False


@dataclass(frozen=True)
class Loader:
    """One scene format.

    Attributes:
        name: format name reported by :func:`scene_files`.
        detect: ``path -> bool``, whether a file is in this format (name and content checks).
        load: ``path -> Iterable[Scene]`` (a file may hold several scenes).
        companion: ``path -> bool``, files that belong to another file's scene (an AV2 map JSON)
            and are therefore neither scenes nor unknown.
    """

    name: str
    detect: Callable[[Path], bool]
    load: Callable[[Path], Iterable[Scene]]
    companion: Callable[[Path], bool] = _never


def _is_cache(path: Path) -> bool:
    # the suffix is decisive: read_scene reports a truncated or corrupt cache file, never a silent skip
    return path.name.endswith(scene_cache.SUFFIX)


def _is_commonroad(path: Path) -> bool:
    return path.name.endswith((".xml", ".xml.gz")) and commonroad.is_commonroad(path)


#: Format name -> loader, tried in this order.
LOADERS: dict[str, Loader] = {
    "scene_cache": Loader(
        "scene_cache", _is_cache, lambda p: [scene_cache.read_scene(p)], lambda p: p.name == scene_cache.MANIFEST
    ),
    "commonroad": Loader("commonroad", _is_commonroad, lambda p: [commonroad.load_commonroad(p)]),
    "argoverse2": Loader(
        "argoverse2", argoverse2.is_argoverse2, lambda p: [argoverse2.load_argoverse2(p)], argoverse2.is_argoverse2_map
    ),
    "nuplan": Loader(
        "nuplan", nuplan.is_nuplan_db, lambda p: nuplan.load_nuplan(p, scenario_filter=nuplan.DEFAULT_FILTER)
    ),
    "pluto_cache": Loader(
        "pluto_cache",
        pluto_cache.is_pluto_feature,
        lambda p: [pluto_cache.load_pluto_scene(p)],
        pluto_cache.is_pluto_trajectory,
    ),
}


def detect_format(path: str | Path) -> str | None:
    """Name of the loader that reads ``path``, or None."""
    path = Path(path)
    for name, loader in LOADERS.items():
        if loader.detect(path):
            return name
    return None


@dataclass(frozen=True)
class FileScan:
    """Result of expanding paths: scene files with their format, and what was left out.

    Attributes:
        files: ``(path, format name)`` in a stable (sorted per folder) order.
        unknown: files inside the given folders that no loader recognised.
        companions: files read as part of another file's scene (AV2 map JSON) or describing a folder of them
            (a scene cache's ``generator.json``).
    """

    files: list[tuple[Path, str]] = field(default_factory=list)
    unknown: list[Path] = field(default_factory=list)
    companions: list[Path] = field(default_factory=list)


def scan(paths: Sequence[str | Path]) -> FileScan:
    """Expand files and folders (recursively) into scene files; see :class:`FileScan`.

    Raises ``FileNotFoundError`` for a path that does not exist and ``ValueError`` for
    an explicitly given file that no loader recognises. Logs a warning with the
    number of unknown files found in folders.
    """
    out = FileScan()
    for given in paths:
        p = Path(given)
        if p.is_dir():
            candidates = sorted(q for q in p.rglob("*") if q.is_file())
            for q in candidates:
                fmt = detect_format(q)
                if fmt is not None:
                    out.files.append((q, fmt))
                elif any(loader.companion(q) for loader in LOADERS.values()):
                    out.companions.append(q)
                else:
                    out.unknown.append(q)
        elif p.is_file():
            fmt = detect_format(p)
            if fmt is None:
                raise ValueError(f"'{p}' is not a scene file of any known format ({', '.join(LOADERS)})")
            out.files.append((p, fmt))
        else:
            raise FileNotFoundError(f"'{p}' does not exist")
    if out.unknown:
        shown = ", ".join(str(q) for q in out.unknown[:5])
        more = f" and {len(out.unknown) - 5} more" if len(out.unknown) > 5 else ""
        log.warning("skipped %d file(s) of no known format: %s%s", len(out.unknown), shown, more)
    return out


def scene_files(paths: Sequence[str | Path]) -> list[tuple[Path, str]]:
    """``(file, format name)`` of every scene file under ``paths`` (see :func:`scan`)."""
    return scan(paths).files


def load_scenes(paths: Sequence[str | Path]) -> Iterator[Scene]:
    """Every scene under ``paths``, lazily, in :func:`scene_files` order."""
    for path, fmt in scene_files(paths):
        yield from LOADERS[fmt].load(path)
