"""The adaptive HMODE's sixth island (wmr_pymoo.operators.sbx_island): its trials are pymoo's own SBX and
polynomial mutation (checked against pymoo's operator classes on the same random stream), its parents
binary-tournament winners, its copies of a member re-mutated; and the island sizes follow the islands'
survivors (the allocation grows the island whose trials survive)."""
import numpy as np
import pytest
from pymoo.core.population import Population
from pymoo.operators.crossover.sbx import SBX
from pymoo.operators.mutation.pm import PM
from pymoo.problems import get_problem

from wmr_pymoo.algorithms.hmode import AdaptiveHMODEMating, HMODE, adaptive_trials
from wmr_pymoo.operators.adaptation import Adaptation, allocate_islands, new_state
from wmr_pymoo.operators.sbx_island import (draw_mates, duplicate_rows, redraw_duplicates, sbx_pm_trials,
                                            tournament_parents)


def test_trials_equal_pymoo_sbx_then_pm_on_the_same_random_state():
    problem = get_problem("zdt1", n_var=7)
    X = np.random.default_rng(0).random((12, 7))
    t, m = np.arange(6), np.arange(6, 12)
    got = sbx_pm_trials(X, t, m, problem.xl, problem.xu, 15.0, 20.0, np.random.default_rng(42))
    # pymoo's classes: SBX(eta=15) (prob_var 0.5, prob_exch 1, prob_bin 0.5), child 0 (parent 1's),
    # then PM(eta=20) with its default 1/n_var per variable, on one generator
    rng = np.random.default_rng(42)
    Q = SBX(eta=15)._do(problem, np.stack([X[t], X[m]]), random_state=rng)
    expected = PM(eta=20)._do(problem, Q[0], random_state=rng)
    np.testing.assert_array_equal(got, expected)
    assert not np.array_equal(got, X[t])  # the operators did something
    assert np.all((got >= 0.0) & (got <= 1.0))


def test_tournament_winner_is_the_better_ranked_of_two():
    rank_pos = np.array([3, 0, 4, 1, 2])  # member 1 best, then 3, 4, 0, 2
    rng = np.random.default_rng(3)
    got = tournament_parents(rank_pos, 50, rng)
    c = np.random.default_rng(3).integers(0, 5, size=(2, 50, 2))  # the same draws, compared by hand
    for k in range(2):
        for i in range(50):
            a, b = c[k, i]
            assert got[k, i] == (a if rank_pos[a] <= rank_pos[b] else b)
    # the best member wins 1 - (4/5)**2 = 36 % of tournaments, the worst only against itself, 1/25
    assert np.count_nonzero(got == 1) > 3 * np.count_nonzero(got == 2)


def test_mates_are_other_members_uniformly():
    rng = np.random.default_rng(1)
    t = np.full(6000, 2)
    m = draw_mates(t, 4, rng)
    assert not np.any(m == 2)
    counts = np.bincount(m, minlength=4)
    assert counts[2] == 0 and np.all(np.abs(counts[[0, 1, 3]] / 6000 - 1 / 3) < 0.03)


def test_copies_of_members_are_re_mutated_and_others_kept():
    X = np.array([[0.1, 0.2, 0.3], [0.4, 0.5, 0.6]])
    T = np.array([[0.1, 0.2, 0.3], [0.9, 0.9, 0.9], [0.9, 0.9, 0.9], [0.4, 0.5, 0.6]])
    assert list(duplicate_rows(T, X)) == [True, False, True, True]  # row 2 repeats row 1
    out = redraw_duplicates(T, X, np.zeros(3), np.ones(3), 20.0, np.random.default_rng(0))
    np.testing.assert_array_equal(out[1], T[1])
    assert not np.any(duplicate_rows(out, X))
    assert np.all((out >= 0.0) & (out <= 1.0))


def test_the_sbx_island_makes_its_members_trials_and_de_the_others():
    rng = np.random.default_rng(7)
    X = rng.random((30, 5))
    F_obj = np.c_[X[:, 0], 1 - X[:, 0]]
    CV = np.zeros(30)
    sizes = np.array([4, 4, 4, 4, 4, 10])
    st = new_state(6, 6, 5)
    codes = np.arange(5)
    T, info = adaptive_trials(X, F_obj, CV, np.zeros(5), np.ones(5), codes, st, sizes, 3,
                              np.random.default_rng(1), sbx=(15.0, 20.0))
    assert np.bincount(info["node"]).tolist() == sizes.tolist()
    assert np.all((T >= 0) & (T <= 1))
    # DE's binomial crossover keeps some of the target's genes or takes the mutant's; an SBX island trial is a
    # child of two tournament winners: it need not share a gene with its target, and never repeats a member
    ga = info["node"] == 5
    assert not np.any(duplicate_rows(T[ga], X))
    with pytest.raises(ValueError, match="SBX island needs finite bounds"):
        adaptive_trials(X, F_obj, CV, None, None, codes, st, sizes, 3, np.random.default_rng(1), sbx=None)


def _pop(X, F, **kw):
    return Population.new(X=X, F=F, CV=np.zeros((len(X), 1)), **kw)


def _learn_one_generation(adaptation):
    """One ``learn`` of a mating with ``adaptation``: 60 members in 6 islands of 10; all 10 trials of the SBX
    island (5) survive, 2 of island 0's, none of the others'."""
    mating = AdaptiveHMODEMating(adaptation=adaptation)
    n, n_isl = 60, 6
    mating.state = new_state(n_isl, 6, 2)
    rng = np.random.default_rng(0)
    Xp = rng.random((n, 2))
    parents = _pop(Xp, np.c_[Xp[:, 0] + 1.0, 2.0 - Xp[:, 0]])  # every parent dominated by every trial
    island = np.repeat(np.arange(n_isl), n // n_isl)
    Xo = rng.random((n, 2))
    off = _pop(Xo, np.c_[Xo[:, 0], 1.0 - Xo[:, 0]], hm_target=np.arange(n), hm_island=island,
               hm_CR=np.full(n, 0.5), hm_F=np.full(n, 0.5))
    # survivors: all 10 trials of the SBX island (5), 2 of island 0, and 48 parents
    keep_off = [i for i in range(n) if island[i] == 5] + [0, 1]
    survivors = Population.merge(parents[np.arange(n - len(keep_off))], off[keep_off])
    mating.learn(parents, off, survivors, np.random.default_rng(0))
    return mating


def test_island_sizes_grow_for_the_island_whose_trials_survive():
    n, n_isl = 60, 6
    mating = _learn_one_generation(Adaptation(quality_rule="smooth", quality_rate=1.0, island_floor=0.05))
    # quality = the share of each island's trials that survived (quality_rate 1: this generation only)
    np.testing.assert_allclose(mating.state.quality, [0.2, 0, 0, 0, 0, 1.0])
    sizes = allocate_islands(mating.state.quality, n, Adaptation(island_floor=0.05).floor(n, n_isl))
    # floor 3 each (round(0.05 * 60)), the other 42 shared 0.2 : 1 -> 7 and 35
    assert sizes.tolist() == [10, 3, 3, 3, 3, 38]


def test_multiplicative_qualities_after_one_learn():
    # the default rule: shares 0.2, 0, 0, 0, 0, 1 of 10 trials each, mean 12 / 60 = 0.2; from qualities 1 the
    # factors are exp(0.5 (share - 0.2) / 0.2): 1, exp(-0.5) (four times), exp(2); then divided by their sum
    mating = _learn_one_generation(Adaptation())
    raw = np.array([1.0] + [np.exp(-0.5)] * 4 + [np.exp(2.0)])
    np.testing.assert_allclose(mating.state.quality, raw / raw.sum())
    # floor round(0.02 * 60) = 1 each, the other 54 shared (raw sums to 10.815): 54 * raw / sum = 4.99, 3.03 (x4),
    # 36.89 -> 4, 3, 3, 3, 3, 36 = 52, the 2 left by largest remainder to island 0 (0.99) and 5 (0.89)
    assert allocate_islands(mating.state.quality, 60, Adaptation().floor(60, 6)).tolist() == [6, 4, 4, 4, 4, 38]


def test_adaptation_checks_the_sbx_settings_and_can_turn_the_island_off():
    with pytest.raises(ValueError, match="sbx_island must be True or False, got sbx_island=1"):
        Adaptation(sbx_island=1)
    with pytest.raises(ValueError, match=r"sbx_eta must be a number in \[1, 1000\], got sbx_eta=0.5"):
        Adaptation(sbx_eta=0.5)
    with pytest.raises(ValueError, match=r"sbx_pm_eta must be a number in \[1, 1000\], got sbx_pm_eta=True"):
        Adaptation(sbx_pm_eta=True)
    from pymoo.optimize import minimize
    on = minimize(get_problem("zdt1"), HMODE(pop_size=30, adaptive=True), ("n_gen", 3), seed=1)
    off = minimize(get_problem("zdt1"), HMODE(pop_size=30, adaptive=Adaptation(sbx_island=False)), ("n_gen", 3),
                   seed=1)
    assert len(on.algorithm.data["island_sizes"]) == 6 and len(off.algorithm.data["island_sizes"]) == 5
