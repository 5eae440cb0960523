# Reference planners through the closed-loop test loop (no checkpoint): PDM-Closed on held-out procedural
# scenes (another seed than training), 15 s horizon clipped to each log (procedural logs: 10 s from 2 s).
# surround-aug test --config examples/configs/closed_loop_pdm.yaml
# surround-aug test --config examples/configs/closed_loop_pdm.yaml --model LogReplayPlanner --render 4
# Hard split instead: curate-hard ... --out split.yaml, then --data.test_split split.yaml --data.test_source
# commonroad --data.test_paths '[../shared/data/commonroad_ngsim]'
# The shipped Test14-hard-like split (70.98 CLS-NR, docs/procedural.md):
#   --data.test_source split --data.test_split examples/splits/procedural_hard.yaml
seed_everything: 0
trainer:
  accelerator: cpu
  devices: 1
  logger:
    - class_path: lightning.pytorch.loggers.CSVLogger
      init_args: {save_dir: runs/csv, name: closed_loop_pdm}
model:
  class_path: planners.closed_loop.planners.PDMClosedPlanner   # or LogReplayPlanner, ConstantVelocityPlanner
  init_args:
    closed_loop_horizon_s: 15.0
    replan_interval_steps: 1
    render: 0
data:
  source: procedural
  test_source: procedural
  test_num_scenes: 20
  test_seed: 1
  test_batch_size: 20
