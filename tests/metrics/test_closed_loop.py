"""ClosedLoopMetrics (torchmetrics) vs its functional twin, deduplication, and the report tables."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch

from planners.metrics.closed_loop import ClosedLoopMetrics, closed_loop_metrics, scenario_hash
from planners.metrics.episode import episode_from_path
from planners.metrics.functional import METRIC_NAMES
from planners.metrics.report import read_per_scenario_csv, summary, write_report
from surround_aug.datatypes.builders import straight_road, tracks_from_positions

DT = 0.1


def _episodes():
    road = straight_road(1)
    n = 40
    good = np.stack([10.0 * DT * np.arange(n), np.zeros(n), np.zeros(n)], -1)
    crash_car = tracks_from_positions(np.stack([np.full(n, 20.0), np.zeros(n)], -1)[None], DT)
    return [
        episode_from_path(good, DT, road, scenario_id="good", route_lanes=[0]),
        episode_from_path(good, DT, road, scenario_id="crash", agents=crash_car, route_lanes=[0]),
    ]


def test_hash_is_stable_and_int64():
    assert scenario_hash("abc") == scenario_hash("abc") != scenario_hash("abd")
    assert -(2**63) <= scenario_hash("abc") < 2**63


@pytest.mark.filterwarnings("ignore:The ..compute.. method")
def test_metric_matches_functional_and_dedupes():
    eps = _episodes()
    m = ClosedLoopMetrics()
    m.update(eps[:1])
    m.update(eps)  # "good" twice, as a padded DDP sampler would
    out = m.compute()
    ref = closed_loop_metrics(eps)
    assert out["num_scenarios"].item() == 2
    assert out["cls_nr"].item() == pytest.approx(0.5)  # 1 and 0
    assert out["no_ego_at_fault_collisions"].item() == pytest.approx(0.5)
    for k, v in ref.items():
        assert out[k].item() == pytest.approx(v, nan_ok=True)
    assert ClosedLoopMetrics.higher_is_better
    m.reset()
    with pytest.raises(ValueError, match="before any update"):
        m.compute()


def test_states_are_cat_reduced():
    m = ClosedLoopMetrics()
    assert m._reductions["scenario_ids"].__name__ == "dim_zero_cat"
    assert all(m._reductions[k].__name__ == "dim_zero_cat" for k in METRIC_NAMES)


@pytest.mark.filterwarnings("ignore:The ..compute.. method")
def test_simulated_ddp_merge_dedupes():
    """Two ranks' states concatenated (what the cat sync does) keep one row per scenario."""
    eps = _episodes()
    a, b = ClosedLoopMetrics(), ClosedLoopMetrics()
    a.update(eps)
    b.update(eps[1:])
    merged = ClosedLoopMetrics()
    for name in merged._defaults:
        setattr(merged, name, [torch.cat(getattr(a, name)), torch.cat(getattr(b, name))])
    assert merged.compute()["num_scenarios"].item() == 2


def test_report_tables(tmp_path):
    rows = [
        {
            "scenario_id": "a",
            "scenario_type": "stopping_with_lead",
            **dict.fromkeys(METRIC_NAMES, 1.0),
            "score": 1.0,
            "speed_limit_known": 1.0,
        },
        {
            "scenario_id": "b",
            "scenario_type": "unknown",
            **dict.fromkeys(METRIC_NAMES, 0.0),
            "speed_limit_compliance": 1.0,  # no limit on the ego's path: nuPlan scores 1
            "score": 0.0,
            "speed_limit_known": 0.0,
        },
    ]
    s = summary(rows)
    assert s["table"]["Score"] == 50.0 and s["table"]["Collisions"] == 50.0
    assert s["aggregate"]["speed_limit_compliance"] == 1.0 and s["speed_limit_applicable_scenarios"] == 1
    paths = write_report(rows, tmp_path, name="cell")
    back = read_per_scenario_csv(paths["csv"])
    assert back[0]["scenario_type"] == "stopping_with_lead" and back[1]["speed_limit_compliance"] == 1.0
    assert [r["speed_limit_known"] for r in back] == [1.0, 0.0]
    md = paths["markdown"].read_text()
    assert "| Score | Collisions | TTC | Drivable | Comfort | Progress |" in md and "| cell | 50.00 |" in md
    assert json.loads(paths["json"].read_text())["table"]["Progress"] == 50.0
