"""Analyses over built designs: print estimates, metrics, diffs."""
