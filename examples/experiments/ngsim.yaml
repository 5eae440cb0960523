# Real data: the 56 NGSIM scenes (CommonRoad), split by scene, windows sized to these short recordings (2 s + 3 s;
# closed loop 5 s). Baseline against augmented (no filter; +Disp+TTC) and a step-matched baseline, 5 seeds. The
# paper's central claim on real human driving.
# Paths are relative to the repo root (CI and developers have the data at ../shared/data).
#   surround-aug experiment examples/experiments/ngsim.yaml --out runs/ngsim && surround-aug report runs/ngsim
name: ngsim
defaults:
  contrastive: true       # PLUTO's training (CIL, state dropout 0.75, collision loss) and inference
  cost_map_size: 100
  post_processing: true
  source: commonroad
  preset: cpu
  max_epochs: 15
  warmup_epochs: 2
  stride: 5
  val_fraction: 0.15
  test_fraction: 0.2
  batch_size: 32
  num_workers: 1
  max_agents: 16
  max_polygons: 32
  points_per_polyline: 11
  ref_line_spacing: 2.0
  max_ref_points: 60
  max_ref_lines: 4
  closed_loop_horizon_s: 5.0
  test_batch_size: 16
  paths: [../shared/data/commonroad_ngsim]
  history_steps: 21
  future_steps: 30
  ref_line_length: 60.0
axes:
  seed: [0, 1, 2, 3, 4]
variants:
- {name: baseline, augment: false}
# The step-matched control: 30 epochs of the 268 originals = the optimiser steps of 15 augmented epochs (536 items).
- {name: baseline_step_matched, augment: false, max_epochs: 30}
- {name: per_scene, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: ''}
- {name: per_scene_disp_ttc, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc'}
