# The main job on the embedded default data, small enough for a laptop CPU (about 10-15 min on 2 cores):
# train a baseline and a surround-aug planner (per-scene N_s = 1, tau = 0.5, +Disp+TTC) on the same
# procedural scenes, test both in closed loop on a hard split of held-out scenes, and compare.
#   surround-aug experiment examples/experiments/quickstart.yaml --out runs/quickstart && surround-aug report runs/quickstart
name: quickstart
test_set:
  generate: {n: 60, seed: 100000, duration: 17.5}
  curate: {per_type_max: 8, keep: 4, horizon: 15}
defaults: &defaults
  contrastive: true       # PLUTO's training (CIL, state dropout 0.75, collision loss) and inference
  cost_map_size: 100
  post_processing: true
  source: procedural
  preset: cpu
  max_epochs: 15
  warmup_epochs: 1
  stride: 100            # one sample (scenario) per 12 s scene, at its 2 s mark
  val_fraction: 0.1
  test_fraction: 0.0
  batch_size: 32
  num_workers: 1
  max_agents: 16
  max_polygons: 32
  points_per_polyline: 11
  ref_line_spacing: 2.0
  max_ref_points: 60
  max_ref_lines: 4
  closed_loop_horizon_s: 15.0
  test_batch_size: 16
axes:
  size: [300]
  seed: [0]
variants:
  - {name: baseline, augment: false}
  - {name: per_scene_disp_ttc, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: "disp,ttc"}
