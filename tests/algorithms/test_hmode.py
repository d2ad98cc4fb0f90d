"""Tests of HMODE (wmr_pymoo.algorithms.hmode).

Kernel tests use hand-built populations and a fixed numpy Generator and compute the
expected vectors independently from the paper's formulas (Appendix, step 4c/4e).
Algorithm tests check pymoo integration (survival, termination, callbacks, history,
checkpointing), reproducibility and quality on ZDT1-3 (hypervolume) and on BNH, SRN
and MW1 (feasibility and IGD+); the thresholds are justified next to each test and
the measured values are recorded in docs/hmode.md.
"""

import copy
import pickle

import numpy as np
import pytest
from pymoo.algorithms.moo.nsga2 import NSGA2
from pymoo.core.callback import Callback
from pymoo.indicators.hv import HV
from pymoo.indicators.igd_plus import IGDPlus
from pymoo.optimize import minimize
from pymoo.problems import get_problem

from wmr_pymoo.algorithms import HMODE, PAPER_N_GEN, hmode_paper
from wmr_pymoo.algorithms.hmode import (
    DEFAULT_VARIANTS,
    assign_nodes,
    binomial_crossover,
    bounce_back,
    constrained_first_front,
    de_mutation,
    draw_best_indices,
    draw_distinct_indices,
    generate_mutants,
    hmode_trials,
    variant_code,
)

COL_I, COL_R1, COL_R2, COL_R3, COL_R4, COL_R5, COL_B1, COL_B2 = range(8)


def expected_mutant(variant, X, s, K, F):
    """The paper's node formulas, written out independently of the implementation."""
    i, r1, r2, r3, r4, r5, b1, b2 = s
    if variant == "rand/1":
        return X[r1] + F * (X[r2] - X[r3])
    if variant == "rand/2":
        return X[r1] + K * (X[r2] - X[r3]) + F * (X[r4] - X[r5])
    if variant == "current-to-best/1":
        return X[i] + K * (X[b1] - X[r1]) + F * (X[r2] - X[r3])
    if variant == "rand-to-best/1":
        return X[r1] + K * (X[b1] - X[i]) + F * (X[r2] - X[r3])
    if variant == "tsde":
        return X[r1] + K * (X[b1] - X[r2]) + F * (X[b2] - X[r3])
    raise AssertionError(variant)


N_RANDOM = {"rand/1": 3, "rand/2": 5, "current-to-best/1": 3, "rand-to-best/1": 3, "tsde": 3}


@pytest.fixture
def hand_population():
    """12 individuals, 4 variables in [0, 1]; bi-objective values with a known first
    front {0, 3, 7} (points on f1 + f2 = 1, everything else strictly behind)."""
    rng = np.random.default_rng(12345)
    X = rng.random((12, 4))
    F = np.column_stack([np.linspace(0, 1, 12), np.linspace(1, 0, 12) + 0.5])
    F[0] = [0.0, 1.0]
    F[3] = [0.4, 0.6]
    F[7] = [0.9, 0.1]
    CV = np.zeros(12)
    return X, F, CV


# ---------------------------------------------------------------------------------------
# constructor validation and presets
# ---------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, text",
    [
        (dict(CR=-0.1), "CR=-0.1"),
        (dict(CR=1.5), "CR=1.5"),
        (dict(variants=("rand/1", "best/3")), "'best/3'"),
        (dict(variants=()), "variants"),
        (dict(pop_size=5), "pop_size=5"),  # rand/2 needs i + 5 distinct others
        (dict(pop_size=3, variants=("rand/1",)), "pop_size=3"),
        (dict(pop_size=7, variants=("rand/1",) * 8), "pop_size=7"),  # one member per node
        (dict(node_assignment="by-rank"), "'by-rank'"),
        (dict(F_range=(0.9, 0.3)), "F_range=(0.9, 0.3)"),
        (dict(F_range=(-0.1, 0.5)), "F_range"),
        (dict(max_retries=-1), "max_retries=-1"),
    ],
)
def test_invalid_arguments_raise_value_error_naming_the_value(kwargs, text):
    with pytest.raises(ValueError) as exc:
        HMODE(**kwargs)
    assert text in str(exc.value)


def test_paper_preset():
    algo = hmode_paper()
    assert isinstance(algo, HMODE)
    assert algo.pop_size == 100 and algo.CR == 0.95
    assert algo.variants == DEFAULT_VARIANTS
    assert algo.F_range == (0.3, 0.9)
    assert PAPER_N_GEN == 100
    assert hmode_paper(node_assignment="sorted").node_assignment == "sorted"


def test_smallest_valid_population_sizes():
    HMODE(pop_size=6)  # rand/2: i + r1..r5
    HMODE(pop_size=4, variants=("rand/1",))


# ---------------------------------------------------------------------------------------
# kernels
# ---------------------------------------------------------------------------------------


def test_distinct_indices_are_distinct_exclude_target_and_are_uniform():
    rng = np.random.default_rng(0)
    n_pop, k, m = 20, 5, 20000
    targets = rng.integers(0, n_pop, m)
    R = draw_distinct_indices(targets, n_pop, k, rng)
    assert R.shape == (m, k)
    assert R.min() >= 0 and R.max() < n_pop
    assert np.all(R != targets[:, None])
    srt = np.sort(R, axis=1)
    assert np.all(srt[:, 1:] != srt[:, :-1])
    # every column is uniform on the 19 non-target indices: with target 0 each of
    # 1..19 has p = 1/19; count sd = sqrt(m p (1-p)) ~ 3e1 for ~1053 expected -> 5 sd
    sel = targets == 0
    for c in range(k):
        counts = np.bincount(R[sel, c], minlength=n_pop)[1:]
        exp = sel.sum() / (n_pop - 1)
        assert np.all(np.abs(counts - exp) < 5 * np.sqrt(exp)), (c, counts)
    # smallest population: all other individuals are used exactly once
    R6 = draw_distinct_indices(np.arange(6), 6, 5, rng)
    for i in range(6):
        assert sorted(R6[i]) == [j for j in range(6) if j != i]


def test_best_indices_come_from_pool_and_differ():
    rng = np.random.default_rng(1)
    pool = np.array([2, 5, 9])
    B = draw_best_indices(pool, 3000, rng)
    assert np.isin(B, pool).all()
    assert np.all(B[:, 0] != B[:, 1])
    # best1 uniform on the pool: 1000 expected per member, sd ~ 26 -> 5 sd
    assert np.all(np.abs(np.bincount(B[:, 0])[pool] - 1000) < 130)
    B1 = draw_best_indices(np.array([4]), 10, rng)  # single-member front
    assert np.all(B1 == 4)


def test_constrained_first_front(hand_population):
    X, F, CV = hand_population
    assert sorted(constrained_first_front(F, CV)) == [0, 3, 7]
    # make 0 and 3 infeasible: front of the feasible ones; 7 still non-dominated and
    # 1 (f1 = 1/11 < 0.4) now non-dominated among the feasible
    CV2 = CV.copy()
    CV2[[0, 3]] = 1.0
    front = constrained_first_front(F, CV2)
    assert 7 in front and 0 not in front and 3 not in front
    # nothing feasible: least violation (ties kept)
    CV3 = np.arange(12, 0, -1).astype(float)
    CV3[5] = 1.0
    assert sorted(constrained_first_front(F, CV3)) == [5, 11]


@pytest.mark.parametrize("variant", DEFAULT_VARIANTS)
def test_each_node_mutation_formula(hand_population, variant):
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


def test_one_generation_of_trials_uses_one_K_and_F_for_all_nodes(hand_population):
    """CR = 1 and no bounds: trial = mutant, so every node's trial must satisfy its
    formula with the same (K, F) of the generation; five nodes of sizes 3,3,2,2,2."""
    X, F, CV = hand_population
    rng = np.random.default_rng(2024)
    codes = [variant_code(v) for v in DEFAULT_VARIANTS]
    trial, info = hmode_trials(X, F, CV, None, None, codes, 1.0, (0.3, 0.9), 3, rng)
    K, F_ = info["K"], info["F"]
    assert 0.3 <= K <= 0.9 and 0.3 <= F_ <= 0.9 and K != F_
    assert sorted(np.bincount(info["node"]).tolist()) == [2, 2, 2, 3, 3]
    S = info["mutation"].S
    for t in range(len(X)):
        variant = DEFAULT_VARIANTS[info["node"][t]]
        np.testing.assert_allclose(trial[t], expected_mutant(variant, X, S[t], K, F_),
                                   rtol=0, atol=1e-14)


def test_node_assignment_sizes_remainder_and_sorted_order():
    rng = np.random.default_rng(3)
    node = assign_nodes(103, 5, "random", rng)
    assert np.bincount(node).tolist() == [21, 21, 21, 20, 20]
    node2 = assign_nodes(103, 5, "random", rng)
    assert not np.array_equal(node, node2)  # a new permutation each generation
    order = np.array([4, 0, 3, 1, 2, 5, 6])
    node = assign_nodes(7, 3, "sorted", rng, order=order)
    # chunks of the best-first order: [4, 0, 3] -> 0, [1, 2] -> 1, [5, 6] -> 2
    assert node.tolist() == [0, 1, 1, 0, 0, 2, 2]
    with pytest.raises(ValueError, match="'bogus'"):
        assign_nodes(7, 3, "bogus", rng)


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


# ---------------------------------------------------------------------------------------
# the pymoo algorithm
# ---------------------------------------------------------------------------------------


class Recorder(Callback):
    def __init__(self):
        super().__init__()
        self.K, self.F, self.node = [], [], []

    def notify(self, algorithm):
        if "K" in algorithm.data:
            self.K.append(algorithm.data["K"])
            self.F.append(algorithm.data["F"])
            self.node.append(algorithm.data["node"].copy())


def test_K_and_F_drawn_anew_every_generation():
    """201 generations -> 200 (K, F) pairs.  For U[0.3, 0.9] the mean has sd
    0.6 / sqrt(12 * 200) = 0.012, tolerance 0.05 (> 4 sd); min / max of 200 draws fall
    within 0.03 of the ends with probability 1 - 0.95^200 ~ 1 - 4e-5; |corr(K, F)| of
    independent draws has sd 1 / sqrt(200) = 0.07, tolerance 0.3."""
    rec = Recorder()
    minimize(get_problem("zdt1", n_var=5), HMODE(pop_size=20), ("n_gen", 201), seed=4,
             callback=rec)
    K, F = np.array(rec.K), np.array(rec.F)
    assert len(K) == 200
    assert np.all((K >= 0.3) & (K <= 0.9) & (F >= 0.3) & (F <= 0.9))
    assert np.all(K != F)
    assert len(np.unique(K)) == 200 and len(np.unique(F)) == 200
    for v in (K, F):
        assert abs(v.mean() - 0.6) < 0.05
        assert v.min() < 0.33 and v.max() > 0.87
    assert abs(np.corrcoef(K, F)[0, 1]) < 0.3


def test_node_assignment_in_the_algorithm():
    rec = Recorder()
    minimize(get_problem("zdt1", n_var=5), HMODE(pop_size=23), ("n_gen", 4), seed=1, callback=rec)
    for node in rec.node:
        assert np.bincount(node).tolist() == [5, 5, 5, 4, 4]
    assert not np.array_equal(rec.node[0], rec.node[1])

    class SortedCheck(Callback):
        def __init__(self):
            super().__init__()
            self.checked = 0

        def notify(self, algorithm):  # before the infill of the next generation
            pop = algorithm.pop
            rank, cd = pop.get("rank", "crowding")
            self.expected = np.lexsort((-cd, rank))

    class Check(SortedCheck):
        def notify(self, algorithm):
            if hasattr(self, "expected") and "node" in algorithm.data:
                node = algorithm.data["node"]
                assert np.array_equal(node[self.expected], np.repeat(np.arange(5), [5, 5, 5, 4, 4]))
                self.checked += 1
            super().notify(algorithm)

    chk = Check()
    minimize(get_problem("zdt1", n_var=5), HMODE(pop_size=23, node_assignment="sorted"),
             ("n_gen", 6), seed=2, callback=chk)
    assert chk.checked == 5


def test_same_seed_identical_results_and_different_seed_differs():
    p = get_problem("zdt3", n_var=10)
    a = minimize(p, HMODE(pop_size=40), ("n_gen", 30), seed=11)
    b = minimize(p, HMODE(pop_size=40), ("n_gen", 30), seed=11)
    c = minimize(p, HMODE(pop_size=40), ("n_gen", 30), seed=12)
    np.testing.assert_array_equal(a.algorithm.pop.get("X"), b.algorithm.pop.get("X"))
    np.testing.assert_array_equal(a.F, b.F)
    assert not np.array_equal(a.algorithm.pop.get("X"), c.algorithm.pop.get("X"))


@pytest.mark.parametrize("node_assignment", ["random", "sorted"])
def test_checkpoint_by_deepcopy_and_pickle_resumes_identically(node_assignment):
    p = get_problem("bnh")

    def fresh():
        algo = HMODE(pop_size=30, node_assignment=node_assignment)
        algo.setup(p, termination=("n_gen", 25), seed=5)
        return algo

    straight = fresh().run()

    algo = fresh()
    while algo.n_gen is None or algo.n_gen <= 10:
        algo.next()
    snap_copy = copy.deepcopy(algo)
    snap_pickle = pickle.loads(pickle.dumps(algo))
    for resumed in (algo.run(), snap_copy.run(), snap_pickle.run()):
        np.testing.assert_array_equal(resumed.pop.get("X"), straight.pop.get("X"))
        np.testing.assert_array_equal(resumed.F, straight.F)


def test_history_display_and_single_objective_problem(capsys):
    res = minimize(get_problem("zdt2", n_var=6), HMODE(pop_size=20), ("n_gen", 5), seed=1,
                   save_history=True, verbose=True)
    assert len(res.history) == 5
    assert "n_gen" in capsys.readouterr().out
    # single objective: survival degenerates to sorting by f, opt is the best point
    res = minimize(get_problem("sphere", n_var=5), HMODE(pop_size=30), ("n_gen", 150), seed=1)
    assert res.F.shape == (1,) and res.F[0] < 1e-3


def test_single_variant_mode():
    rec = Recorder()
    res = minimize(get_problem("zdt1", n_var=10), HMODE(pop_size=50, variants=("rand/1",), CR=0.3),
                   ("n_gen", 40), seed=1, callback=rec)
    assert all(np.all(n == 0) for n in rec.node)
    assert res.F is not None


# ---------------------------------------------------------------------------------------
# quality
# ---------------------------------------------------------------------------------------


def hv_ratio(F, pf):
    """HV(result) / HV(true front) after normalising with the true front's ideal and
    nadir; reference point 1.1 x nadir in normalised space (points beyond it add 0)."""
    ideal, nadir = pf.min(axis=0), pf.max(axis=0)
    hv = HV(ref_point=np.full(pf.shape[1], 1.1))
    return hv((F - ideal) / (nadir - ideal)) / hv((pf - ideal) / (nadir - ideal))


@pytest.mark.parametrize("name", ["zdt1", "zdt2", "zdt3"])
def test_zdt_hypervolume_ratio_cr03(name):
    """30 variables, 25,000 evaluations (pop 100 x 250 generations), CR = 0.3, median
    over seeds 1-5 must reach 0.98 of the true front's HV.  Measured medians
    0.998 / 0.996 / 0.999 (docs/hmode.md); 0.98 also excludes a collapsed run
    (ZDT2 collapses to its f1 = 0 end point, HV ratio 0.20, in about 1 of 10 seeds)."""
    p = get_problem(name)
    pf = p.pareto_front()
    ratios = [hv_ratio(minimize(p, HMODE(CR=0.3), ("n_gen", 250), seed=s).F, pf)
              for s in range(1, 6)]
    assert np.median(ratios) >= 0.98, ratios


# IGD+ thresholds = 1.5 x the largest value measured for HMODE(CR=0.3) over seeds 1-5
# at pop 100 x 200 generations (BNH 0.187, SRN 0.957, MW1 0.0025; NSGA-II at the same
# budget: BNH 0.213, SRN 0.887, MW1 no feasible point in 2 of 5 seeds, 0.008-0.085 in the others;
# see docs/hmode.md).  The paper preset (CR = 0.95, 100
# generations) is recorded in docs/hmode.md but not tested here: on MW1 it ends without
# a feasible solution in 4 of 5 seeds (NSGA-II: 2 of 5).
CONSTRAINED = {"bnh": 0.28, "srn": 1.44, "mw1": 0.0038}


@pytest.mark.parametrize("name", sorted(CONSTRAINED))
def test_constrained_problems_feasible_and_igd_plus(name):
    p = get_problem(name)
    ind = IGDPlus(p.pareto_front())
    for seed in (1, 2, 3):
        res = minimize(p, HMODE(CR=0.3), ("n_gen", 200), seed=seed)
        cv = res.algorithm.pop.get("CV").ravel()
        assert np.all(cv <= 0.0), f"{name} seed {seed}: infeasible individuals remain"
        value = ind(res.F)
        assert value <= CONSTRAINED[name], (name, seed, value)
