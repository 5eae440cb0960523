"""``benchmarks/closed_loop.py --processes``: the shards cover the scenarios once, in order, and simulating them in
spawned processes gives the episodes of one process."""

from __future__ import annotations

import argparse
import importlib
import sys
from pathlib import Path

import numpy as np
import pytest

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "closed_loop.py"


@pytest.fixture(scope="module")
def bench(tmp_path_factory):
    """The benchmark under a module name of its own (a link in a folder put on ``sys.path``): spawned shards get
    the parent's path and import ``run_shard`` by that name (``closed_loop`` itself may name a test package)."""
    folder = tmp_path_factory.mktemp("bench")
    (folder / "bench_closed_loop_sharded.py").symlink_to(BENCH)
    sys.path.insert(0, str(folder))
    try:
        yield importlib.import_module("bench_closed_loop_sharded")
    finally:
        sys.path.remove(str(folder))
        sys.modules.pop("bench_closed_loop_sharded", None)


@pytest.mark.parametrize(
    ("count", "parts", "expected"),
    [
        (280, 2, [(0, 140), (140, 280)]),
        (7, 3, [(0, 3), (3, 5), (5, 7)]),  # 7 = 3 + 2 + 2: the first gets the extra one
        (2, 4, [(0, 1), (1, 2), (2, 2), (2, 2)]),  # more shards than scenarios: empty ones
        (0, 2, [(0, 0), (0, 0)]),
    ],
)
def test_shard_bounds_hand_computed(bench, count, parts, expected):
    assert bench.shard_bounds(count, parts) == expected


@pytest.mark.parametrize("count", [0, 1, 5, 17, 280])
@pytest.mark.parametrize("parts", [1, 2, 3, 8])
def test_shard_bounds_cover_every_scenario_once_in_order(bench, count, parts):
    bounds = bench.shard_bounds(count, parts)
    assert len(bounds) == parts
    assert [i for lo, hi in bounds for i in range(lo, hi)] == list(range(count))
    sizes = [hi - lo for lo, hi in bounds]
    assert max(sizes) - min(sizes) <= 1


@pytest.mark.e2e
def test_two_processes_give_the_episodes_of_one(bench):
    """PDM-Closed on 3 road scenarios x 1 s: sharded over 2 spawned processes (2 + 1 scenarios), the same ego
    poses as one rollout of all 3, in scenario order."""
    scenarios = bench.make_scenarios(3, seed=2)
    one = bench.rollout(bench.PDMClosedPolicy(), scenarios, horizon_s=1.0)
    args = argparse.Namespace(processes=2, checkpoint=None, post_process=False, device="cpu", threads=1)
    startup, wall, shard_s, sharded = bench.sharded_rollout("pdm_closed", args, scenarios, 1.0)
    assert startup > 0 and wall > 0 and len(shard_s) == 2
    assert [e.scenario_id for e in sharded] == [e.scenario_id for e in one]
    assert wall <= sum(shard_s) + 1e-6
    for a, b in zip(one, sharded, strict=True):
        np.testing.assert_allclose(b.ego_rear_axle, a.ego_rear_axle, atol=1e-9)


@pytest.mark.e2e
def test_a_failing_shard_is_reported_with_its_index(bench, tmp_path):
    """A shard that cannot build its policy (a missing checkpoint) raises in the parent, naming the shard,
    instead of leaving it waiting."""
    scenarios = bench.make_scenarios(2, seed=2)
    args = argparse.Namespace(
        processes=2, checkpoint=tmp_path / "missing.ckpt", post_process=False, device="cpu", threads=1
    )
    with pytest.raises(RuntimeError, match=r"shard [01]: .*missing\.ckpt"):
        bench.sharded_rollout("learned", args, scenarios, 0.5)


def test_a_shard_that_dies_after_it_was_ready_is_reported(bench):
    """Waiting for results, a shard whose process exited with an error before its episodes arrived raises,
    naming it and its exit code, whether or not it had said it was ready; a finished one does not count."""
    import queue as queue_module
    from types import SimpleNamespace

    empty = queue_module.Queue()
    procs = [SimpleNamespace(exitcode=0), SimpleNamespace(exitcode=-9)]
    with pytest.raises(RuntimeError, match=r"shard 1 exit code -9"):
        bench._next_message(empty, procs, finished={0})
    empty.put((1, "done", None))
    assert bench._next_message(empty, procs, finished={0}) == (1, "done", None)
