# per_scene_disp_ttc plus PLUTO's drivable-area (ESDF) auxiliary loss on 100 x 100 px cost maps at 1 m.
# surround-aug fit --config examples/configs/per_scene_disp_ttc_collision.yaml
seed_everything: 0
trainer:
  max_epochs: 15
  accelerator: cpu
  devices: 1
  gradient_clip_val: 5.0
  log_every_n_steps: 10
  logger:
    - class_path: lightning.pytorch.loggers.TensorBoardLogger
      init_args: {save_dir: runs, name: per_scene_disp_ttc_collision}
    - class_path: lightning.pytorch.loggers.CSVLogger
      init_args: {save_dir: runs/csv, name: per_scene_disp_ttc_collision}
model:
  post_processing: true        # PLUTO's rule-based post-processing at test time
  preset: cpu
  lr: 1.0e-3
  weight_decay: 1.0e-4
  warmup_epochs: 1
  min_lr: 1.0e-6
  collision_weight: 1.0
data:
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
  augment: true
  policy: per_scene
  n_s: 1
  tau: 0.5
  filters: disp,ttc
  d_min: 3.0
  k_ttc: 0
  max_agents: 16
  max_polygons: 32
  points_per_polyline: 11
  ref_line_spacing: 2.0
  max_ref_points: 60
  max_ref_lines: 4
  cost_map_size: 100
  cost_map_resolution: 1.0
