"""wmr_pymoo: multi-objective trajectory planning of differential-drive mobile robots on pymoo."""
