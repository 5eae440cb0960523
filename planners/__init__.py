"""Planners, features, simulator and Lightning glue built on :mod:`surround_aug`."""
