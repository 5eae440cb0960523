# Ablations of the paper's Fig. 4.2-4.3: N_s in {1, 2} and tau in {0.1, 0.5, inf} (uniform), per-scene, no filter.
#   surround-aug experiment examples/experiments/ablation_ns_tau.yaml --out runs/ablation_ns_tau --jobs 2 \
#     --reuse runs/table1 runs/ablation_filters
# At 300 and 1K scenes, to test the paper's "tau matters most at low data".
# A step-matched control for N_s = 2 (not in the paper): an N_s = 2 epoch holds three times the baseline's items,
# so the baseline for 36 epochs takes the optimiser steps of an N_s = 2 run's 12.
name: ablation_ns_tau
# The closed-loop test set: the shipped Test14-hard-like split (docs/procedural.md; its own 260 scenes are
# generated from its meta.generator).
test_set: {split: ../splits/procedural_hard.yaml}
defaults: {contrastive: true, cost_map_size: 100, post_processing: true, source: procedural, preset: cpu, max_epochs: 12, warmup_epochs: 1, stride: 100, val_fraction: 0.1, test_fraction: 0.0,
  batch_size: 32, num_workers: 1, max_agents: 16, max_polygons: 32, points_per_polyline: 11, ref_line_spacing: 2.0, max_ref_points: 60,
  max_ref_lines: 4, closed_loop_horizon_s: 15.0, test_batch_size: 16}
axes:
  size: [300, 1000]
  seed: [0, 1, 2]
variants:
- {name: baseline, augment: false}
- {name: baseline_step_matched_ns2, augment: false, max_epochs: 36}
- {name: ns1_tau0.5, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: ''}
- {name: ns2_tau0.5, augment: true, policy: per_scene, n_s: 2, tau: 0.5, filters: ''}
- {name: ns1_tau0.1, augment: true, policy: per_scene, n_s: 1, tau: 0.1, filters: ''}
- {name: ns1_tauinf, augment: true, policy: per_scene, n_s: 1, tau: inf, filters: ''}
