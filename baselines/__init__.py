"""Baseline policies re-implemented for comparison with the reference ones."""
