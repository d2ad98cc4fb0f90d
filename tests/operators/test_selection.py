"""DE parent selection: distinct random indices, the best from the first front, that front under
constrained domination (uniformity and exclusion checked by counting)."""
import numpy as np

from wmr_pymoo.operators.selection import constrained_first_front, draw_best_indices, draw_distinct_indices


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
