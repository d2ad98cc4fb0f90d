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


def test_bounce_back_is_pymoos_formula_with_other_draws():
    # pymoo.operators.crossover.dex.bounce_back applies the same formula; it is not reused because it
    # draws other numbers (one per violating entry) and keeps a base outside the bounds unclipped
    from pymoo.operators.crossover import dex

    class Half:  # every uniform number is 0.5: both become pymoo's "midway" repair
        def random(self, size=None):
            return np.full(size, 0.5)

    xl, xu = np.zeros(3), np.ones(3)
    mutant = np.array([[-0.4, 0.5, 1.6], [0.2, 1.2, -0.1]])
    base = np.array([[0.2, 0.5, 0.6], [0.8, 0.4, 0.3]])
    ours = bounce_back(mutant, base, xl, xu, Half())
    np.testing.assert_array_equal(ours, dex.bounce_back(mutant.copy(), base, xl, xu, random_state=Half()))
    np.testing.assert_array_equal(ours, dex.midway(mutant.copy(), base, xl, xu))
    np.testing.assert_allclose(ours, [[0.1, 0.5, 0.8], [0.2, 0.7, 0.15]])  # halfway between bound and base
    a, b = np.random.default_rng(0), np.random.default_rng(0)
    bounce_back(mutant, base, xl, xu, a)
    dex.bounce_back(mutant.copy(), base, xl, xu, random_state=b)
    assert a.random() != b.random()  # 6 numbers drawn against 4: the streams part
    outside = np.array([[-3.0, 0.5, -3.0], [0.5, 0.5, 0.5]])  # a base outside [xl, xu]
    np.testing.assert_allclose(bounce_back(mutant, outside, xl, xu, Half())[0], [0.0, 0.5, 0.5])  # base clipped to 0
    np.testing.assert_allclose(dex.bounce_back(mutant.copy(), outside, xl, xu, random_state=Half())[0],
                               [-1.5, 0.5, -1.0])  # 0 + 0.5 (-3 - 0) and 1 - 0.5 (1 + 3): outside


def _population(X, F=None, CV=None):
    from pymoo.core.population import Population
    pop = Population.new(X=X)
    if F is not None:
        pop.set("F", F, "CV", CV.reshape(-1, 1))
    return pop


def _box_problem(n_var, low, high):
    from pymoo.core.problem import Problem
    return Problem(n_var=n_var, n_obj=2, xl=low, xu=high)


@pytest.mark.parametrize("variant", DEFAULT_VARIANTS)
def test_de_mutation_operator_makes_each_noisy_vector_by_the_papers_formula(hand_population, expected_mutant, variant):
    # brute force: every noisy vector equals the node formula for some distinct r's other than its
    # target and best's from the first front {0, 3, 7}, with K = F = 0.5 (a fixed F_range)
    import itertools

    from wmr_pymoo.operators.mutation import DEMutation
    X, F, CV = hand_population
    pool = [0, 3, 7]
    problem = _box_problem(4, -10.0, 10.0)  # wide bounds: no re-draw, no fallback
    pop = _population(X, F, CV)
    M = DEMutation(variant, F_range=(0.5, 0.5)).do(problem, pop, random_state=np.random.default_rng(3)).get("X")
    assert M.shape == X.shape and np.array_equal(pop.get("X"), X)  # the targets are left as they are
    k = N_RANDOM[variant]
    for t in range(len(X)):
        others = [j for j in range(len(X)) if j != t]
        R = np.array(list(itertools.permutations(others, k)))
        B = np.array(list(itertools.permutations(pool, 2)))
        r = np.repeat(R, len(B), axis=0)
        b = np.tile(B, (len(R), 1))
        cols = [np.full(len(r), t)] + [r[:, c] for c in range(k)] + [r[:, 0]] * (5 - k) + [b[:, 0], b[:, 1]]
        candidates = expected_mutant(variant, X, cols, 0.5, 0.5)
        assert np.abs(candidates - M[t]).max(axis=1).min() < 1e-12, (variant, t)


def test_de_mutation_operator_keeps_bounds_and_works_on_an_unevaluated_population():
    from wmr_pymoo.operators.mutation import DEMutation
    X = np.random.default_rng(5).random((10, 3))
    problem = _box_problem(3, 0.0, 1.0)
    rng = np.random.default_rng(1)
    M = DEMutation("current-to-best/1", F_range=(0.9, 0.9)).do(problem, _population(X), random_state=rng).get("X")
    assert np.all((M >= 0.0) & (M <= 1.0)) and not np.array_equal(M, X)
    with pytest.raises(ValueError, match="needs a population of at least 6, got 4"):
        DEMutation("rand/2").do(problem, _population(X[:4]), random_state=rng)
    with pytest.raises(ValueError, match="unknown DE variant 'best/1'"):
        DEMutation("best/1")
    with pytest.raises(ValueError, match="F_range=\\(0.9, 0.1\\)"):
        DEMutation(F_range=(0.9, 0.1))
