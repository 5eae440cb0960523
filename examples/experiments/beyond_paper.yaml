# Beyond the paper: selection weights side by side with heading deviation (jerk, interaction exposure),
# and the adaptive policy (N_s from 1 to 2 where the expert's behaviour is rare). Per-scene, tau in the weight's units.
# A step-matched control: the baseline for 24 epochs takes as many optimiser steps as an N_s = 1 run takes in 12
# (originals + one augmented item per scene), so augmentation is compared with more training, not only with less.
#   surround-aug experiment examples/experiments/beyond_paper.yaml --out runs/beyond_paper --jobs 2 --reuse runs/table1
name: beyond_paper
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
- {name: baseline_step_matched, augment: false, max_epochs: 24}
- {name: heading_deviation, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc'}
- {name: jerk, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc', selection_weight: jerk}
- {name: interaction, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc', selection_weight: interaction}
- {name: adaptive, augment: true, policy: adaptive, n_s: 1, tau: 0.5, filters: 'disp,ttc', n_s_max: 2}
