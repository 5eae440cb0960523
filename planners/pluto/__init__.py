"""PLUTO-like planner: model, losses, contrastive augmentations, LightningModule."""
