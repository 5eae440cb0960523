"""The hard split: per scenario type, the scenarios on which the rule-based planner scores worst.

How Test14-hard was built (PlanTF): run PDM-Closed over up to ``M`` scenarios per type and keep
the ``N`` lowest-scoring ones per type. Candidates are windows ``(scene, start_step)`` of
``horizon`` seconds with a full 2 s history before ``start_step``, tagged by
:func:`~planners.scenarios.tagger.tag_scenario`. The split file is YAML::

    scenarios:
      - {scene_id: USA_Lanker-1_1_T-1, start_step: 20, type: stopping_with_lead}
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import yaml

from planners.scenarios.tagger import SCENARIO_TYPES, tag_scenario
from surround_aug.datatypes import SampleWindow, Scene
from surround_aug.windows import designate_expert

#: Steps of history before a candidate's start step (2 s at 10 Hz, the planner's buffer).
HISTORY_STEPS = 20


@dataclass(frozen=True)
class SplitEntry:
    """One scenario of a split: a scene, the simulation start step and its type."""

    scene_id: str
    start_step: int
    type: str

    @property
    def scenario_id(self) -> str:
        return f"{self.scene_id}@{self.start_step}"


@dataclass(frozen=True, eq=False)
class Candidate:
    """A tagged window of a scene that the rule-based planner will be scored on."""

    scene: Scene
    start_step: int
    expert_row: int
    scenario_type: str

    @property
    def scenario_id(self) -> str:
        return f"{self.scene.scene_id}@{self.start_step}"


@dataclass
class CandidateReport:
    """Candidates per type, and what was skipped (counted, never silently dropped)."""

    by_type: dict[str, list[Candidate]] = field(default_factory=dict)
    windows: int = 0
    skipped_no_expert: int = 0
    skipped_short_scene: int = 0
    untagged: int = 0


#: scores one batch of candidates: returns ``(len(candidates),)`` float CLS-NR, one per candidate.
Scorer = Callable[[Sequence[Candidate], float], np.ndarray]


def enumerate_candidates(
    scenes: Iterable[Scene],
    horizon_steps: int,
    *,
    stride_steps: int = 10,
    history_steps: int = HISTORY_STEPS,
    types: Sequence[str] = SCENARIO_TYPES,
) -> CandidateReport:
    """Tag every window ``[start, start + horizon_steps]`` (starts every ``stride_steps``) of every scene."""
    rep = CandidateReport(by_type={t: [] for t in types})
    window = SampleWindow(history_steps=history_steps + 1, future_steps=horizon_steps)
    for scene in scenes:
        starts = range(history_steps, scene.num_steps - horizon_steps, stride_steps)
        if len(starts) == 0:
            rep.skipped_short_scene += 1
            continue
        for start in starts:
            rep.windows += 1
            expert = designate_expert(scene, start, window)
            if expert < 0:
                rep.skipped_no_expert += 1
                continue
            tags = [t for t in tag_scenario(scene, start, horizon_steps, expert) if t in rep.by_type]
            if not tags:
                rep.untagged += 1
            for t in tags:
                rep.by_type[t].append(Candidate(scene, start, expert, t))
    return rep


@dataclass(frozen=True)
class Curation:
    """What :func:`curate_hard` kept and measured.

    Attributes:
        entries: the split, in type order, then ascending planner score.
        scores: the planner's CLS-NR (fraction) of every scored scenario id.
        admit_scores: the admission scorer's CLS-NR of every drawn scenario id (empty without ``admit``).
        rejected: per type, drawn candidates dropped because their admission score was below ``admit_min``.
    """

    entries: list[SplitEntry]
    scores: dict[str, float]
    admit_scores: dict[str, float] = field(default_factory=dict)
    rejected: dict[str, int] = field(default_factory=dict)


def curate_hard(
    by_type: dict[str, list[Candidate]],
    scorer: Scorer,
    *,
    per_type_max: int,
    keep: int,
    horizon_s: float,
    rng: np.random.Generator,
    pick: str = "lowest",
    admit: Scorer | None = None,
    admit_min: float = 0.0,
) -> Curation:
    """Draw up to ``per_type_max`` candidates per type (a random subset drawn with ``rng``), score them and keep
    the ``keep`` lowest per type (``pick="lowest"``, a hard split), or ``keep`` of them at random
    (``pick="random"``, a random split, scored for its record). Each window is scored once even when it has
    several types, and kept for one type only: types are filled in ``by_type`` order, and a window an earlier type
    kept is not a candidate of a later one (each scenario counts once in the split's mean, as in Test14-hard).

    ``admit`` (log replay, say) scores the drawn candidates first; those below ``admit_min`` are dropped and
    counted (``Curation.rejected``) before the planner scores the rest: a scenario that the expert's own log
    fails is broken, not hard.
    """
    if per_type_max < 1 or keep < 1:
        raise ValueError(f"per_type_max ({per_type_max}) and keep ({keep}) must be >= 1")
    if pick not in ("lowest", "random"):
        raise ValueError(f"pick must be 'lowest' or 'random', got {pick!r}")
    if not 0.0 <= admit_min <= 1.0:
        raise ValueError(f"admit_min must be a CLS-NR fraction in [0, 1], got {admit_min}")
    chosen: dict[str, list[Candidate]] = {}
    for t, cands in by_type.items():
        idx = np.sort(rng.permutation(len(cands))[:per_type_max])
        chosen[t] = [cands[i] for i in idx]
    unique: dict[str, Candidate] = {}
    for cands in chosen.values():
        for c in cands:
            unique.setdefault(c.scenario_id, c)
    todo = list(unique.values())
    admitted: dict[str, float] = {}
    if admit is not None and todo:
        admitted = dict(zip([c.scenario_id for c in todo], _scored(admit, todo, horizon_s), strict=True))
        todo = [c for c in todo if admitted[c.scenario_id] >= admit_min]
    by_id = dict(zip([c.scenario_id for c in todo], _scored(scorer, todo, horizon_s), strict=True)) if todo else {}
    entries, rejected, taken = [], {}, set()
    for t, drawn in chosen.items():
        scored = [c for c in drawn if c.scenario_id in by_id]
        rejected[t] = len(drawn) - len(scored)
        cands = [c for c in scored if c.scenario_id not in taken]  # one type per scenario, as in Test14-hard
        s = np.array([by_id[c.scenario_id] for c in cands])
        kept = np.arange(len(cands)) if pick == "lowest" else np.sort(rng.permutation(len(cands))[:keep])
        for i in kept[np.argsort(s[kept], kind="stable")][:keep]:
            entries.append(SplitEntry(cands[i].scene.scene_id, cands[i].start_step, t))
            taken.add(cands[i].scenario_id)
    return Curation(entries, by_id, admitted, rejected if admit is not None else {})


def _scored(scorer: Scorer, candidates: Sequence[Candidate], horizon_s: float) -> list[float]:
    scores = np.asarray(scorer(candidates, horizon_s), float)
    if scores.shape != (len(candidates),):
        raise ValueError(f"scorer returned shape {scores.shape} for {len(candidates)} candidates")
    return scores.tolist()


class ParallelScorer:
    """A :data:`Scorer` that splits the candidates into chunks of ``chunk`` and scores them with ``scorer`` in
    ``workers`` processes (one torch thread each), with a progress bar; the scores come back in input order.
    ``workers=1`` scores in this process, chunk by chunk. The rollouts are batched per chunk, and larger chunks
    cost less per scenario (``python benchmarks/pdm_batching.py``: chunks of 8 against 32)."""

    def __init__(self, scorer: Scorer, workers: int = 1, chunk: int = 32, desc: str = "scoring") -> None:
        if workers < 1 or chunk < 1:
            raise ValueError(f"workers ({workers}) and chunk ({chunk}) must be >= 1")
        self.scorer, self.workers, self.chunk, self.desc = scorer, workers, chunk, desc

    def __call__(self, candidates: Sequence[Candidate], horizon_s: float) -> np.ndarray:
        from tqdm import tqdm

        chunks = [list(candidates[i : i + self.chunk]) for i in range(0, len(candidates), self.chunk)]
        out: list[np.ndarray | None] = [None] * len(chunks)
        with tqdm(total=len(candidates), desc=self.desc, unit="scenario") as bar:
            if self.workers == 1:
                for k, part in enumerate(chunks):
                    out[k] = np.asarray(self.scorer(part, horizon_s), float)
                    bar.update(len(part))
            else:
                import multiprocessing
                from concurrent.futures import ProcessPoolExecutor, as_completed

                context = multiprocessing.get_context("spawn")  # no fork of a process that holds torch threads
                with ProcessPoolExecutor(self.workers, mp_context=context, initializer=_one_thread) as pool:
                    futures = {pool.submit(self.scorer, part, horizon_s): k for k, part in enumerate(chunks)}
                    for future in as_completed(futures):
                        k = futures[future]
                        out[k] = np.asarray(future.result(), float)
                        bar.update(len(chunks[k]))
        return np.concatenate([o for o in out if o is not None]) if chunks else np.zeros(0)


def _one_thread() -> None:
    import torch

    torch.set_num_threads(1)


def rollout_scores(policy, candidates: Sequence[Candidate], horizon_s: float) -> np.ndarray:
    """CLS-NR of ``policy`` on each candidate (one batched rollout)."""
    from planners.metrics.functional import score_episode
    from planners.sim.rollout import rollout
    from planners.sim.scenarios import ClosedLoopScenario

    specs = [ClosedLoopScenario(c.scene, c.start_step, c.expert_row, horizon_s, c.scenario_type) for c in candidates]
    episodes = rollout(policy, specs, horizon_s=horizon_s)
    return np.array([score_episode(e)["score"] for e in episodes])


def pdm_closed_scorer(candidates: Sequence[Candidate], horizon_s: float) -> np.ndarray:
    """CLS-NR of the rule-based PDM-Closed planner on each candidate (one batched rollout)."""
    from planners.rule_based.pdm_closed import PDMClosedPolicy  # lazy: the planner is heavy and optional here

    return rollout_scores(PDMClosedPolicy(), candidates, horizon_s)


def log_replay_scorer(candidates: Sequence[Candidate], horizon_s: float) -> np.ndarray:
    """CLS-NR of log replay (the expert's own log, tracked by the LQR) on each candidate (one batched rollout)."""
    from planners.rule_based.log_replay import LogReplayPolicy

    return rollout_scores(LogReplayPolicy(), candidates, horizon_s)


def write_split(entries: Sequence[SplitEntry], path: str | Path, meta: dict | None = None) -> Path:
    """Write the YAML split file (``scenarios: [{scene_id, start_step, type}]`` plus optional ``meta``)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = {"scenarios": [{"scene_id": e.scene_id, "start_step": int(e.start_step), "type": e.type} for e in entries]}
    if meta:
        doc["meta"] = meta
    path.write_text(yaml.safe_dump(doc, sort_keys=False))
    return path


def load_split(path: str | Path) -> list[SplitEntry]:
    """Entries of a YAML split file; raises ``ValueError`` naming the file and the bad entry."""
    path = Path(path)
    doc = yaml.safe_load(path.read_text())
    if not isinstance(doc, dict) or not isinstance(doc.get("scenarios"), list):
        raise ValueError(f"{path}: expected a mapping with a 'scenarios' list")
    out = []
    for i, row in enumerate(doc["scenarios"]):
        if not isinstance(row, dict) or not {"scene_id", "start_step", "type"} <= row.keys():
            raise ValueError(f"{path}: scenarios[{i}] must have scene_id, start_step and type, got {row!r}")
        if not isinstance(row["start_step"], int) or row["start_step"] < 0:
            raise ValueError(f"{path}: scenarios[{i}].start_step must be a non-negative int, got {row['start_step']!r}")
        out.append(SplitEntry(str(row["scene_id"]), int(row["start_step"]), str(row["type"])))
    return out
