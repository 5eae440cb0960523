#!/usr/bin/env bash
# surround-aug on a local nuPlan split, with nuplan-devkit's environment variables:
#
#   export NUPLAN_DATA_ROOT=~/nuplan/dataset           # holds nuplan-v1.1/splits/mini/*.db
#   export NUPLAN_MAPS_ROOT=~/nuplan/dataset/maps      # nuplan-maps-v1.0.json, <city>/<version>/map.gpkg
#   bash examples/nuplan_quickstart.sh                 # inspect, eligible pools, fit, closed-loop test
#
# Optional:
#   SPLIT       the training logs (default $NUPLAN_DATA_ROOT/nuplan-v1.1/splits/mini); the split is by log
#   FILTER      a nuPlan scenario-filter YAML (e.g. test14-hard's)
#   TEST_SPLIT  other logs for the closed loop (default: the test split of SPLIT's logs, never trained on)
#   OUT         the selection figures (default runs/nuplan_quickstart)
#   SMOKE=1     a tiny fit and a 3 s closed loop: what CI runs on two fixture logs
#               (tests/nuplan/test_nuplan_quickstart.py, with TEST_SPLIT set: two logs leave no test split)
# Training is examples/configs/nuplan_per_scene.yaml: PLUTO's preset, CIL, the per-scene augmentation (N_s = 1,
# tau = 0.5).
set -euo pipefail
: "${NUPLAN_DATA_ROOT:?set NUPLAN_DATA_ROOT to the nuPlan dataset folder (the one holding nuplan-v1.1)}"
export NUPLAN_MAPS_ROOT="${NUPLAN_MAPS_ROOT:-$NUPLAN_DATA_ROOT/maps}"
SPLIT="${SPLIT:-$NUPLAN_DATA_ROOT/nuplan-v1.1/splits/mini}"
TEST_ARGS=()
if [ -n "${TEST_SPLIT:-}" ]; then TEST_ARGS=(--data.test_source nuplan --data.test_paths "[$TEST_SPLIT]"); fi
OUT="${OUT:-runs/nuplan_quickstart}"
CONFIG="$(cd "$(dirname "$0")" && pwd)/configs/nuplan_per_scene.yaml"
FILTER_ARGS=()
if [ -n "${FILTER:-}" ]; then FILTER_ARGS=(--data.scenario_filter "$FILTER"); fi
FIT_ARGS=()
if [ "${SMOKE:-0}" = 1 ]; then  # two logs: one for training, one for validation
    SMALL=(--data.val_fraction 0.5 --data.test_fraction 0.0 --data.batch_size 4 --data.num_workers 0
           --trainer.enable_progress_bar false)
    FIT_ARGS=("${SMALL[@]}" --model.preset cpu --trainer.max_epochs 1 --trainer.limit_train_batches 2)
    TEST_ARGS+=("${SMALL[@]}" --model.closed_loop_horizon_s 3.0)
fi

echo "== the logs and their scenarios"
surround-aug inspect "$SPLIT"
echo "== the eligible surrounding vehicles (Eq. 1), their weights and what the filters keep (figures: $OUT)"
surround-aug stats "$SPLIT" --filters disp,ttc --out "$OUT"
echo "== fit (checkpoints under runs/nuplan_per_scene/)"
surround-aug fit --config "$CONFIG" --data.paths "[$SPLIT]" "${FILTER_ARGS[@]}" "${FIT_ARGS[@]}"
CKPT="$(ls -t runs/nuplan_per_scene/version_*/checkpoints/last.ckpt | head -n 1)"
echo "== closed-loop test of $CKPT on ${TEST_SPLIT:-the held-out logs of $SPLIT} (CLS-NR, nuPlan's metrics)"
surround-aug test --config "$CONFIG" --ckpt_path "$CKPT" --data.paths "[$SPLIT]" "${FILTER_ARGS[@]}" "${TEST_ARGS[@]}"
