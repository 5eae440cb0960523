# Baseline: PLUTO-like planner (cpu preset) on procedural scenes, no augmentation.
# surround-aug fit --config examples/configs/baseline.yaml
seed_everything: 0
trainer:
  max_epochs: 15
  accelerator: cpu
  devices: 1
  gradient_clip_val: 5.0
  log_every_n_steps: 10
  logger:
    - class_path: lightning.pytorch.loggers.TensorBoardLogger
      init_args: {save_dir: runs, name: baseline}
    - class_path: lightning.pytorch.loggers.CSVLogger
      init_args: {save_dir: runs/csv, name: baseline}
model:
  post_processing: true        # PLUTO's rule-based post-processing at test time
  preset: cpu
  lr: 1.0e-3
  weight_decay: 1.0e-4
  warmup_epochs: 1
  min_lr: 1.0e-6
data:
  cost_map_size: 100           # drivable-area SDF for the collision loss (100 m at 1 m)
  contrastive: true            # PLUTO's CIL (state-perturbation positive, causal negatives)
  source: procedural
  num_scenes: 60
  seed: 0
  history_steps: 21
  future_steps: 80
  stride: 10
  val_fraction: 0.15
  test_fraction: 0.15
  batch_size: 32
  num_workers: 1
  augment: false
  max_agents: 16
  max_polygons: 32
  points_per_polyline: 11
  ref_line_spacing: 2.0
  max_ref_points: 60
  max_ref_lines: 4
