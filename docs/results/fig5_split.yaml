# The NGSIM scenario where the augmented planner (per-scene, seed 3) behaves differently from the baseline:
# the baseline stops (no progress, CLS-NR 0), the augmented planner drives through (CLS-NR 1). Used for Fig. 5.
scenarios:
- {scene_id: USA_Lanker-2_11_T-1, start_step: 20, type: unknown}
