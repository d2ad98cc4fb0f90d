"""Experiments made of many runs: the executor, the benchmark suite and the paper's reproduction."""
