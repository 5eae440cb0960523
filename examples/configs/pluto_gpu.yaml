# The paper-size PLUTO-like planner (pluto preset, ~4 M parameters) on one GPU with bf16 autocast,
# PLUTO's schedule (25 epochs, 3 warm-up) and feature sizes (48 agents, 120 m map radius, 12 modes).
# surround-aug fit --config examples/configs/pluto_gpu.yaml   (add --data.augment true for the augmented run)
seed_everything: 0
trainer:
  max_epochs: 25
  accelerator: gpu
  devices: 1
  precision: bf16-mixed
  gradient_clip_val: 5.0
  log_every_n_steps: 50
  logger:
    - class_path: lightning.pytorch.loggers.TensorBoardLogger
      init_args: {save_dir: runs, name: pluto_gpu}
    - class_path: lightning.pytorch.loggers.CSVLogger
      init_args: {save_dir: runs/csv, name: pluto_gpu}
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
  source: procedural
  num_scenes: 2000
  seed: 0
  history_steps: 21
  future_steps: 80
  stride: 5
  val_fraction: 0.1
  test_fraction: 0.1
  batch_size: 32
  num_workers: 8
  augment: false
  max_agents: 48
  map_radius: 120.0
  ref_line_length: 120.0
