"""Experiment grids: cells of (dataset, size, policy, filters, tau, N_s, seed) -> fit + closed-loop test."""
