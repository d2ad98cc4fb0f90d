"""Optimization algorithms that plug into pymoo."""
