# A planner that drives (issue: PLUTO's training and inference): the baseline (no surrounding-vehicle
# augmentation) with PLUTO's setup at 1K / 3K / 10K, 3 seeds, against the old setup, and one ablation per change
# at 1K, each switching one change off. Closed loop on the Table I hard split with post-processing (the default);
# every post-processing cell also drives its checkpoint with pure learning (report rows `<variant> (pure
# learning)`: the same training runs, so no variant of its own). Open loop reports top-1 ADE / FDE beside minADE.
# The primary comparison (declared before running): `baseline` CLS-NR at 1K < 3K < 10K (seed means); every
# other variant is exploratory. Resumable across sessions: finished cells are archived in docs/results/planner/
# (the first attempt, before the zero-initialised heads, in docs/results/planner_v1/; not reusable here)
#   surround-aug experiment examples/experiments/planner.yaml --out runs/planner --jobs 2 --reuse docs/results/planner
#   surround-aug report runs/planner
name: planner
test_set:
  generate: {n: 300, seed: 100000, duration: 17.5}
  curate: {per_type_max: 30, keep: 20, horizon: 15}
defaults: {contrastive: true, cost_map_size: 100, post_processing: true, zero_init_heads: true, source: procedural,
  preset: cpu, max_epochs: 12, warmup_epochs: 1, stride: 100, val_fraction: 0.1, test_fraction: 0.0, batch_size: 32,
  num_workers: 1, max_agents: 16, max_polygons: 32, points_per_polyline: 11, ref_line_spacing: 2.0,
  max_ref_points: 60, max_ref_lines: 4, closed_loop_horizon_s: 15.0, test_batch_size: 16, augment: false}
axes:
  size: [1000, 3000, 10000]
  seed: [0, 1, 2]
variants:
- {name: baseline}
# the setup every result before this grid used (main d64a4cf): no CIL, no state dropout, no collision loss,
# argmax inference, reference lines from every successor, no red-light cut of the target, random-init heads
- {name: old_setup, contrastive: false, state_dropout: 0.0, collision_weight: 0.0, cost_map_size: 0,
   zero_init_heads: false, post_processing: false, ref_line_mode: successors, mask_red_light_future: false, only: {size: [1000, 3000, 10000]}}
# one change off at a time, at 1K
- {name: no_cil, contrastive: false, only: {size: [1000]}}
- {name: in_batch_negatives, contrastive_negatives: in_batch, only: {size: [1000]}}
# (at 1K it drove better on every seed, +21.7 CLS-NR: measured at 3K and 10K too before any preset changes)
- {name: no_state_dropout, state_dropout: 0.0, only: {size: [1000, 3000, 10000]}}
- {name: no_collision_loss, collision_weight: 0.0, cost_map_size: 0, only: {size: [1000]}}
- {name: successor_ref_lines, ref_line_mode: successors, only: {size: [1000]}}
- {name: no_red_light_cut, mask_red_light_future: false, only: {size: [1000]}}
- {name: random_init_heads, zero_init_heads: false, only: {size: [1000]}}
# exploratory (not PLUTO, options of the cpu preset; docs/planner.md "Comfort"): spline plans, a speed prior
- {name: spline_knots, trajectory_knots: 16, only: {size: [1000]}}
# (at 1K: comfort 93.9 with state dropout on; measured at 3K and 10K as the candidate that keeps PLUTO's dropout)
- {name: speed_prior, speed_prior: true, only: {size: [1000, 3000, 10000]}}
