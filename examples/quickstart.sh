#!/usr/bin/env bash
# The main job on the embedded default data, from a clean clone:
#   1. a virtual environment with the CPU torch 2.13.0 and the package (.venv);
#   2. procedural traffic (the embedded default data): training scenes and a held-out hard split;
#   3. a baseline and a surround-aug PLUTO-like planner (per-scene N_s = 1, tau = 0.5, +Disp+TTC)
#      trained on the same scenes, both tested in the batched closed-loop simulator;
#   4. the Table I comparison (CLS-NR, collisions, TTC, drivable, comfort, progress).
# Usage: bash examples/quickstart.sh [OUT_DIR]     (default runs/quickstart; rerunning resumes)
set -euo pipefail
cd "$(dirname "$0")/.."
out="${1:-runs/quickstart}"
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
. .venv/bin/activate
pip install -q torch==2.13.0  # first: the CPU build on disk (the package's torch>=2.1 then installs nothing more)
pip install -q -e '.[dev]'
surround-aug experiment examples/experiments/quickstart.yaml --out "$out"
surround-aug report "$out"
