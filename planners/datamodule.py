"""``DrivingDataModule``: scenes -> split by scene -> (SurroundAugDataset) -> PLUTO features -> padded batches.

The training split is optionally wrapped in :class:`surround_aug.dataset.SurroundAugDataset` (the paper's
augmentation); validation and test splits never are. Featurization runs in the DataLoader workers. Samples
without a reference line are dropped by :func:`planners.collate.collate` and counted (``num_skipped``, logged by
the module as ``{stage}/skipped``).
"""

from __future__ import annotations

import hashlib
import os
import sys
from collections import Counter
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any, Literal

import lightning as L
import numpy as np
import torch
from lightning.pytorch.utilities import rank_zero_info, rank_zero_warn
from torch.utils.data import DataLoader, Dataset, Sampler

from planners.closed_loop.data import ScenarioSet, scenario_loader, scenarios_from_scenes, scenarios_from_split
from planners.collate import collate, collate_contrastive
from planners.eval_shards import BatchShardSampler
from planners.features.pluto import PlutoFeaturizer, SkipInvalid
from planners.features.types import ContrastiveFeatures, NoReferenceLineError, PlutoFeatureConfig
from planners.pluto.contrastive import ContrastiveAugmenter, contrastive_features
from surround_aug.dataset import SurroundAugDataset
from surround_aug.datasets import CachedSceneDataset, SceneSampleDataset
from surround_aug.datatypes.sample import Sample, SampleWindow
from surround_aug.datatypes.scene import Scene
from surround_aug.io.pluto_cache import log_of
from surround_aug.io.scenario_filter import ScenarioFilter
from surround_aug.policies import Adaptive, PerEgo, PerScene
from surround_aug.rng import DATASET_DRAW, generator_for
from surround_aug.selection.candidates import SelectionConfig
from surround_aug.selection.filters import FilterConfig

Split = Literal["train", "val", "test"]


def split_keys(scenes: Sequence[Scene], split_by: Literal["log", "scene"]) -> list[str]:
    """The key each scene is split by (:func:`scene_split`): its scene id, or with ``split_by="log"`` the log it
    came from where that log holds several of the loaded scenes (a nuPlan log: its scenes are windows of one drive,
    so they go to one split together): the file's name, or for a PLUTO cache entry its ``<log>`` folder
    (:func:`surround_aug.io.pluto_cache.log_of`); a file of one scene (CommonRoad, Argoverse 2) and a generated
    scene keep their scene id, so their split does not depend on the setting."""
    return split_keys_of([s.scene_id for s in scenes], [s.source_file for s in scenes], split_by)


def split_keys_of(ids: Sequence[str], source_files: Sequence[str], split_by: Literal["log", "scene"]) -> list[str]:
    """:func:`split_keys` from the scenes' ids and source files alone (a lazy dataset's listing)."""
    if split_by not in ("log", "scene"):
        raise ValueError(f"split_by must be 'log' or 'scene', got {split_by!r}")
    ids = list(ids)
    if split_by == "scene":
        return ids
    logs = [log_of(source) if source else "" for source in source_files]
    shared = Counter(log for log in logs if log)
    return [log if log and shared[log] > 1 else sid for sid, log in zip(ids, logs, strict=True)]


def default_index_cache_dir() -> Path:
    """``$XDG_CACHE_HOME/surround_aug/index`` (``~/.cache/surround_aug/index`` without it)."""
    root = os.environ.get("XDG_CACHE_HOME") or str(Path.home() / ".cache")
    return Path(root) / "surround_aug" / "index"


def scene_split(scene_id: str, val_fraction: float, test_fraction: float) -> Split:
    """Split of a scene from ``u = sha256(scene_id) / 2^64`` in [0, 1): test if ``u < test_fraction``, val if
    ``u < test_fraction + val_fraction``, else train. Depends on the id only: stable across runs and data sizes."""
    u = int.from_bytes(hashlib.sha256(scene_id.encode()).digest()[:8], "big") / 2.0**64
    if u < test_fraction:
        return "test"
    return "val" if u < test_fraction + val_fraction else "train"


class FeaturizedDataset(Dataset):
    """``transform(base[i])`` for every item of a map-style dataset of samples (the non-augmented path)."""

    def __init__(self, base: Dataset, transform) -> None:
        self.base = base
        self.transform = transform

    def __len__(self) -> int:
        return len(self.base)

    def __getitem__(self, index: int):
        return self.transform(self.base[index])

    def scene_id_of(self, index: int) -> str:
        """The scene id of item ``index`` (the base's)."""
        return self.base.scene_id_of(index)


def _sample_key(sample: Sample) -> int:
    """Stable 63-bit integer of (scene id, current step, ego track id) for per-item random draws."""
    prov = sample.provenance
    text = f"{prov.scene_id}|{prov.current_step}|{prov.ego_track_id}".encode()
    return int.from_bytes(hashlib.sha256(text).digest()[:8], "big") >> 1


class ContrastiveTransform:
    """Sample -> :class:`ContrastiveFeatures` with :func:`planners.pluto.contrastive.contrastive_features`.

    The augmenter's generator is ``generator_for(seed, epoch, key(sample))`` so each item's draw depends only on
    (seed, epoch, the sample's identity). An anchor or positive without a reference line gives None (dropped and
    counted by ``collate_contrastive``); a negative without one gives ``negative_valid=False``.
    """

    def __init__(self, featurizer: PlutoFeaturizer, seed: int) -> None:
        self.featurizer = featurizer
        self.augmenter = ContrastiveAugmenter()
        self.seed = seed
        self.epoch = 0

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def __call__(self, sample: Sample) -> ContrastiveFeatures | None:
        rng = generator_for(self.seed, self.epoch, _sample_key(sample))
        try:
            return contrastive_features(sample, self.featurizer, self.augmenter, rng)
        except NoReferenceLineError:
            return None


class DrivingDataModule(L.LightningDataModule):
    """Driving scenes as PLUTO batches, split by scene, with the surrounding-vehicle augmentation on train.

    Args:
        source: ``procedural`` (generated, ``num_scenes`` with ``seed``), or ``commonroad`` / ``argoverse2`` /
            ``nuplan`` / ``pluto_cache`` / ``cache`` files under ``paths`` (any format
            :func:`surround_aug.io.load.load_scenes` reads; the name documents the intent, detection is per file).
        paths: files or folders for the file sources.
        scenario_filter: a nuPlan scenario-filter YAML (devkit / planTF / tuplan_garage: types, tokens, log names,
            a cap per type, a time threshold; :class:`~surround_aug.io.scenario_filter.ScenarioFilter`) choosing
            the scenarios of the nuPlan logs under ``paths`` and ``test_paths``; None: one per type every 15 s.
            Refused where no scene comes from a nuPlan log.
        on_error: ``fail`` (the default for training: a bad file stops before training, naming itself) or ``skip``
            (bad files are left out and listed; :func:`surround_aug.io.load.load_scenes`).
        num_scenes: procedural scenes to generate.
        procedural: :class:`~surround_aug.io.procedural.ProceduralConfig` fields of the generated scenes (training,
            and ``test_source: procedural``), e.g. ``{shoulder_width: 1.0}`` for the shoulders of the shipped
            closed-loop splits, ``{driver_types: [cautious, normal, aggressive]}``; None: the defaults (the embedded
            data). An unknown field or a bad value is an error naming it.
        seed: procedural generation, augmentation draws and contrastive draws.
        history_steps, future_steps, stride: the sample window (steps; stride between current steps).
        val_fraction, test_fraction: scene split (:func:`scene_split`).
        split_by: ``log`` (the default: the scenes of one file of several, a nuPlan log, share a split) or
            ``scene`` (every scene by its own id); :func:`split_keys`. Never by window.
        index_cache: keep the selection index of the training split on disk, so it is built once per (data,
            selection settings) and read back on the next fit (``augment`` only).
        index_cache_dir: where (None: :func:`default_index_cache_dir`).
        scene_cache_size: scenes each process keeps in memory where the source is read lazily (a scene cache:
            :meth:`lazy_splits`).
        shuffle_scene_window: the training order (:class:`EpochShuffle`). 0 (the default): every item in a random
            order. ``K > 0``: the scenes in a random order, ``K`` at a time, and the items of those ``K`` scenes
            (their windows and augmented copies) in a random order, so a lazy split with ``scene_cache_size >= K``
            reads each scene once per epoch instead of once per item. A batch then holds items of fewer scenes
            (about ``batch_size / items per scene`` at ``K <= batch_size``); with ``contrastive_negatives:
            in_batch`` an item's own scene's other items become its negatives (docs/planner.md).
        batch_size, num_workers: DataLoader settings.
        augment: wrap the training split in ``SurroundAugDataset`` (originals kept, ``include_original=True``).
        policy: ``per_scene`` (``n_s`` vehicles per sample), ``adaptive`` (beyond the paper: ``n_s`` to ``n_s_max``
            per sample, more where the expert's behaviour is rare) or ``per_ego`` (``n_e`` over the dataset, None = one
            per expert sample); ``tau`` is the softmax temperature of the heading-deviation weights.
        filters: comma list of ``disp``, ``comf``, ``ttc`` ('' for none); ``d_min`` (m), ``k_comf``, ``k_ttc``,
            ``comfort_mode`` their thresholds; ``selection_radius`` (m) the eligibility radius;
            ``selection_weight`` the softmax score (the paper's ``heading_deviation``, or, beyond the paper,
            ``jerk`` / ``interaction``).
        contrastive: emit ``ContrastiveBatch`` for training (PLUTO's CIL; on by default, as PLUTO trains).
        max_agents, map_radius, max_polygons, points_per_polyline, ref_line_length, ref_line_spacing, max_ref_points,
            max_ref_lines: feature sizes (:class:`~planners.features.types.PlutoFeatureConfig`).
        ref_line_mode: ``route`` (PLUTO's: the route roadblocks' lanes, neighbours included, so a lane change is a
            reference line) or ``successors`` (the ego's lanes and every successor).
        mask_red_light_future: cut the ego's GT future where it enters a lane that is red now (PLUTO's).
        cost_map_size, cost_map_resolution: drivable-area SDF per sample (pixels per side, m per pixel; 0 = none),
            needed by ``model.collision_weight > 0`` (on by default, PLUTO's). Default 100 px at 1 m: the 100 m
            PLUTO crops to, at 1/5 of its 0.2 m resolution (``benchmarks/featurizer.py``: 1.8 ms per procedural
            sample at 100 px, 43.5 ms at PLUTO's 600 px / 0.2 m).
        test_source: scenes of the closed-loop test: None = the ``test`` split of ``source``; ``procedural``
            (``test_num_scenes`` generated with ``test_seed``, e.g. another seed than training), ``split`` (just
            the scenes ``test_split`` names, generated from its ``meta.generator``: a shipped split of
            ``examples/splits/``) or files under ``test_paths`` (``commonroad``, ``argoverse2``, ``nuplan`` logs
            with ``scenario_filter``, ``pluto_cache`` entries, a scene ``cache``; the format is detected per file).
        test_split: a ``curate-hard`` split YAML; its scenarios are looked up among the ``test_source`` scenes
            (all scenes of ``source`` when ``test_source`` is None). Without it: one scenario per test scene.
        test_batch_size: scenarios simulated together per test batch (one planner call per step for all).
    """

    def __init__(
        self,
        source: Literal["procedural", "commonroad", "argoverse2", "nuplan", "pluto_cache", "cache"] = "procedural",
        paths: list[str] | None = None,
        scenario_filter: str | None = None,
        on_error: Literal["fail", "skip"] = "fail",
        num_scenes: int = 40,
        procedural: dict[str, Any] | None = None,
        seed: int = 0,
        history_steps: int = 21,
        future_steps: int = 80,
        stride: int = 10,
        val_fraction: float = 0.15,
        test_fraction: float = 0.15,
        split_by: Literal["log", "scene"] = "log",
        index_cache: bool = True,
        index_cache_dir: str | None = None,
        scene_cache_size: int = 8,
        shuffle_scene_window: int = 0,
        batch_size: int = 32,
        num_workers: int = 0,
        augment: bool = False,
        policy: Literal["per_scene", "per_ego", "adaptive"] = "per_scene",
        n_s: int = 1,
        tau: float = 0.5,
        n_e: int | None = None,
        n_s_max: int = 2,
        filters: str = "",
        d_min: float = 3.0,
        k_comf: int = 5,
        k_ttc: int = 0,
        comfort_mode: Literal["any", "all"] = "any",
        selection_radius: float = 50.0,
        selection_weight: Literal["heading_deviation", "jerk", "interaction"] = "heading_deviation",
        contrastive: bool = True,
        max_agents: int = 48,
        map_radius: float = 120.0,
        max_polygons: int | None = None,
        points_per_polyline: int = 21,
        ref_line_length: float = 120.0,
        ref_line_spacing: float = 1.0,
        max_ref_points: int = 120,
        max_ref_lines: int | None = None,
        ref_line_mode: Literal["route", "successors"] = "route",
        mask_red_light_future: bool = True,
        cost_map_size: int = 100,
        cost_map_resolution: float = 1.0,
        test_source: Literal["procedural", "commonroad", "argoverse2", "nuplan", "pluto_cache", "cache", "split"]
        | None = None,
        test_paths: list[str] | None = None,
        test_num_scenes: int = 20,
        test_seed: int = 1,
        test_split: str | None = None,
        test_batch_size: int = 16,
    ) -> None:
        super().__init__()
        if source != "procedural" and not paths:
            raise ValueError(f"source '{source}' needs paths")
        missing = [
            str(p) for p in [*(paths or []), *(test_paths or []), *([scenario_filter] if scenario_filter else [])]
            if not Path(p).exists()
        ]  # fmt: skip
        if missing:
            raise FileNotFoundError(f"data path(s) {missing} do not exist")
        if on_error not in ("fail", "skip"):
            raise ValueError(f"on_error must be 'fail' or 'skip', got {on_error!r}")
        if not (0 <= val_fraction and 0 <= test_fraction and val_fraction + test_fraction < 1):
            raise ValueError(f"split fractions must be >= 0 and sum below 1, got {val_fraction}, {test_fraction}")
        if split_by not in ("log", "scene"):
            raise ValueError(f"split_by must be 'log' or 'scene', got {split_by!r}")
        if scene_cache_size < 1:
            raise ValueError(f"scene_cache_size must be >= 1, got {scene_cache_size}")
        if shuffle_scene_window < 0:
            raise ValueError(
                f"shuffle_scene_window must be >= 0 (0: items in a random order), got {shuffle_scene_window}"
            )
        if test_source not in (None, "procedural", "split") and not test_paths:
            raise ValueError(f"test_source '{test_source}' needs test_paths")
        if test_source == "split" and not test_split:
            raise ValueError("test_source 'split' needs test_split (the split file whose meta.generator rebuilds it)")
        self.save_hyperparameters()
        self.procedural_config = self._procedural_config()  # validated now, before any data is read
        self.scenario_filter = ScenarioFilter.from_yaml(scenario_filter) if scenario_filter else None
        self.window = SampleWindow(history_steps, future_steps, stride)
        self.feature_config = PlutoFeatureConfig(
            max_agents=max_agents,
            map_radius=map_radius,
            max_polygons=max_polygons,
            static_radius=map_radius,
            points_per_polyline=points_per_polyline,
            ref_line_length=ref_line_length,
            ref_line_spacing=ref_line_spacing,
            max_ref_points=max_ref_points,
            max_ref_lines=max_ref_lines,
            ref_line_mode=ref_line_mode,
            mask_red_light_future=mask_red_light_future,
            cost_map_size=cost_map_size,
            cost_map_resolution=cost_map_resolution,
        )
        self.featurizer = PlutoFeaturizer(self.feature_config)
        self.selection = SelectionConfig(
            radius=selection_radius,
            weight=selection_weight,
            filters=FilterConfig.parse(filters, d_min=d_min, k_comf=k_comf, k_ttc=k_ttc, comfort_mode=comfort_mode),
        )
        self.policy = {
            "per_scene": lambda: PerScene(n_s, tau),
            "per_ego": lambda: PerEgo(n_e, tau),
            "adaptive": lambda: Adaptive(n_min=n_s, n_max=n_s_max, tau=tau),
        }[policy]()
        self._scenes: dict[Split, list[Scene]] | None = None
        self._lazy: dict[Split, CachedSceneDataset] | None = None
        self._lazy_known = False
        self._test_scenarios: ScenarioSet | None = None
        self.datasets: dict[Split, Dataset] = {}

    # ---- scenes -----------------------------------------------------------------------------------------------

    def _procedural_config(self):
        """The :class:`~surround_aug.io.procedural.ProceduralConfig` of ``procedural`` (defaults where unset)."""
        from surround_aug.io.procedural.manifest import config_from_dict

        return config_from_dict(dict(self.hparams.procedural or {}), "data.procedural")  # unset fields: defaults

    def _load_scenes(self) -> list[Scene]:
        hp = self.hparams
        if hp.source == "procedural":
            from surround_aug.io.procedural.generator import generate_scenes

            scenes = list(generate_scenes(hp.num_scenes, hp.seed, self.procedural_config))
            return scenes if hp.test_source == "nuplan" else self._check_filtered(scenes, "data.source procedural")
        from surround_aug.io.load import LoadReport, load_scenes

        report = LoadReport()
        scenes = list(load_scenes(hp.paths, hp.on_error, report, self.scenario_filter))
        if not report.ok:
            print(f"data: {report.summary()}", file=sys.stderr)
        return self._check_filtered(scenes, "data.paths")

    def _check_filtered(self, scenes: list[Scene], where: str) -> list[Scene]:
        """``scenes``; a scenario filter on data with no nuPlan log is an error (it would have chosen nothing)."""
        if self.scenario_filter is not None and not any(scene.source == "nuplan" for scene in scenes):
            raise ValueError(
                f"data.scenario_filter {self.hparams.scenario_filter} chooses scenarios of nuPlan logs, but none of "
                f"the {len(scenes)} scenes of {where} comes from one"
            )
        return scenes

    def _check_split_counts(self, counts: dict[Split, int]) -> None:
        hp = self.hparams
        wanted = {"train": 1.0, "val": hp.val_fraction, "test": hp.test_fraction}
        empty = [k for k, v in counts.items() if wanted[k] > 0 and not v]
        if empty:
            raise ValueError(
                f"{hp.source} data: split(s) {empty} have no scene ({counts} of {sum(counts.values())} scenes); "
                "use more scenes or larger fractions"
            )

    def lazy_splits(self) -> dict[Split, CachedSceneDataset] | None:
        """Where ``source`` is ``cache`` and every file under ``paths`` is a ``.scene.npz``: each split's files as a
        :class:`~surround_aug.datasets.CachedSceneDataset`, which reads one scene per item from disk (an LRU of
        ``scene_cache_size`` scenes per process), so the data need not fit in memory. Their listing (scene id,
        source file, step length, sample steps) is cached beside the selection index. None for every other
        source (its scenes are loaded into memory)."""
        hp = self.hparams
        if not self._lazy_known and hp.source == "cache":
            from surround_aug.io.load import scan

            found = scan(hp.paths)
            if found.files and not found.broken and all(fmt == "scene_cache" for _, fmt in found.files):
                if self.scenario_filter is not None:
                    raise ValueError(
                        f"data.scenario_filter {hp.scenario_filter} chooses scenarios of nuPlan logs, but data.paths "
                        "holds a scene cache (its scenes are already cut)"
                    )
                listing = self._cache_dir() if hp.index_cache else None
                every = CachedSceneDataset(
                    [path for path, _ in found.files], self.window, hp.scene_cache_size, listing_cache_dir=listing
                )
                keys = split_keys_of(every.scene_ids, every.source_files, hp.split_by)
                where = np.asarray([scene_split(k, hp.val_fraction, hp.test_fraction) for k in keys])
                splits: tuple[Split, ...] = ("train", "val", "test")
                self._check_split_counts({k: int((where == k).sum()) for k in splits})
                self._lazy = {k: every.subset(np.flatnonzero(where == k)) for k in splits}
        self._lazy_known = True  # scanned once: a non-lazy source is not scanned again
        return self._lazy

    def _cache_dir(self) -> Path:
        return Path(self.hparams.index_cache_dir) if self.hparams.index_cache_dir else default_index_cache_dir()

    def split_scenes(self) -> dict[Split, list[Scene]]:
        """Scenes of each split (loaded once, all in memory: a lazy source is read whole here, so the data module
        itself never calls this for one); raises if a split with a positive fraction is empty."""
        if self._scenes is None:
            hp = self.hparams
            lazy = self.lazy_splits()
            if lazy is not None:
                self._scenes = {k: [ds.scene(i) for i in range(len(ds.paths))] for k, ds in lazy.items()}
                return self._scenes
            scenes = self._load_scenes()
            out: dict[Split, list[Scene]] = {"train": [], "val": [], "test": []}
            for scene, key in zip(scenes, split_keys(scenes, hp.split_by), strict=True):
                out[scene_split(key, hp.val_fraction, hp.test_fraction)].append(scene)
            self._check_split_counts({k: len(v) for k, v in out.items()})
            self._scenes = out
        return self._scenes

    def test_scenes(self) -> list[Scene]:
        """The held-out scenes for the closed-loop test loop (``test_source``, else the ``test`` split)."""
        hp = self.hparams
        if hp.test_source == "procedural":
            from surround_aug.io.procedural.generator import generate_scenes

            return list(generate_scenes(hp.test_num_scenes, hp.test_seed, self.procedural_config))
        if hp.test_source == "split":
            from surround_aug.io.procedural.manifest import split_scenes

            return split_scenes(hp.test_split)
        if hp.test_source is not None:
            from surround_aug.io.load import load_scenes

            scenes = list(load_scenes(hp.test_paths, hp.on_error, scenario_filter=self.scenario_filter))
            return self._check_filtered(scenes, "data.test_paths") if hp.test_source == "nuplan" else scenes
        lazy = self.lazy_splits()
        if lazy is not None:  # just the test split's files
            return [lazy["test"].scene(i) for i in range(len(lazy["test"].paths))]
        return self.split_scenes()["test"]

    def test_scenarios(self) -> ScenarioSet:
        """The closed-loop test set (built once): the ``test_split`` entries, or one scenario per test scene."""
        if self._test_scenarios is None:
            hp = self.hparams
            if hp.test_split:
                pool = self.test_scenes() if hp.test_source is not None else self._split_pool(hp.test_split)
                self._test_scenarios = scenarios_from_split(hp.test_split, pool)
            else:
                source = (
                    f"{hp.test_source} seed {hp.test_seed}"
                    if hp.test_source == "procedural"
                    else (hp.test_source or f"the test split of {hp.source}")
                )
                self._test_scenarios = scenarios_from_scenes(self.test_scenes(), source=source)
            print(self._test_scenarios.describe())
            if not len(self._test_scenarios):
                raise ValueError(f"no closed-loop test scenario: {self._test_scenarios.describe()}")
        return self._test_scenarios

    def _split_pool(self, split_file: str) -> list[Scene]:
        """The scenes a ``test_split`` is looked up among: every scene of ``source`` (of a lazy source, just the
        files of the scene ids the split names)."""
        lazy = self.lazy_splits()
        if lazy is None:
            return self._load_scenes()
        from planners.scenarios.hard_split import load_split

        wanted = {entry.scene_id for entry in load_split(split_file)}
        return [ds.scene(i) for ds in lazy.values() for i, sid in enumerate(ds.scene_ids) if sid in wanted]

    @property
    def dt(self) -> float:
        """Sampling period (s) shared by every scene; raises if the scenes disagree (the model's labels assume one)."""
        lazy = self.lazy_splits()
        if lazy is not None:
            periods = {round(d, 6): sid for ds in lazy.values() for d, sid in zip(ds.dts, ds.scene_ids, strict=True)}
        else:
            periods = {
                round(float(scene.dt), 6): scene.scene_id for split in self.split_scenes().values() for scene in split
            }
        if len(periods) != 1:
            raise ValueError(
                f"{self.hparams.source} data: scenes have several sampling periods "
                f"{sorted(periods)} s (e.g. scenes {sorted(periods.values())[:4]})"
            )
        return next(iter(periods))

    # ---- datasets ---------------------------------------------------------------------------------------------

    def _transform(self, train: bool):
        if train and self.hparams.contrastive:
            return ContrastiveTransform(self.featurizer, self.hparams.seed)
        return SkipInvalid(self.featurizer)

    def setup(self, stage: str | None = None) -> None:
        if stage == "test" or self.datasets:  # the closed-loop test set is built by test_scenarios()
            return
        hp = self.hparams
        lazy = self.lazy_splits()
        if lazy is not None:
            bases: dict[Split, Dataset] = dict(lazy)
            counts = {k: len(ds.paths) for k, ds in lazy.items()}
        else:
            scenes = self.split_scenes()
            bases = {k: SceneSampleDataset(v, self.window) for k, v in scenes.items()}
            counts = {k: len(v) for k, v in scenes.items()}
        base_train = bases["train"]
        if hp.augment:
            self.datasets["train"] = SurroundAugDataset(
                base_train,
                policy=self.policy,
                selection=self.selection,
                include_original=True,
                seed=hp.seed,
                transform=self._transform(train=True),
                progress=False,
                cache_dir=self._cache_dir() if hp.index_cache else None,
            )
            rank_zero_info(f"data: {self.datasets['train'].report()}")  # what the augmentation adds, and why not more
        else:
            self.datasets["train"] = FeaturizedDataset(base_train, self._transform(train=True))
            rank_zero_info(f"data: {len(base_train)} training samples of {counts['train']} scenes, no augmentation")
        if lazy is not None:
            rank_zero_info(f"data: {sum(counts.values())} scene files read lazily ({hp.scene_cache_size} per process)")
            if hp.shuffle_scene_window > hp.scene_cache_size:
                rank_zero_warn(
                    f"shuffle_scene_window {hp.shuffle_scene_window} > scene_cache_size {hp.scene_cache_size}: the "
                    "scenes of one run do not fit the cache, so some are read more than once per epoch"
                )
        for split in ("val", "test"):
            self.datasets[split] = FeaturizedDataset(bases[split], self._transform(train=False))

    def set_epoch(self, epoch: int) -> None:
        """Re-draw the augmentation (and the contrastive draws) for ``epoch``; called by the module each epoch."""
        train = self.datasets.get("train")
        if isinstance(train, SurroundAugDataset):
            train.set_epoch(epoch)
        transform = train.transform if train is not None else None
        if isinstance(transform, ContrastiveTransform):
            transform.set_epoch(epoch)

    def summary(self) -> dict[str, Any]:
        """Scene and item counts of each split (and the augmentation stats)."""
        lazy = self.lazy_splits()
        if lazy is not None:
            out: dict[str, Any] = {f"{k}_scenes": len(ds.paths) for k, ds in lazy.items()}
        else:
            out = {f"{k}_scenes": len(v) for k, v in self.split_scenes().items()}
        out.update({f"{k}_items": len(v) for k, v in self.datasets.items()})
        train = self.datasets.get("train")
        if isinstance(train, SurroundAugDataset):
            out["augmentation"] = train.stats
        return out

    # ---- loaders ----------------------------------------------------------------------------------------------

    def _loader(self, split: Split, shuffle: bool) -> DataLoader:
        dataset = self.datasets[split]
        contrastive = split == "train" and self.hparams.contrastive
        if shuffle:
            sampler: Sampler | None = EpochShuffle(dataset, self.hparams.seed, self.hparams.shuffle_scene_window)
        else:  # whole single-process batches per rank under DDP (planners/eval_shards.py)
            sampler = BatchShardSampler(dataset, self.hparams.batch_size)
            if not sampler.exact:
                rank_zero_warn(
                    f"{split}: {len(dataset)} items make fewer batches of {self.hparams.batch_size} than the "
                    f"{sampler.num_replicas} ranks, so each rank gets one smaller batch and the {split} losses are "
                    "not one process's (docs/scaling.md)"
                )
        return DataLoader(
            dataset,
            batch_size=self.hparams.batch_size,
            sampler=sampler,
            num_workers=self.hparams.num_workers,
            collate_fn=collate_contrastive if contrastive else collate,
            generator=_loader_generator(self.hparams.seed),
        )

    def train_dataloader(self) -> DataLoader:
        """The training loader, shuffled by :class:`EpochShuffle` (an epoch's order depends on (seed, epoch) only,
        so a fit resumed at epoch ``E`` sees the order that a fit which ran through saw there)."""
        return self._loader("train", shuffle=True)

    def val_dataloader(self) -> DataLoader:
        """The validation loader; under DDP each rank takes whole batches of one process
        (:class:`~planners.eval_shards.BatchShardSampler`), so the logged metrics are one process's."""
        return self._loader("val", shuffle=False)

    def test_dataloader(self) -> DataLoader:
        """Batches (lists) of ``test_batch_size`` closed-loop scenarios, each scenario on exactly one DDP rank."""
        return scenario_loader(self.test_scenarios(), self.hparams.test_batch_size)


def _loader_generator(seed: int) -> torch.Generator:
    """The DataLoader's generator (it draws the workers' base seed), seeded from ``seed``."""
    return torch.Generator().manual_seed(int(generator_for(seed, 0, DATASET_DRAW - 1).integers(0, 2**62)))


#: ``generator_for`` index of the training shuffle (apart from every item's and the dataset-level draws).
SHUFFLE_DRAW = DATASET_DRAW - 2


class EpochShuffle(Sampler[int]):
    """A random order of a dataset's items per epoch, from ``generator_for(seed, epoch, SHUFFLE_DRAW)``.

    ``scene_window`` 0: a permutation of the items. ``K > 0``: :func:`scene_window_order` over the items' scenes
    (``dataset.item_scene_ids()`` where the dataset has it, as :class:`~surround_aug.SurroundAugDataset` does,
    else ``dataset.scene_id_of(i)`` per item), so each run of ``K`` scenes' items is contiguous.

    The order depends on (seed, epoch) only, never on how far earlier epochs were iterated, so a fit resumed at
    epoch ``E`` sees epoch ``E``'s order. Lightning calls :meth:`set_epoch` at every epoch start (and wraps the
    sampler for distributed training), as it does for ``DistributedSampler``.
    """

    def __init__(self, dataset: Dataset, seed: int, scene_window: int = 0) -> None:
        if scene_window < 0:
            raise ValueError(f"scene_window must be >= 0, got {scene_window}")
        self.dataset, self.seed, self.epoch, self.scene_window = dataset, int(seed), 0, int(scene_window)

    def set_epoch(self, epoch: int) -> None:
        self.epoch = int(epoch)

    def __len__(self) -> int:
        return len(self.dataset)

    def __iter__(self) -> Iterator[int]:
        rng = generator_for(self.seed, self.epoch, SHUFFLE_DRAW)
        if not self.scene_window:
            return iter(rng.permutation(len(self.dataset)).tolist())
        return iter(scene_window_order(item_scene_ids(self.dataset), self.scene_window, rng).tolist())


def item_scene_ids(dataset: Dataset) -> np.ndarray:
    """``(N,)`` the scene id of every item of ``dataset`` (its current epoch)."""
    if hasattr(dataset, "item_scene_ids"):
        return np.asarray(dataset.item_scene_ids())
    if hasattr(dataset, "scene_id_of"):
        return np.asarray([dataset.scene_id_of(i) for i in range(len(dataset))])
    raise TypeError(f"{type(dataset).__name__} has no item_scene_ids() or scene_id_of(): cannot group its items")


def scene_window_order(scene_of: np.ndarray, window: int, rng: np.random.Generator) -> np.ndarray:
    """``(N,)`` int64 a permutation of the items ``scene_of (N,)`` (each item's scene key): the scenes in a random
    order, cut into runs of ``window`` scenes; each run's items contiguous and in a random order among themselves."""
    if len(scene_of) == 0:
        return np.zeros(0, np.int64)
    _, scene = np.unique(scene_of, return_inverse=True)
    position = rng.permutation(int(scene.max()) + 1)[scene]  # each item's scene's place in the scene order
    return np.lexsort((rng.random(len(scene)), position // window)).astype(np.int64)
