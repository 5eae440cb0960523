import json
from pathlib import Path

import pytest

from planners.experiments.report import build_report, load_cells, summarize


def _write_cell(root: Path, variant: str, size: int, seed: int, scores: dict[str, float], **extra):
    cell_id = f"{variant}__size{size}__seed{seed}"
    d = root / "cells" / cell_id
    d.mkdir(parents=True)
    mean = sum(scores.values()) / len(scores)
    summary = {"score": mean, "collisions": 0.9, "ttc": 0.8, "drivable": 1.0, "comfort": 0.7, "progress": 0.6}
    (d / "result.json").write_text(
        json.dumps(
            {
                "cell_id": cell_id,
                "variant": variant,
                "axes": {"size": size, "seed": seed},
                "summary": summary,
                "timing": {"total_s": 10.0},
                "hardware": {"cpu": "test"},
                **extra,
            }
        )
    )
    with (d / "scenarios.csv").open("w") as fh:
        fh.write("scenario_id,score\n" + "".join(f"{k},{v}\n" for k, v in scores.items()))


def test_summary_means_and_paired_delta(tmp_path: Path):
    for seed, shift in ((0, 0.0), (1, 0.1)):
        _write_cell(tmp_path, "baseline", 100, seed, {"a": 0.2 + shift, "b": 0.4 + shift})
        _write_cell(tmp_path, "aug", 100, seed, {"a": 0.3 + shift, "b": 0.5 + shift})
    rows = summarize(load_cells(tmp_path))
    base = next(r for r in rows if r["variant"] == "baseline")
    aug = next(r for r in rows if r["variant"] == "aug")
    # baseline seed means: 0.3, 0.4 -> 35.0 ± 7.07 (x100)
    assert base["score"] == pytest.approx(35.0) and base["score_std"] == pytest.approx(7.0710678, rel=1e-6)
    assert aug["delta"] == pytest.approx(10.0) and aug["verdict"] == "better"
    assert aug["delta_low"] == pytest.approx(10.0) and aug["seeds"] == 2
    assert aug["delta_by_seed"] == pytest.approx([10.0, 10.0])
    assert "delta" not in base


def test_build_report_writes_markdown_and_figure(tmp_path: Path):
    for size in (100, 1000):
        _write_cell(tmp_path, "baseline", size, 0, {"a": 0.5, "b": 0.6})
        _write_cell(tmp_path, "aug", size, 0, {"a": 0.6, "b": 0.6})
    md = build_report(tmp_path).read_text()
    assert "| size | variant | inference | seeds | Score |" in md
    assert "+5.00" in md and "| +5.0 |" in md  # the CI, then the one seed's Δ
    assert (tmp_path / "score_vs_size.png").is_file() and (tmp_path / "score_by_variant.png").is_file()


def test_empty_folder_is_an_error(tmp_path: Path):
    with pytest.raises(FileNotFoundError, match="no finished cell"):
        build_report(tmp_path)


def test_a_rows_ci_does_not_depend_on_the_other_rows(tmp_path: Path):
    scores = {"a": 0.2, "b": 0.4, "c": 0.9, "d": 0.1}
    for seed in (0, 1):
        _write_cell(tmp_path, "baseline", 100, seed, scores)
        _write_cell(tmp_path, "aug", 100, seed, {k: v + (0.1 if k in "ab" else -0.05) for k, v in scores.items()})
    alone = next(r for r in summarize(load_cells(tmp_path)) if r["variant"] == "aug")
    _write_cell(tmp_path, "aaa_other", 100, 0, {k: v + 0.3 for k, v in scores.items()})
    with_other = next(r for r in summarize(load_cells(tmp_path)) if r["variant"] == "aug")
    assert (alone["delta_low"], alone["delta_high"]) == (with_other["delta_low"], with_other["delta_high"])


def _set_params(root: Path, cell_id: str, params: dict, reused_from: str | None = None):
    path = root / "cells" / cell_id / "result.json"
    data = json.loads(path.read_text())
    data["params"] = params
    if reused_from:
        data["reused_from"] = reused_from
    path.write_text(json.dumps(data))


def test_setting_figures_and_reused_wall_time(tmp_path: Path):
    from planners.experiments.report import plot_against_setting

    _write_cell(tmp_path, "baseline", 100, 0, {"a": 0.5})
    _set_params(tmp_path, "baseline__size100__seed0", {"augment": False})
    for name, tau, score in (("t01", 0.1, 0.4), ("t05", 0.5, 0.7), ("tinf", float("inf"), 0.6)):
        _write_cell(tmp_path, name, 100, 0, {"a": score})
        _set_params(tmp_path, f"{name}__size100__seed0", {"augment": True, "n_s": 1, "tau": tau}, "elsewhere")
    rows = summarize(load_cells(tmp_path))
    assert next(r for r in rows if r["variant"] == "tinf")["settings"] == {"n_s": 1, "tau": "inf"}
    assert "settings" not in next(r for r in rows if r["variant"] == "baseline")
    # tau varies with n_s fixed: a figure; n_s never varies alone: none.
    assert plot_against_setting(rows, "tau", tmp_path / "tau.png", "t") == tmp_path / "tau.png"
    assert plot_against_setting(rows, "n_s", tmp_path / "ns.png", "t") is None
    md = build_report(tmp_path).read_text()
    json.loads((tmp_path / "summary.json").read_text(), parse_constant=lambda c: pytest.fail(f"non-JSON {c}"))
    assert "![score vs tau](score_vs_tau.png)" in md and "score_vs_n_s" not in md
    # 1 cell ran here (10 s); 3 were copied from elsewhere (30 s), counted apart.
    assert "the 1 cells run here: 0.00 h" in md and "3 cells were copied" in md and "took 0.01 h" in md


def test_the_same_cells_under_another_name_get_the_same_ci(tmp_path: Path):
    scores = {"a": 0.2, "b": 0.4, "c": 0.9, "d": 0.1}
    found = []
    for folder, name in ((tmp_path / "one", "per_scene"), (tmp_path / "two", "ns1_tau0.5")):
        for seed in (0, 1):
            _write_cell(folder, "baseline", 100, seed, scores)
            _write_cell(folder, name, 100, seed, {k: v + (0.1 if k in "ab" else -0.05) for k, v in scores.items()})
            _set_params(folder, f"{name}__size100__seed{seed}", {"augment": True, "n_s": 1, "tau": 0.5})
        found.append(next(r for r in summarize(load_cells(folder)) if r["variant"] == name))
    assert (found[0]["delta_low"], found[0]["delta_high"]) == (found[1]["delta_low"], found[1]["delta_high"])


def test_report_against_another_variant_into_another_folder(tmp_path: Path):
    for seed in (0, 1):
        _write_cell(tmp_path / "runs", "baseline", 100, seed, {"a": 0.2, "b": 0.4})
        _write_cell(tmp_path / "runs", "hd", 100, seed, {"a": 0.3, "b": 0.4})
        _write_cell(tmp_path / "runs", "jerk", 100, seed, {"a": 0.5, "b": 0.6})
    md = build_report(tmp_path / "runs", baseline="hd", out=tmp_path / "vs_hd").read_text()
    rows = {r["variant"]: r for r in json.loads((tmp_path / "vs_hd" / "summary.json").read_text())}
    assert rows["jerk"]["delta"] == pytest.approx(20.0) and rows["baseline"]["delta"] == pytest.approx(-5.0)
    assert "delta" not in rows["hd"] and "against `hd`" in md
    assert not (tmp_path / "runs" / "report.md").exists()


def test_groups_are_ordered_by_number():
    from planners.experiments.report import _natural_key

    assert sorted([(1000,), (300,), ("x",), (3000,)], key=_natural_key) == [(300,), (1000,), (3000,), ("x",)]


def test_baseline_at_another_size_pairs_each_seed_with_it(tmp_path: Path):
    # baseline at 1000 scores 0.5 on both scenarios; aug at 100 scores 0.6 / 0.4 (seed 0) and 0.7 / 0.5 (seed 1):
    # against the 1000 baseline, seed means differ by 0.0 and +0.1 -> Δ +5.0; against the 100 baseline (0.2)
    # it would be +35.0.
    for seed, shift in ((0, 0.0), (1, 0.1)):
        _write_cell(tmp_path, "baseline", 1000, seed, {"a": 0.5, "b": 0.5})
        _write_cell(tmp_path, "baseline", 100, seed, {"a": 0.2, "b": 0.2})
        _write_cell(tmp_path, "aug", 100, seed, {"a": 0.6 + shift, "b": 0.4 + shift})
    rows = {(r["variant"], r["size"]): r for r in summarize(load_cells(tmp_path), baseline_at={"size": 1000})}
    assert rows[("aug", 100)]["delta"] == pytest.approx(5.0)
    assert rows[("aug", 100)]["delta_by_seed"] == pytest.approx([0.0, 10.0])
    assert rows[("baseline", 100)]["delta"] == pytest.approx(-30.0)
    assert "delta" not in rows[("baseline", 1000)]
    md = build_report(tmp_path, baseline_at={"size": 1000}, out=tmp_path / "vs_1000").read_text()
    assert "against `baseline`, size = 1000" in md


def test_baseline_at_leaves_the_same_size_comparison_and_its_ci_as_they_were(tmp_path: Path):
    scores = {"a": 0.2, "b": 0.4, "c": 0.9, "d": 0.1, "e": 0.5}
    for seed in (0, 1):
        for size in (100, 1000):
            _write_cell(tmp_path, "baseline", size, seed, scores)
        _write_cell(tmp_path, "aug", 1000, seed, {k: v + (0.2 if k in "ace" else -0.1) for k, v in scores.items()})
    cells = load_cells(tmp_path)
    plain = next(r for r in summarize(cells) if r["variant"] == "aug")
    at = next(r for r in summarize(cells, baseline_at={"size": 1000}) if r["variant"] == "aug")
    assert plain["delta_low"] < plain["delta"] < plain["delta_high"]  # a real interval, not a point
    assert (at["delta_low"], at["delta_high"]) == (plain["delta_low"], plain["delta_high"])


def test_baseline_at_is_parsed_as_axis_values():
    from planners.commands.report import parse_axes

    assert parse_axes(["size=10000", "dataset=ngsim"]) == {"size": 10000, "dataset": "ngsim"}
    assert parse_axes(None) is None
    with pytest.raises(SystemExit, match="AXIS=VALUE"):
        parse_axes(["size"])


def test_open_loop_validation_table_from_the_cells_logs(tmp_path: Path):
    for seed, ade in ((0, 1.0), (1, 2.0)):
        _write_cell(tmp_path, "baseline", 100, seed, {"a": 0.5})
        log = tmp_path / "cells" / f"baseline__size100__seed{seed}" / "logs" / "version_0" / "metrics.csv"
        log.parent.mkdir(parents=True)
        log.write_text(f"epoch,val/loss,val/min_ade,val/min_fde,val/miss_rate\n0,1.0,{ade},{2 * ade},0.5\n")
    _write_cell(tmp_path, "aug", 100, 0, {"a": 0.6})  # no log: no open-loop row
    _write_cell(tmp_path, "aug2", 100, 1, {"a": 0.6})
    log = tmp_path / "cells" / "aug2__size100__seed1" / "logs" / "version_0" / "metrics.csv"
    log.parent.mkdir(parents=True)
    log.write_text("epoch,val/loss,val/min_ade,val/min_fde,val/miss_rate\n0,1.0,1.25,2.0,0.5\n")
    rows = {r["variant"]: r for r in summarize(load_cells(tmp_path))}
    assert rows["aug2"]["open_loop"]["delta_min_ade_by_seed"] == pytest.approx([-0.75])  # 1.25 - seed 1's 2.0
    # ADE 1.0, 2.0 -> 1.5 ± 0.7071; FDE twice that
    assert rows["baseline"]["open_loop"]["val_min_ade"] == pytest.approx([1.5, 0.70710678])
    assert rows["baseline"]["open_loop"]["val_min_fde"] == pytest.approx([3.0, 1.41421356])
    assert "open_loop" not in rows["aug"]
    md = build_report(tmp_path).read_text()
    # logs without top-1 columns (cells trained before they were logged): n/a, the rest as before
    assert "| 100 | baseline | 2 | n/a | n/a | 1.500 ± 0.707 | 3.000 ± 1.414 | 0.500 ± 0.000 |  |" in md
    assert "| 100 | aug2 | 1 | n/a | n/a | 1.250 ± 0.000 | 2.000 ± 0.000 | 0.500 ± 0.000 | -0.75 |" in md


def test_top1_errors_are_reported_beside_min_ade_where_logged(tmp_path):
    for seed, (top1, ade) in enumerate([(2.0, 1.0), (3.0, 2.0)]):
        _write_cell(tmp_path, "baseline", 100, seed, {"a": 0.5})
        log = tmp_path / "cells" / f"baseline__size100__seed{seed}" / "logs" / "version_0" / "metrics.csv"
        log.parent.mkdir(parents=True)
        log.write_text(
            "epoch,val/loss,val/min_ade,val/min_fde,val/miss_rate,val/top1_ade,val/top1_fde\n"
            f"0,1.0,{ade},{2 * ade},0.5,{top1},{2 * top1}\n"
        )
    rows = {r["variant"]: r for r in summarize(load_cells(tmp_path))}
    assert rows["baseline"]["open_loop"]["val_top1_ade"] == pytest.approx([2.5, 0.70710678])
    md = build_report(tmp_path).read_text()
    assert (
        "| 100 | baseline | 2 | 2.500 ± 0.707 | 5.000 ± 1.414 | 1.500 ± 0.707 | 3.000 ± 1.414 | 0.500 ± 0.000 |" in md
    )


def test_every_row_says_which_inference_it_drove(tmp_path: Path):
    """Recorded in the closed-loop summary; an older cell drove the argmax unless its settings asked otherwise."""
    _write_cell(tmp_path, "baseline", 100, 0, {"a": 0.5}, closed_loop={"inference": "post-processing"})
    _write_cell(tmp_path, "pure", 100, 0, {"a": 0.4}, closed_loop={"inference": "pure learning"})
    _write_cell(tmp_path, "old", 100, 0, {"a": 0.3})
    _write_cell(tmp_path, "asked", 100, 0, {"a": 0.3}, params={"post_processing": True})
    rows = {r["variant"]: r["inference"] for r in summarize(load_cells(tmp_path))}
    assert rows == {
        "baseline": "post-processing",
        "pure": "pure learning",
        "old": "pure learning",
        "asked": "post-processing",
    }
    md = build_report(tmp_path).read_text()
    assert "| 100 | pure | pure learning | 1 |" in md


def _add_pure_learning(root: Path, variant: str, size: int, seed: int, scores: dict[str, float]) -> None:
    """Give a written cell a pure-learning test (as ``planners.experiments.cell.pure_learning_test`` records it)."""
    d = root / "cells" / f"{variant}__size{size}__seed{seed}"
    result = json.loads((d / "result.json").read_text())
    mean = sum(scores.values()) / len(scores)
    result["closed_loop_pure_learning"] = {
        "inference": "pure learning",
        "summary": {"score": mean, "collisions": 0.5, "ttc": 0.5, "drivable": 1.0, "comfort": 0.9, "progress": 0.9},
        "test_s": 3.0,
        "code": "abc",
    }
    (d / "result.json").write_text(json.dumps(result))
    with (d / "scenarios_pure_learning.csv").open("w") as fh:
        fh.write("scenario_id,score\n" + "".join(f"{k},{v}\n" for k, v in scores.items()))


def test_a_cells_pure_learning_test_is_a_row_paired_with_the_same_inference(tmp_path: Path):
    for seed in (0, 1):
        _write_cell(tmp_path, "baseline", 100, seed, {"a": 0.6, "b": 0.8}, closed_loop={"inference": "post-processing"})
        _write_cell(tmp_path, "aug", 100, seed, {"a": 0.7, "b": 0.9}, closed_loop={"inference": "post-processing"})
        _add_pure_learning(tmp_path, "baseline", 100, seed, {"a": 0.2, "b": 0.4})
        _add_pure_learning(tmp_path, "aug", 100, seed, {"a": 0.5, "b": 0.5})
    cells = load_cells(tmp_path)
    assert len(cells) == 8 and sum("derived_from" in c for c in cells) == 4
    rows = {r["variant"]: r for r in summarize(cells)}
    pure = rows["baseline (pure learning)"]
    assert pure["inference"] == "pure learning" and pure["score"] == pytest.approx(30.0)
    # the baseline's pure learning against its post-processing (same checkpoints): 0.3 - 0.7 on every seed
    assert pure["delta"] == pytest.approx(-40.0) and pure["delta_by_seed"] == pytest.approx([-40.0, -40.0])
    # another variant's pure learning against the baseline's pure learning: 0.5 - 0.3
    assert rows["aug (pure learning)"]["delta"] == pytest.approx(20.0)
    assert rows["aug (pure learning)"]["against"] == "baseline (pure learning)"
    assert rows["aug"]["delta"] == pytest.approx(10.0) and "against" not in rows["aug"]
    assert "open_loop" not in pure  # the same checkpoint's validation is the post-processing row's
    md = build_report(tmp_path).read_text()
    assert "4 finished cells" in md and "4 of them also drove their checkpoint with pure learning" in md
    assert "| 100 | baseline (pure learning) | pure learning | 2 | 30.00 ± 0.00 |" in md
