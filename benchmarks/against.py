"""Any benchmark of this folder in this tree against other commits, side by side in one run.

    python benchmarks/against.py --rev 529b90b --runs 3 --key learned.full_part.wall_s -- \\
        benchmarks/closed_loop.py --policies learned --post-process --ratio-scenarios 0 --scenarios 280 --horizon 4

Each commit is checked out in a temporary git worktree; the benchmark command (after ``--``; its script path is
relative to the tree) runs in this tree and at each ``--rev`` in turn, ``--runs`` rounds with the order alternating
every round, so bursts of load on a shared machine hit all alike. Every run writes its own JSON (the benchmark's
``--out`` is set here) and ``--key`` (a dotted path into it) is read from each. Prints the medians and the ratio
of each commit's median to this tree's, and writes them with every run's value to ``--out`` (JSON). Paths in the
benchmark's arguments (a checkpoint, data) are resolved against this tree, so every tree reads the same files.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def _read_key(payload: dict, key: str) -> float:
    value = payload
    for part in key.split("."):
        if not isinstance(value, dict) or part not in value:
            raise KeyError(f"--key {key!r}: {part!r} is not in the benchmark's JSON (keys: {sorted(value)})")
        value = value[part]
    return float(value)


def _absolute(args: list[str]) -> list[str]:
    """The benchmark's arguments with every existing relative path made absolute (against this tree)."""
    out = []
    for arg in args:
        path = ROOT / arg
        out.append(str(path) if not arg.startswith("-") and not Path(arg).is_absolute() and path.exists() else arg)
    return out


def run_side_by_side(revs: list[str], command: list[str], key: str, runs: int) -> dict:
    """``{tree name: [value per run]}`` for this tree and every commit of ``revs``, rounds interleaved."""
    script, *args = command
    args = _absolute(args)
    trees = {"this tree": ROOT}
    values: dict[str, list[float]] = {"this tree": []}
    with tempfile.TemporaryDirectory() as tmp:
        for rev in revs:
            path = Path(tmp) / rev.replace("/", "_")
            subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "-q", "--detach", str(path), rev], check=True)
            trees[rev], values[rev] = path, []
        try:
            names = list(trees)
            for round_ in range(runs):
                for name in names if round_ % 2 == 0 else names[::-1]:
                    tree = trees[name]
                    out = Path(tmp) / f"run-{round_}-{len(values[name])}-{name.replace(' ', '_')}.json"
                    subprocess.run(
                        [sys.executable, str(tree / script), *args, "--out", str(out)],
                        check=True,
                        cwd=tree,
                        env={**os.environ, "PYTHONPATH": str(tree)},
                        stdout=subprocess.DEVNULL,
                    )
                    values[name].append(_read_key(json.loads(out.read_text()), key))
                    print(f"round {round_}: {name}: {values[name][-1]:.4g}", flush=True)
        finally:
            for rev in revs:
                subprocess.run(["git", "-C", str(ROOT), "worktree", "remove", "--force", str(trees[rev])], check=False)
    return values


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rev", action="append", required=True, help="a commit to time against (repeatable)")
    parser.add_argument("--runs", type=int, default=3, help="rounds (medians reported)")
    parser.add_argument("--key", required=True, help="dotted path of the timed value in the benchmark's JSON")
    parser.add_argument("--out", type=Path, default=None, help="JSON of the comparison (default: print only)")
    parser.add_argument("command", nargs=argparse.REMAINDER, help="-- benchmarks/SCRIPT.py [its arguments]")
    args = parser.parse_args(argv)
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("give the benchmark after --, e.g. -- benchmarks/closed_loop.py --scenarios 280")
    if args.runs < 1:
        parser.error(f"--runs must be >= 1, got {args.runs}")
    values = run_side_by_side(args.rev, command, args.key, args.runs)
    base = statistics.median(values["this tree"])
    result = {
        "command": command,
        "key": args.key,
        "runs": args.runs,
        "trees": {
            name: {"median": statistics.median(v), "values": v, "over_this_tree": statistics.median(v) / base}
            for name, v in values.items()
        },
    }
    for name, row in result["trees"].items():
        print(f"{name}: median {row['median']:.4g} ({row['over_this_tree']:.3f} x this tree)")
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        args.out.write_text(json.dumps(result, indent=2))
        print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
