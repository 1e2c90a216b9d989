"""Plotting: shared helpers in common, one module per paper."""
