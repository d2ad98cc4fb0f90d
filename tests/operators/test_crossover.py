"""Binomial crossover: exact values from the documented draw order, and the gene statistics."""
import numpy as np

from wmr_pymoo.operators.crossover import binomial_crossover


def test_binomial_crossover_exact_and_statistics():
    rng = np.random.default_rng(8)
    target = np.zeros((6, 5))
    mutant = np.ones((6, 5))
    # independent reconstruction from the documented draw order
    ref = np.random.default_rng(8)
    u = ref.random((6, 5))
    j = ref.integers(0, 5, 6)
    exp = (u <= 0.5).astype(float)
    exp[np.arange(6), j] = 1.0
    trial, mask = binomial_crossover(target, mutant, 0.5, rng)
    np.testing.assert_array_equal(trial, exp)
    np.testing.assert_array_equal(mask, exp.astype(bool))

    # CR = 0: exactly the j_rand gene from the mutant; CR = 1: all of them
    t0, _ = binomial_crossover(np.zeros((100, 7)), np.ones((100, 7)), 0.0, rng)
    assert np.all(t0.sum(axis=1) == 1)
    t1, _ = binomial_crossover(np.zeros((100, 7)), np.ones((100, 7)), 1.0, rng)
    assert np.all(t1 == 1)

    # P(gene from mutant) = 1/n + (1 - 1/n) CR; n = 30, CR = 0.3 -> 0.3233;
    # 6e5 genes (rows independent) -> sd 6e-4, tolerance 4e-3 > 6 sd
    t, _ = binomial_crossover(np.zeros((20000, 30)), np.ones((20000, 30)), 0.3, rng)
    assert abs(t.mean() - (1 / 30 + (29 / 30) * 0.3)) < 4e-3
    assert np.all(t.sum(axis=1) >= 1)
