# nuPlan with the per-scene surrounding-vehicle augmentation (N_s = 1, tau = 0.5), PLUTO's feature sizes.
# Edit the paths: the .db logs (files or folders) of nuPlan v1.1; the maps are found in the `maps` folder
# above them (nuPlan's layout: <dataset>/maps beside <dataset>/nuplan-v1.1). Scenarios: every tagged frame,
# one per type every 15 s (surround_aug.io.nuplan.DEFAULT_FILTER), 18 s each ([tag - 3 s, tag + 15 s]).
#   surround-aug fit  --config examples/configs/nuplan_per_scene.yaml
#   surround-aug test --config examples/configs/nuplan_per_scene.yaml --ckpt_path runs/nuplan_per_scene/version_0/checkpoints/last.ckpt
seed_everything: 0
trainer:
  max_epochs: 25
  accelerator: auto
  devices: 1
  gradient_clip_val: 5.0
  log_every_n_steps: 50
  logger:
    - class_path: lightning.pytorch.loggers.TensorBoardLogger
      init_args: {save_dir: runs, name: nuplan_per_scene}
    - class_path: lightning.pytorch.loggers.CSVLogger
      init_args: {save_dir: runs/csv, name: nuplan_per_scene}
model:
  post_processing: true        # PLUTO's rule-based post-processing at test time
  preset: pluto
  lr: 1.0e-3
  weight_decay: 1.0e-4
  warmup_epochs: 3
  min_lr: 1.0e-6
data:
  cost_map_size: 100           # drivable-area SDF for the collision loss (100 m at 1 m)
  contrastive: true            # PLUTO's CIL (state-perturbation positive, causal negatives)
  source: nuplan
  paths:
    - /path/to/nuplan/dataset/nuplan-v1.1/splits/mini
  seed: 0
  history_steps: 21
  future_steps: 80
  stride: 10
  val_fraction: 0.1
  test_fraction: 0.1
  batch_size: 32
  num_workers: 8
  augment: true
  policy: per_scene
  n_s: 1
  tau: 0.5
  filters: ''
  max_agents: 48
  map_radius: 120.0
  ref_line_length: 120.0
