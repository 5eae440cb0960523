# Paper Table I on procedural data: dataset size x {baseline, per-scene no filter (N_s = 1, tau = 0.5),
# +Disp, +Disp+TTC, +Disp+TTC+Comfort}, 3 seeds, closed-loop on a hard split of held-out scenes.
# Per cell on 1 CPU thread, two cells at a time (docs/RESULTS.md, medians): 300 1.5 / 1.8 min, 1K 2.4 / 4.3 min,
# 3K 8 / 13 min, 10K 21 / 42 min (baseline / augmented).
# The 1K row (15 cells, --jobs 2 on 2 cores) takes ~30 min; the 300 row is shared with ablation_filters.yaml (--reuse).
# A step-matched control (not in the paper): the baseline for 24 epochs takes as many optimiser steps as an N_s = 1
# run takes in 12; its 300 and 1K cells are ablation_filters' and beyond_paper's (--reuse copies them).
#   surround-aug experiment examples/experiments/table1.yaml --out runs/table1 --jobs 2 \
#     --reuse runs/ablation_filters runs/beyond_paper
#   surround-aug report runs/table1
name: table1
# The closed-loop test set: the shipped Test14-hard-like split (docs/procedural.md; its own 260 scenes are
# generated from its meta.generator). Timings above were measured on the earlier 38-scenario split.
test_set: {split: ../splits/procedural_hard.yaml}
defaults: {contrastive: true, cost_map_size: 100, post_processing: true, source: procedural, preset: cpu, max_epochs: 12, warmup_epochs: 1, stride: 100, val_fraction: 0.1, test_fraction: 0.0,
  batch_size: 32, num_workers: 1, max_agents: 16, max_polygons: 32, points_per_polyline: 11, ref_line_spacing: 2.0, max_ref_points: 60,
  max_ref_lines: 4, closed_loop_horizon_s: 15.0, test_batch_size: 16}
axes:
  size: [300, 1000, 3000, 10000]
  seed: [0, 1, 2]
variants:
- {name: baseline, augment: false}
- {name: baseline_step_matched, augment: false, max_epochs: 24}
- {name: per_scene, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: ''}
- {name: per_scene_disp, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: disp}
- {name: per_scene_disp_ttc, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc'}
- {name: per_scene_disp_ttc_comf, augment: true, policy: per_scene, n_s: 1, tau: 0.5, filters: 'disp,ttc,comf'}
