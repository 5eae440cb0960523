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
from surround_aug.errors import DataFormatError, SceneValidationError
from surround_aug.io import argoverse2, commonroad, nuplan, pluto_cache, scene_cache
from surround_aug.io.scenario_filter import ScenarioFilter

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
        broken: ``path -> str | None``, for a file that ``detect`` rejects: why, when its name claims this
            format but its content cannot be read (an empty ``.xml.gz``, a ``.db`` that is not SQLite, an AV2
            parquet without its map JSON); None when the file is simply not of this format.
    """

    name: str
    detect: Callable[[Path], bool]
    load: Callable[[Path], Iterable[Scene]]
    companion: Callable[[Path], bool] = _never
    broken: Callable[[Path], str | None] = lambda path: None


def _is_cache(path: Path) -> bool:
    # the suffix is decisive: read_scene reports a truncated or corrupt cache file, never a silent skip
    return path.name.endswith(scene_cache.SUFFIX)


def _is_commonroad(path: Path) -> bool:
    return path.name.endswith((".xml", ".xml.gz")) and commonroad.is_commonroad(path)


def _broken_commonroad(path: Path) -> str | None:
    """An ``.xml`` / ``.xml.gz`` that cannot be read at all (empty, truncated gzip); a readable XML of another
    schema is just not CommonRoad."""
    if not path.name.endswith((".xml", ".xml.gz")):
        return None
    try:
        commonroad.read_xml(path)
    except DataFormatError as exc:
        return str(exc).removeprefix(f"file '{path}', ")
    return None


def _is_sqlite(path: Path) -> bool:
    with open(path, "rb") as fh:
        return fh.read(16) == b"SQLite format 3\0"


def _broken_nuplan(path: Path) -> str | None:
    """A nuPlan log (``.db``) or map (``.gpkg``; both SQLite files) among the data that is not SQLite."""
    if path.suffix == ".db" and not _is_sqlite(path):
        return "a .db that is not an SQLite database"
    if path.suffix == ".gpkg" and not _is_sqlite(path):
        return "a .gpkg that is not a GeoPackage (SQLite)"
    return None


def _broken_argoverse2(path: Path) -> str | None:
    m = argoverse2.SCENARIO_NAME.match(path.name)
    if not m:
        return None
    return f"an Argoverse 2 scenario without its map log_map_archive_{m.group(1)}.json beside it"


#: Format name -> loader, tried in this order.
LOADERS: dict[str, Loader] = {
    "scene_cache": Loader(
        "scene_cache", _is_cache, lambda p: [scene_cache.read_scene(p)], lambda p: p.name == scene_cache.MANIFEST
    ),
    "commonroad": Loader(
        "commonroad", _is_commonroad, lambda p: [commonroad.load_commonroad(p)], broken=_broken_commonroad
    ),
    "argoverse2": Loader(
        "argoverse2",
        argoverse2.is_argoverse2,
        lambda p: [argoverse2.load_argoverse2(p)],
        argoverse2.is_argoverse2_map,
        _broken_argoverse2,
    ),
    "nuplan": Loader(
        "nuplan",
        nuplan.is_nuplan_db,
        lambda p: nuplan.load_nuplan(p, scenario_filter=nuplan.DEFAULT_FILTER),
        lambda p: p.suffix == ".gpkg" and _is_sqlite(p),  # a map beside its logs
        _broken_nuplan,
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
        broken: ``(path, why)`` of the files whose name claims a known format but whose content cannot be read:
            failures, never "no known format" (:attr:`Loader.broken`; ``why`` does not repeat the file).
    """

    files: list[tuple[Path, str]] = field(default_factory=list)
    unknown: list[Path] = field(default_factory=list)
    companions: list[Path] = field(default_factory=list)
    broken: list[tuple[Path, str]] = field(default_factory=list)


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
                elif (why := _why_broken(q)) is not None:
                    out.broken.append((q, why))
                else:
                    out.unknown.append(q)
        elif p.is_file():
            fmt = detect_format(p)
            if fmt is None:
                why = _why_broken(p)
                if why is not None:
                    out.broken.append((p, why))
                    continue
                raise ValueError(f"'{p}' is not a scene file of any known format ({', '.join(LOADERS)})")
            out.files.append((p, fmt))
        else:
            raise FileNotFoundError(f"'{p}' does not exist")
    if out.unknown:
        shown = ", ".join(str(q) for q in out.unknown[:5])
        more = f" and {len(out.unknown) - 5} more" if len(out.unknown) > 5 else ""
        log.warning("skipped %d file(s) of no known format: %s%s", len(out.unknown), shown, more)
    return out


def _why_broken(path: Path) -> str | None:
    for loader in LOADERS.values():
        why = loader.broken(path)
        if why is not None:
            return why
    return None


def scene_files(paths: Sequence[str | Path]) -> list[tuple[Path, str]]:
    """``(file, format name)`` of every scene file under ``paths`` (see :func:`scan`)."""
    return scan(paths).files


#: What a bad file raises while it is read (the loaders' errors name the file and the field).
LOAD_ERRORS = (DataFormatError, SceneValidationError, ImportError, OSError)
ON_ERROR = ("fail", "skip")


@dataclass
class LoadReport:
    """What :func:`load_scenes` read: files that gave scenes (and each scene's steps), and every file that failed
    (``(path, why)``) or was of no known format. ``summary()`` lists each failed file; ``ok`` is False if any file
    failed."""

    read: int = 0
    failed: list[tuple[Path, str]] = field(default_factory=list)
    unknown: list[Path] = field(default_factory=list)
    lengths: list[int] = field(default_factory=list)  # steps of each scene read

    @property
    def ok(self) -> bool:
        return not self.failed

    def summary(self) -> str:
        lines = [f"{self.read} file(s) read, {len(self.failed)} failed, {len(self.unknown)} of no known format"]
        lines += [f"  failed: {path}: {why}" for path, why in self.failed]
        return "\n".join(lines)


def load_scenes(
    paths: Sequence[str | Path],
    on_error: str = "fail",
    report: LoadReport | None = None,
    scenario_filter: ScenarioFilter | None = None,
) -> Iterator[Scene]:
    """Every scene under ``paths``, lazily, in :func:`scene_files` order.

    ``scenario_filter`` picks the scenarios of nuPlan logs (None: ``nuplan.DEFAULT_FILTER``, one per type every
    15 s); the other formats have one scene per file and ignore it.

    ``on_error="fail"`` (training, experiments): a file whose name claims a known format but cannot be read stops
    the load before any scene is yielded, and a file that fails while it is read raises its error (naming the
    file). ``"skip"`` (inspection): bad files are recorded in ``report`` (:class:`LoadReport`) and the rest is
    read."""
    if on_error not in ON_ERROR:
        raise ValueError(f"on_error must be one of {ON_ERROR}, got {on_error!r}")
    found = scan(paths)
    report = report if report is not None else LoadReport()
    report.unknown = list(found.unknown)
    if found.broken and on_error == "fail":
        path, why = found.broken[0]
        more = f" (and {len(found.broken) - 1} more bad file(s))" if len(found.broken) > 1 else ""
        raise DataFormatError(str(path), "file", why + more)
    report.failed.extend(found.broken)
    for path, fmt in found.files:
        try:
            if fmt == "nuplan" and scenario_filter is not None:
                scenes = list(nuplan.load_nuplan(path, scenario_filter=scenario_filter))
            else:
                scenes = list(LOADERS[fmt].load(path))
        except LOAD_ERRORS as exc:
            if on_error == "fail":
                raise
            report.failed.append((path, str(exc).removeprefix(f"file '{path}', ")))
            continue
        report.read += 1
        report.lengths += [scene.num_steps for scene in scenes]
        yield from scenes
