"""The adaptive HMODE's kernels (wmr_pymoo.operators.adaptation): the memory update is SHADE's
weighted Lehmer mean, island sizes sum to the population and keep the floor, the archive stays
bounded, the success weights follow constrained dominance, the multiplicative island qualities
accumulate where the smoothed share does not.  Expected values are computed here
independently of the module (loops and the formulas of Tanabe & Fukunaga 2013/2014, JADE 2009)."""
import numpy as np
import pytest

from wmr_pymoo.operators.adaptation import (Adaptation, allocate_islands, improvement, new_state, sample_parameters,
                                            update_archive, update_memory, update_quality,
                                            update_quality_multiplicative, weighted_lehmer_mean)


def test_weighted_lehmer_mean_by_hand():
    # values 0.2, 0.5, 0.8 with improvements 1, 2, 1: (0.04 + 0.5 + 0.64) / (0.2 + 1.0 + 0.8) = 1.18 / 2
    assert weighted_lehmer_mean([0.2, 0.5, 0.8], [1, 2, 1]) == pytest.approx(0.59)
    # it is never below the weighted arithmetic mean (here 0.5): SHADE's bias towards larger F
    assert weighted_lehmer_mean([0.2, 0.5, 0.8], [1, 2, 1]) > 0.5
    assert weighted_lehmer_mean([0.0, 0.0], [1, 1]) == 0.0  # every successful CR 0 -> 0


def test_memory_update_is_the_weighted_lehmer_mean_per_island():
    rng = np.random.default_rng(5)
    st = new_state(3, 4, 2)
    st.pos[:] = [0, 3, 1]
    island = rng.integers(0, 3, 40)
    island[island == 2] = 0  # island 2 has no trial at all
    CR, F = rng.random(40), rng.random(40)
    delta = np.where(rng.random(40) < 0.5, rng.random(40), 0.0)
    before_cr, before_f = st.M_CR.copy(), st.M_F.copy()
    update_memory(st, island, CR, F, delta)
    for k, pos in ((0, 0), (1, 3)):
        s = [i for i in range(40) if island[i] == k and delta[i] > 0]
        w = np.array([delta[i] for i in s]) / sum(delta[i] for i in s)  # SHADE's w_k = |df_k| / sum |df|
        exp_f = sum(w[j] * F[i] ** 2 for j, i in enumerate(s)) / sum(w[j] * F[i] for j, i in enumerate(s))
        exp_cr = sum(w[j] * CR[i] ** 2 for j, i in enumerate(s)) / sum(w[j] * CR[i] for j, i in enumerate(s))
        assert st.M_F[k, pos] == pytest.approx(exp_f) and st.M_CR[k, pos] == pytest.approx(exp_cr)
        others = [c for c in range(4) if c != pos]
        np.testing.assert_array_equal(st.M_F[k, others], before_f[k, others])  # one cell per generation
    assert list(st.pos) == [1, 0, 1]  # islands 0 and 1 moved on cyclically (3 -> 0), island 2 kept
    np.testing.assert_array_equal(st.M_CR[2], before_cr[2])


def test_sampled_parameters_follow_the_memory():
    rng = np.random.default_rng(0)
    M_CR = np.array([[0.1] * 6, [0.9] * 6])
    M_F = np.array([[0.3] * 6, [0.8] * 6])
    island = np.repeat([0, 1], 4000)
    CR, F = sample_parameters(M_CR, M_F, island, rng)
    assert CR.min() >= 0 and CR.max() <= 1 and F.min() > 0 and F.max() <= 1
    # N(0.1, 0.1) clipped at 0: mean 0.1 + 0.1 phi(1) - 0.1 (1 - Phi(1)) ... ~ 0.108; N(0.9, 0.1) at 1: ~ 0.892
    assert np.mean(CR[:4000]) == pytest.approx(0.108, abs=0.01)
    assert np.mean(CR[4000:]) == pytest.approx(0.892, abs=0.01)
    # Cauchy(loc, 0.1) drawn again while <= 0 is the Cauchy conditioned on F > 0 (the cut at 1 does
    # not move the median): its median m solves C(m) = C(0) + (1 - C(0)) / 2, C the Cauchy CDF
    for loc, part in ((0.3, F[:4000]), (0.8, F[4000:])):
        c0 = 0.5 + np.arctan((0 - loc) / 0.1) / np.pi
        m = loc + 0.1 * np.tan(np.pi * (c0 + (1 - c0) / 2 - 0.5))  # 0.316, 0.806
        assert np.median(part) == pytest.approx(m, abs=0.01)


@pytest.mark.parametrize("n_pop, floor", [(100, 5), (10, 1), (23, 4), (5, 1)])
def test_island_sizes_sum_to_the_population_and_keep_the_floor(n_pop, floor):
    rng = np.random.default_rng(n_pop)
    for q in (rng.random(5), np.array([1.0, 0, 0, 0, 0]), np.zeros(5), rng.random(5) ** 8):
        sizes = allocate_islands(q, n_pop, floor)
        assert sizes.sum() == n_pop and sizes.min() >= floor and sizes.dtype.kind == "i"
        w = q / q.sum() if q.sum() else np.full(5, 0.2)
        # largest-remainder rounding: each island within one member of its exact share
        assert np.all(np.abs(sizes - floor - w * (n_pop - 5 * floor)) < 1.0)
    assert list(allocate_islands([1.0, 0, 0, 0, 0], 100, 5)) == [80, 5, 5, 5, 5]
    with pytest.raises(ValueError, match="floor"):
        allocate_islands(np.ones(5), 9, 2)


def test_quality_is_the_smoothed_survivor_share():
    q = update_quality(np.array([1.0, 1.0, 0.4]), np.array([0, 0, 0, 0, 1, 1]),
                       np.array([1, 0, 0, 0, 1, 1], bool), 3, 0.5)
    # island 0: 0.5 * 1 + 0.5 * 1/4; island 1: 0.5 + 0.5 * 1; island 2 had no trial: kept
    np.testing.assert_allclose(q, [0.625, 1.0, 0.4])


def test_multiplicative_quality_by_hand():
    # shares 2/2, 1/2, 0/2, island 3 without trials; mean share 3/6 = 0.5; factors
    # exp(0.5 * (1 - 0.5) / 0.5), exp(0), exp(0.5 * (0 - 0.5) / 0.5), 1 (no trials), then / sum
    q0 = np.array([1.0, 1.0, 1.0, 2.0])
    q = update_quality_multiplicative(q0, np.array([0, 0, 1, 1, 2, 2]), np.array([1, 1, 1, 0, 0, 0], bool), 4, 0.5)
    raw = np.array([np.exp(0.5), 1.0, np.exp(-0.5), 2.0])
    np.testing.assert_allclose(q, raw / raw.sum())
    # nothing survived: unchanged; the floor QUALITY_MIN (1e-3 here) holds a losing island up
    np.testing.assert_array_equal(update_quality_multiplicative(q0, np.array([0, 1]), np.zeros(2, bool), 4, 0.5), q0)
    low = update_quality_multiplicative(np.array([1.0, 1e-6]), np.array([0, 1]), np.array([1, 0], bool), 2, 0.5)
    assert low[1] == 1e-3 and low[0] == pytest.approx(1.0)


def test_multiplicative_quality_accumulates_where_the_smoothed_share_does_not():
    # constant shares 0.4, 0.2, 0.2 (equal trial counts, mean 0.8/3) for 10 generations: the smoothed share
    # stays proportional 2 : 1 : 1, the multiplicative one grows by exp(0.5 (0.4 - 0.2) / (0.8 / 3)) =
    # exp(0.375) per generation, exp(3.75) after 10
    island = np.repeat([0, 1, 2], 5)
    surv = np.array([1, 1, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0], bool)
    qm, qs = np.ones(3), np.ones(3)
    for _ in range(10):
        qm = update_quality_multiplicative(qm, island, surv, 3, 0.5)
        qs = update_quality(qs, island, surv, 3, 0.5)
    assert qm[0] / qm[1] == pytest.approx(np.exp(3.75)) and qm[1] == pytest.approx(qm[2])
    a = 0.5 ** 10  # the smoothed share after 10 generations from 1: a * 1 + (1 - a) * share
    assert qs[0] / qs[1] == pytest.approx((a + (1 - a) * 0.4) / (a + (1 - a) * 0.2))
    # 94 members beyond the floors of 2: 94 * 42.5 / 44.5 = 89.8 -> 90 (largest remainder), 94 / 44.5 = 2.1 -> 2;
    # smoothed: 94 * 0.499 = 46.9 -> 47, 94 * 0.250 = 23.5 -> 24 and 23 (a tie goes to the lower index)
    np.testing.assert_array_equal(allocate_islands(qm, 100, 2), [92, 4, 4])
    np.testing.assert_array_equal(allocate_islands(qs, 100, 2), [49, 26, 25])


def test_archive_is_bounded_and_keeps_only_given_rows():
    rng = np.random.default_rng(1)
    A = np.empty((0, 3))
    seen = []
    for g in range(12):
        R = rng.random((int(rng.integers(0, 9)), 3)) + 10 * g
        seen.append(R)
        A = update_archive(A, R, 20, rng)
        assert len(A) <= 20
    allrows = {tuple(r) for R in seen for r in R}
    assert len(A) == 20 and all(tuple(r) in allrows for r in A) and len({tuple(r) for r in A}) == 20
    assert len(update_archive(np.empty((0, 3)), rng.random((4, 3)), 0, rng)) == 0  # archive_rate 0


def test_improvement_follows_constrained_dominance():
    Fp = np.array([[1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0], [1.0, 1.0]])
    Ft = np.array([[0.5, 0.8], [0.5, 1.2], [1.0, 1.0], [9.0, 9.0], [0.0, 0.0], [0.0, 0.0]])
    cvp = np.array([0.0, 0.0, 0.0, 2.0, 2.0, 0.0])
    cvt = np.array([0.0, 0.0, 0.0, 0.5, 3.0, 1.0])
    d = improvement(Fp, cvp, Ft, cvt, np.array([2.0, 1.0]))
    # dominates: 0.5/2 + 0.2/1; mutually non-dominated: 0; equal: 0; violation 2 -> 0.5: 0.75 of it
    # (objectives ignored); more violation: 0; a feasible parent beats an infeasible trial: 0
    np.testing.assert_allclose(d, [0.45, 0.0, 0.0, 0.75, 0.0, 0.0])


@pytest.mark.parametrize("kwargs, text", [(dict(memory_size=0), "memory_size=0"),
                                          (dict(archive_rate=-1), "archive_rate=-1"),
                                          (dict(island_floor=1.5), "island_floor=1.5"),
                                          (dict(quality_rate=0), "quality_rate=0"),
                                          (dict(pm_eta=0.5), "pm_eta=0.5"),
                                          (dict(p_best=2), "p_best=2"),
                                          (dict(quality_eta=0), "quality_eta=0"),
                                          (dict(quality_rule="sharp"), "quality_rule='sharp'")])
def test_adaptation_settings_are_checked(kwargs, text):
    with pytest.raises(ValueError, match=text):
        Adaptation(**kwargs)
    a = Adaptation()
    assert a.floor(100, 5) == 2 and a.floor(10, 5) == 1 and a.floor(12, 5) == 1 and a.archive_size(100) == 100
