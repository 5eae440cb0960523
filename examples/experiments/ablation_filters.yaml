# Filter combinations at two sizes (the paper's Fig. 7 bottom): D = displacement, T = TTC, C = comfort.
# 300 and 1K scenes: the sizes whose 54 cells fit a CPU session (see docs/RESULTS.md); add 10000 on a GPU.
# With a step-matched baseline (24 epochs: the optimiser steps of an N_s = 1 run; its 1K cells are beyond_paper's).
#   surround-aug experiment examples/experiments/ablation_filters.yaml --out runs/ablation_filters --jobs 2 \
#     --reuse runs/table1 runs/beyond_paper
name: ablation_filters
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
- {name: baseline_step_matched, augment: false, max_epochs: 24}
- {name: none, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: ''}
- {name: D, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: disp}
- {name: T, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: ttc}
- {name: C, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: comf}
- {name: DT, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc'}
- {name: DC, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,comf'}
- {name: TC, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'ttc,comf'}
- {name: DTC, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc,comf'}
