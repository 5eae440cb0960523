"""Subcommands of `surround-aug` that need the planners package."""
