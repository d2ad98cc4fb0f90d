"""DE mutation: each node's formula against the paper's, re-draws of out-of-bounds mutants only, and
the bounce-back fallback's exact values."""
import numpy as np
import pytest

from wmr_pymoo.operators.mutation import DEFAULT_VARIANTS, bounce_back, de_mutation, generate_mutants, variant_code
from wmr_pymoo.operators.selection import constrained_first_front

COL_I, COL_R1, COL_R2, COL_R3, COL_R4, COL_R5, COL_B1, COL_B2 = range(8)

N_RANDOM = {"rand/1": 3, "rand/2": 5, "current-to-best/1": 3, "rand-to-best/1": 3, "tsde": 3}


@pytest.mark.parametrize("variant", DEFAULT_VARIANTS)
def test_each_node_mutation_formula(hand_population, expected_mutant, variant):
    X, F, CV = hand_population
    pool = constrained_first_front(F, CV)
    rng = np.random.default_rng(7)
    K, F_ = 0.37, 0.81
    targets = np.arange(len(X))
    codes = np.full(len(X), variant_code(variant))
    res = generate_mutants(X, targets, codes, pool, K, F_, None, None, 0, rng)
    assert np.all(res.n_draws == 1) and not res.fallback.any()
    for t in targets:
        s = res.S[t]
        assert s[COL_I] == t
        r = s[1 : 1 + N_RANDOM[variant]]
        assert len(set(r)) == len(r) and t not in r  # distinct and != i
        assert s[COL_B1] in pool and s[COL_B2] in pool and s[COL_B1] != s[COL_B2]
        np.testing.assert_allclose(res.mutant[t], expected_mutant(variant, X, s, K, F_),
                                   rtol=0, atol=1e-14)


def _box_population():
    rng = np.random.default_rng(99)
    X = rng.random((20, 3))
    return X, np.zeros(3), np.ones(3)


def test_out_of_bounds_mutants_are_redrawn_and_only_those():
    """Same seed with max_retries = 0 and = 8: the first draw consumes the same random
    numbers, so mutants in bounds at the first draw must be identical (never re-drawn),
    the others re-drawn; with K, F = 0.9 about half the mutants leave [0, 1]^3."""
    X, xl, xu = _box_population()
    targets = np.arange(20)
    codes = np.repeat(np.arange(5), 4)
    pool = np.array([0, 1, 2])
    r0 = generate_mutants(X, targets, codes, pool, 0.9, 0.9, xl, xu, 0, np.random.default_rng(5))
    r8 = generate_mutants(X, targets, codes, pool, 0.9, 0.9, xl, xu, 8, np.random.default_rng(5))
    first_ok = ~r0.fallback
    assert 3 <= first_ok.sum() <= 17  # the test population really exercises both cases
    np.testing.assert_array_equal(r8.S[first_ok], r0.S[first_ok])
    np.testing.assert_array_equal(r8.mutant[first_ok], r0.mutant[first_ok])
    assert np.all(r8.n_draws[first_ok] == 1)
    assert np.all(r8.n_draws[~first_ok] >= 2)
    assert np.all((r8.mutant >= xl) & (r8.mutant <= xu))
    # re-drawn mutants that succeeded are plain formula values of their last draw
    ok = ~r8.fallback
    raw, _ = de_mutation(X, r8.S, codes, 0.9, 0.9)
    np.testing.assert_array_equal(r8.mutant[ok], raw[ok])


def test_fallback_bounce_back_between_base_and_violated_bound():
    X, xl, xu = _box_population()
    targets = np.arange(20)
    codes = np.repeat(np.arange(5), 4)
    res = generate_mutants(X, targets, codes, np.array([0, 1]), 0.9, 0.9, xl, xu, 0,
                           np.random.default_rng(11))
    raw, base = de_mutation(X, res.S, codes, 0.9, 0.9)
    fb = res.fallback
    assert fb.any()
    M, R, B = res.mutant[fb], raw[fb], base[fb]
    inside = (R >= xl) & (R <= xu)
    np.testing.assert_array_equal(M[inside], R[inside])  # untouched variables
    lo, hi = R < xl, R > xu
    assert np.all((M[lo] >= 0) & (M[lo] <= B[lo]))
    assert np.all((M[hi] <= 1) & (M[hi] >= B[hi]))
    # not clipped to the bound: u ~ U[0,1) makes an exact bound value a measure-zero event
    assert np.all(M[lo] > 0) and np.all(M[hi] < 1)


def test_bounce_back_exact_values():
    mutant = np.array([[-0.5, 0.5, 1.7], [0.2, 2.0, -3.0]])
    base = np.array([[0.4, 0.1, 0.6], [0.3, 0.9, 0.2]])
    xl, xu = np.zeros(3), np.ones(3)
    rng = np.random.default_rng(4)
    u = np.random.default_rng(4).random(mutant.shape)  # documented: one u per entry
    out = bounce_back(mutant, base, xl, xu, rng)
    exp = mutant.copy()
    exp[0, 0] = 0 + u[0, 0] * (0.4 - 0)
    exp[0, 2] = 1 - u[0, 2] * (1 - 0.6)
    exp[1, 1] = 1 - u[1, 1] * (1 - 0.9)
    exp[1, 2] = 0 + u[1, 2] * (0.2 - 0)
    np.testing.assert_allclose(out, exp, rtol=0, atol=1e-15)
