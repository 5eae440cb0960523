"""Scenario types (tagger) and benchmark splits (the hard split)."""
