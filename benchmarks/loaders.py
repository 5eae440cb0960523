"""Loader speed: CommonRoad XML (.xml.gz) parse vs reading the same scene from the ``.scene.npz`` cache.

Side by side in one run, per file: median seconds of each over ``--repeats`` and the ratio.

    python benchmarks/loaders.py [--data ../shared/data/commonroad_ngsim] [--files 16] [--repeats 3]
"""

from __future__ import annotations

import argparse
import json
import statistics
import tempfile
import time
from pathlib import Path

from surround_aug.io.commonroad import load_commonroad
from surround_aug.io.scene_cache import read_scene, write_scene

ROOT = Path(__file__).resolve().parents[1]


def _median_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--data", type=Path, default=ROOT / ".." / "shared" / "data" / "commonroad_ngsim")
    parser.add_argument("--files", type=int, default=16, help="number of files (largest first)")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--out", type=Path, default=ROOT / "benchmarks" / "results" / "loaders.json")
    args = parser.parse_args(argv)
    files = sorted(args.data.rglob("*.xml.gz"), key=lambda p: -p.stat().st_size)[: args.files]
    if not files:
        raise SystemExit(f"no .xml.gz files under {args.data}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        for f in files:
            scene = load_commonroad(f)
            cached = write_scene(scene, Path(tmp))
            xml_s = _median_time(lambda f=f: load_commonroad(f), args.repeats)
            npz_s = _median_time(lambda c=cached: read_scene(c), args.repeats)
            rows.append(
                {
                    "file": f.name,
                    "agents": scene.num_agents,
                    "steps": scene.num_steps,
                    "lanes": scene.map.num_lanes,
                    "xml_s": xml_s,
                    "cache_s": npz_s,
                    "ratio": xml_s / npz_s,
                    "cache_bytes": cached.stat().st_size,
                }
            )
    xml_med = statistics.median(r["xml_s"] for r in rows)
    npz_med = statistics.median(r["cache_s"] for r in rows)
    ratio_med = statistics.median(r["ratio"] for r in rows)
    summary = {
        "files": len(rows),
        "repeats": args.repeats,
        "xml_median_s": xml_med,
        "cache_median_s": npz_med,
        "median_ratio": ratio_med,
        "rows": rows,
    }
    print(f"{len(rows)} CommonRoad files (largest first), median of {args.repeats}:")
    print(f"  XML parse  median {xml_med * 1e3:8.1f} ms/scene")
    print(f"  npz cache  median {npz_med * 1e3:8.1f} ms/scene")
    print(f"  ratio (XML / cache), median over files: {ratio_med:.1f}x")
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(summary, indent=1))
    print(f"wrote {args.out}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
