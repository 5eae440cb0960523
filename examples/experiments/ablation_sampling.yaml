# Per-scene against per-ego sampling (the paper's Fig. 7 top), tau = 0.5, N_s = 1, N_e = number of expert samples.
#   surround-aug experiment examples/experiments/ablation_sampling.yaml --out runs/ablation_sampling --jobs 2 --reuse runs/table1
name: ablation_sampling
# The closed-loop test set: the shipped Test14-hard-like split (docs/procedural.md; its own 260 scenes are
# generated from its meta.generator).
test_set: {split: ../splits/procedural_hard.yaml}
defaults: {contrastive: true, cost_map_size: 100, post_processing: true, source: procedural, preset: cpu, max_epochs: 12, warmup_epochs: 1, stride: 100, val_fraction: 0.1, test_fraction: 0.0,
  batch_size: 32, num_workers: 1, max_agents: 16, max_polygons: 32, points_per_polyline: 11, ref_line_spacing: 2.0, max_ref_points: 60,
  max_ref_lines: 4, closed_loop_horizon_s: 15.0, test_batch_size: 16}
axes:
  size: [1000]
  seed: [0, 1, 2]
variants:
- {name: baseline, augment: false}
- {name: per_scene, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: ''}
- {name: per_ego, augment: true, policy: per_ego, n_s: 1, tau: 0.5, filters: ''}
