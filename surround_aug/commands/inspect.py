"""``surround-aug inspect PATH...``: one row per scene, then a total row.

Columns: scene id, source, agents by type (vehicle, pedestrian, bicycle), steps,
dt (s), lanes, crosswalks, lanes with a traffic light (a known state at some
step), and the number of valid training samples for the window
(:func:`surround_aug.windows.sample_steps`). The total row also counts the
scenes too short for the window, the scenes that failed to load and the files
of no known format found in folders. ``--json`` prints one JSON object per line
instead (``"kind": "scene"`` rows, then one ``"kind": "total"``).
"""

from __future__ import annotations

import argparse
import json
import sys

from surround_aug.datatypes import AgentType, SampleWindow, Scene, TrafficLight
from surround_aug.io.load import LoadReport, load_scenes
from surround_aug.windows import sample_steps

_TYPES = (("vehicles", AgentType.VEHICLE), ("pedestrians", AgentType.PEDESTRIAN), ("bicycles", AgentType.BICYCLE))
_COUNTS = ("agents", "vehicles", "pedestrians", "bicycles", "steps", "lanes", "crosswalks", "lights", "samples")


def add_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("paths", nargs="+", metavar="PATH", help="scene files or folders (searched recursively)")
    parser.add_argument("--json", action="store_true", help="print JSON lines (one per scene, then a total)")
    parser.add_argument("--history-steps", type=int, default=21, help="history steps of a sample, incl. current (21)")
    parser.add_argument("--future-steps", type=int, default=80, help="future steps of a sample (80)")
    parser.add_argument("--stride", type=int, default=10, help="steps between a scene's samples (10, as data.stride)")
    add_on_error_argument(parser, "skip")


def add_on_error_argument(parser: argparse.ArgumentParser, default: str) -> None:
    """``--on-error fail|skip``: the one policy for bad files of every command that reads many."""
    parser.add_argument(
        "--on-error",
        choices=("fail", "skip"),
        default=default,
        help=f"a bad file stops the command (fail) or is skipped, counted and listed at the end; the exit code is "
        f"then 1 (skip). Default {default}",
    )


def report_failures(report: LoadReport) -> int:
    """Print every failed file to stderr; the exit code (1 if any file failed)."""
    if not report.ok:
        print(report.summary(), file=sys.stderr)
    return 0 if report.ok else 1


def scene_row(scene: Scene, window: SampleWindow) -> dict:
    """Summary of one scene (the ``inspect`` row) for a sample window."""
    types = scene.tracks.agent_type
    row = {"kind": "scene", "scene_id": scene.scene_id, "source": scene.source, "agents": scene.num_agents}
    row.update({name: int((types == code).sum()) for name, code in _TYPES})
    row.update(
        steps=scene.num_steps,
        dt=float(scene.dt),
        lanes=scene.map.num_lanes,
        crosswalks=len(scene.map.crosswalks),
        lights=int((scene.traffic_lights != TrafficLight.UNKNOWN).any(axis=1).sum()),
        samples=int(len(sample_steps(scene, window))),
        too_short=scene.num_steps < window.num_steps,
        file=scene.source_file,
    )
    return row


def total_row(rows: list[dict], failed: int, unknown: int, window: SampleWindow) -> dict:
    total = {"kind": "total", "scenes": len(rows)}
    total.update({k: int(sum(r[k] for r in rows)) for k in _COUNTS})
    total.update(
        too_short=int(sum(r["too_short"] for r in rows)),
        without_samples=int(sum(r["samples"] == 0 for r in rows)),
        failed=failed,
        unknown_files=unknown,
        by_source={s: int(sum(r["source"] == s for r in rows)) for s in sorted({r["source"] for r in rows})},
        window={"history": window.history_steps, "future": window.future_steps, "stride": window.stride},
    )
    return total


_HEADER = (
    f"{'scene':<40} {'source':<12} {'veh':>5} {'ped':>5} {'bic':>5} {'steps':>6} {'dt':>5} "
    f"{'lanes':>6} {'xwalk':>6} {'lights':>6} {'samples':>8}"
)


def _format(row: dict) -> str:
    name = row.get("scene_id", f"TOTAL ({row.get('scenes')} scenes)")
    dt = f"{row['dt']:.3g}" if "dt" in row else ""
    return (
        f"{name[:40]:<40} {row.get('source', ''):<12} {row['vehicles']:>5} {row['pedestrians']:>5} "
        f"{row['bicycles']:>5} {row['steps']:>6} {dt:>5} {row['lanes']:>6} {row['crosswalks']:>6} "
        f"{row['lights']:>6} {row['samples']:>8}"
    )


def run(args: argparse.Namespace) -> int:
    window = SampleWindow(args.history_steps, args.future_steps, args.stride)
    report = LoadReport()
    rows = []
    if not args.json:
        print(_HEADER)
    from tqdm import tqdm

    scenes = tqdm(load_scenes(args.paths, args.on_error, report), desc="inspect", unit="scene", disable=None)
    for scene in scenes:  # a bar on stderr when it is a terminal
        row = scene_row(scene, window)
        rows.append(row)
        print(json.dumps(row) if args.json else _format(row), flush=True)
    total = total_row(rows, len(report.failed), len(report.unknown), window)
    if args.json:
        print(json.dumps(total))
    else:
        print(_format(total))
        print(
            f"window {window.history_steps}+{window.future_steps} (stride {window.stride}): "
            f"{total['samples']} samples from {total['scenes']} scenes; {total['too_short']} scene(s) too short "
            f"(< {window.num_steps} steps), {total['without_samples']} without a sample; "
            f"{len(report.failed)} failed to load; {total['unknown_files']} file(s) of no known format skipped"
        )
    return report_failures(report)
