"""Tests of wmr_pymoo.metrics on hand-computed cases."""

import dataclasses
import math

import numpy as np
import pytest

from wmr_pymoo.metrics import (
    Compromise,
    Normalization,
    afmf,
    algorithm_effort,
    fuzzy_membership,
    hypervolume,
    igd_plus,
    non_dominated_mask,
    optimizer_overhead,
    rni,
    ssm,
    union_bounds,
)

SQ2 = math.sqrt(2.0)

# --------------------------------------------------------------------------
# AFMF
# --------------------------------------------------------------------------


def test_fuzzy_membership_default_bounds():
    F = np.array([[1.0, 10.0], [2.0, 5.0], [3.0, 0.0]])
    # column bounds: F1 in [1, 3], F2 in [0, 10]
    # mu1 = (3 - F1)/2 -> 1, 0.5, 0 ; mu2 = (10 - F2)/10 -> 0, 0.5, 1
    expected = np.array([[1.0, 0.0], [0.5, 0.5], [0.0, 1.0]])
    np.testing.assert_allclose(fuzzy_membership(F), expected)


def test_fuzzy_membership_explicit_bounds_clip():
    F = np.array([[0.0, 5.0], [4.0, 2.5]])
    # bounds F_min=(1, 0), F_max=(3, 10): mu1 = (3-0)/2=1.5 -> clipped 1,
    # (3-4)/2 = -0.5 -> clipped 0; mu2 = (10-5)/10 = 0.5, (10-2.5)/10 = 0.75
    mu = fuzzy_membership(F, F_min=[1.0, 0.0], F_max=[3.0, 10.0])
    np.testing.assert_allclose(mu, [[1.0, 0.5], [0.0, 0.75]])


def test_fuzzy_membership_degenerate_objective_is_one():
    F = np.array([[2.0, 1.0], [2.0, 3.0]])
    # F1 is constant (max == min): documented mu = 1; F2: (3-1)/2=1, 0
    np.testing.assert_allclose(fuzzy_membership(F), [[1.0, 1.0], [1.0, 0.0]])


def test_fuzzy_membership_bad_input():
    with pytest.raises(ValueError, match="F_max"):
        fuzzy_membership([[1.0, 1.0]], F_min=[2.0, 0.0], F_max=[1.0, 2.0])
    with pytest.raises(ValueError, match="F_min"):
        fuzzy_membership([[1.0, 1.0]], F_min=[0.0], F_max=[1.0, 2.0])
    with pytest.raises(ValueError, match="F"):
        fuzzy_membership(np.zeros((0, 2)))
    with pytest.raises(ValueError, match="finite"):
        fuzzy_membership([[np.nan, 1.0]])


def test_afmf_tie_takes_lowest_index():
    F = np.array([[1.0, 10.0], [2.0, 5.0], [3.0, 0.0]])
    # all mu_avg are 0.5 (see test above) -> tie -> index 0
    c = afmf(F)
    assert isinstance(c, Compromise)
    assert c.index == 0
    np.testing.assert_allclose(c.mu_avg, [0.5, 0.5, 0.5])
    np.testing.assert_allclose(c.mu, [1.0, 0.0])


def test_afmf_picks_knee():
    F = np.array([[0.0, 10.0], [2.0, 2.0], [10.0, 0.0]])
    # bounds [0,10] both: mu_avg = (1+0)/2, (0.8+0.8)/2 = 0.8, (0+1)/2
    c = afmf(F)
    assert c.index == 1
    np.testing.assert_allclose(c.mu, [0.8, 0.8])
    np.testing.assert_allclose(c.mu_avg, [0.5, 0.8, 0.5])
    with pytest.raises(dataclasses.FrozenInstanceError):
        c.index = 0


def test_afmf_table_v_hmode():
    # Table V (Application 2): F_max=(136.5, 608.25), F_min=(121.2, 538.4),
    # HMODE best (124.6, 554.7): mu1 = 11.9/15.3 = 0.77778,
    # mu2 = 53.55/69.85 = 0.76664, mu_avg = 0.77221; the paper prints 0.77225.
    c = afmf([[124.6, 554.7]], F_min=[121.2, 538.4], F_max=[136.5, 608.25])
    np.testing.assert_allclose(c.mu, [11.9 / 15.3, 53.55 / 69.85])
    assert abs(c.mu_avg[0] - 0.77225) < 1e-4


def test_union_bounds_uses_nondominated_union():
    A = np.array([[1.0, 5.0], [3.0, 3.0]])
    B = np.array([[2.0, 2.0], [6.0, 6.0]])
    # union non-dominated: (1,5), (2,2)  [(3,3) dominated by (2,2), (6,6) too]
    # -> F_min = (1, 2), F_max = (2, 5)
    lo, hi = union_bounds(A, B)
    np.testing.assert_allclose(lo, [1.0, 2.0])
    np.testing.assert_allclose(hi, [2.0, 5.0])
    with pytest.raises(ValueError):
        union_bounds()
    with pytest.raises(ValueError, match="columns"):
        union_bounds(A, np.ones((2, 3)))


# --------------------------------------------------------------------------
# RNI
# --------------------------------------------------------------------------

F_RNI = np.array([[1.0, 4.0], [2.0, 2.0], [4.0, 1.0], [3.0, 3.0], [5.0, 5.0]])


def test_rni_unconstrained():
    # (3,3) is dominated by (2,2); (5,5) by everything -> 3 of 5 non-dominated
    assert rni(F_RNI) == pytest.approx(3 / 5)
    # P given explicitly: 3 / 10
    assert rni(F_RNI, pop_size=10) == pytest.approx(3 / 10)


def test_rni_constrained_counts_only_feasible():
    # (1,4) infeasible; among feasible {(2,2),(4,1),(3,3),(5,5)} only (2,2),(4,1)
    # are non-dominated -> 2/5
    G = np.array([[0.5, -1.0], [0.0, -1.0], [-1.0, -1.0], [-1.0, 0.0], [-2.0, -2.0]])
    assert rni(F_RNI, G) == pytest.approx(2 / 5)
    # all infeasible -> 0
    assert rni(F_RNI, np.ones((5, 1))) == 0.0


def test_rni_duplicates_count():
    # identical points do not dominate each other: both count -> 1.0
    assert rni([[1.0, 1.0], [1.0, 1.0]]) == 1.0


def test_rni_bad_input():
    with pytest.raises(ValueError, match="pop_size"):
        rni(F_RNI, pop_size=2)  # 3 non-dominated > P
    with pytest.raises(ValueError, match="pop_size"):
        rni(F_RNI, pop_size=0)
    with pytest.raises(ValueError, match="G"):
        rni(F_RNI, G=np.zeros((4, 1)))


def test_non_dominated_mask_matches_pymoo():
    from pymoo.util.nds.non_dominated_sorting import NonDominatedSorting

    rng = np.random.default_rng(3)
    F = rng.integers(0, 6, size=(60, 3)).astype(float)  # many ties/duplicates
    front = NonDominatedSorting().do(F, only_non_dominated_front=True)
    expected = np.zeros(len(F), dtype=bool)
    expected[front] = True
    np.testing.assert_array_equal(non_dominated_mask(F), expected)


# --------------------------------------------------------------------------
# SSM
# --------------------------------------------------------------------------


def test_ssm_even_front_is_zero():
    # equal gaps sqrt(2), sqrt(2) -> sum |d_i - d_bar| = 0, d_f = d_l = 0
    assert ssm([[2.0, 0.0], [0.0, 2.0], [1.0, 1.0]]) == pytest.approx(0.0)


def test_ssm_even_front_with_extremes():
    # extremes (0,3),(3,0): d_f = |(0,3)-(0,2)| = 1, d_l = |(3,0)-(2,0)| = 1
    # SSM = 2 / (2 + 2*sqrt2) = 1/(1+sqrt2)
    v = ssm([[0.0, 2.0], [1.0, 1.0], [2.0, 0.0]], extremes=[[0.0, 3.0], [3.0, 0.0]])
    assert v == pytest.approx(1.0 / (1.0 + SQ2))
    # asymmetric extremes (0,4),(2,0): d_f = |(0,4)-(0,2)| = 2 (low-F1 end),
    # d_l = |(2,0)-(2,0)| = 0 -> SSM = 2 / (2 + 2sqrt2) again; pairing them the
    # other way round would give d_f = sqrt20, d_l = sqrt8 and a different value
    v = ssm([[0.0, 2.0], [1.0, 1.0], [2.0, 0.0]], extremes=[[0.0, 4.0], [2.0, 0.0]])
    assert v == pytest.approx(1.0 / (1.0 + SQ2))


def test_ssm_uneven_unsorted():
    # sorted by F1: (0,3),(1,2),(3,0); d = sqrt2, 2sqrt2; d_bar = 1.5sqrt2
    # num = 0.5sqrt2 + 0.5sqrt2 = sqrt2; den = 2 * 1.5sqrt2 = 3sqrt2 -> 1/3
    assert ssm([[3.0, 0.0], [0.0, 3.0], [1.0, 2.0]]) == pytest.approx(1.0 / 3.0)


def test_ssm_duplicates_not_removed():
    # (0,1),(0,1),(1,0): d = 0, sqrt2; d_bar = sqrt2/2
    # num = 2 * sqrt2/2 = sqrt2; den = 2 * sqrt2/2 = sqrt2 -> 1
    assert ssm([[0.0, 1.0], [0.0, 1.0], [1.0, 0.0]]) == pytest.approx(1.0)


def test_ssm_normalization():
    # normalisation divides F1 by 10: raw (0,2),(10,1),(30,0) becomes
    # (0,2),(1,1),(3,0): d = sqrt2, sqrt5; d_bar = (sqrt2+sqrt5)/2
    # SSM = (sqrt5 - sqrt2) / (sqrt2 + sqrt5)
    G = [[0.0, 2.0], [10.0, 1.0], [30.0, 0.0]]
    norm = Normalization([0.0, 0.0], [10.0, 1.0])
    s2, s5 = SQ2, math.sqrt(5.0)
    assert ssm(G, normalization=norm) == pytest.approx((s5 - s2) / (s2 + s5))
    # raw: d = sqrt101, sqrt401 -> (sqrt401 - sqrt101) / (sqrt101 + sqrt401)
    a, b = math.sqrt(101.0), math.sqrt(401.0)
    assert ssm(G) == pytest.approx((b - a) / (a + b))


def test_ssm_single_point():
    # N == 1, no extremes: 0/0 -> documented 1.0
    assert ssm([[1.0, 1.0]]) == 1.0
    # N == 1 with extremes: (d_f + d_l) / (d_f + d_l) = 1
    assert ssm([[1.0, 1.0]], extremes=[[0.0, 2.0], [2.0, 0.0]]) == pytest.approx(1.0)


def test_ssm_bad_input():
    with pytest.raises(ValueError, match="F"):
        ssm(np.zeros((0, 2)))
    with pytest.raises(ValueError, match="2 columns"):
        ssm(np.zeros((3, 3)))
    with pytest.raises(ValueError, match="extremes"):
        ssm([[0.0, 1.0], [1.0, 0.0]], extremes=[0.0, 1.0])


# --------------------------------------------------------------------------
# OO and AE
# --------------------------------------------------------------------------


def test_optimizer_overhead():
    # (3 - 2) / 2 = 0.5 ; equal times -> 0
    assert optimizer_overhead(3.0, 2.0) == pytest.approx(0.5)
    assert optimizer_overhead(2.0, 2.0) == 0.0
    with pytest.raises(ValueError, match="t_pfp"):
        optimizer_overhead(1.0, 0.0)
    with pytest.raises(ValueError, match="t_total"):
        optimizer_overhead(1.0, 2.0)
    with pytest.raises(ValueError, match="t_total"):
        optimizer_overhead("x", 2.0)


def test_algorithm_effort_table_ix():
    # Table IX, NSGA-II Application 1: T_run = 2 s, N_eval = 105 -> 0.019
    assert algorithm_effort(2.0, 105) == pytest.approx(2.0 / 105)
    assert round(algorithm_effort(2.0, 105), 3) == 0.019
    # HMODE Application 1: 2/135 = 0.0148
    assert round(algorithm_effort(2.0, 135, t_first_gen=0.1), 4) == 0.0148


def test_algorithm_effort_bad_input():
    with pytest.raises(ValueError, match="n_eval"):
        algorithm_effort(2.0, 0)
    with pytest.raises(ValueError, match="t_run"):
        algorithm_effort(0.0, 10)
    with pytest.raises(ValueError, match="t_first_gen"):
        algorithm_effort(2.0, 10, t_first_gen=2.0)


# --------------------------------------------------------------------------
# Normalization, HV, IGD+
# --------------------------------------------------------------------------

IDEAL = np.array([10.0, 100.0])
NADIR = np.array([20.0, 300.0])


def test_normalization():
    n = Normalization(IDEAL, NADIR)
    # (15, 200) -> (0.5, 0.5); ideal -> 0, nadir -> 1
    np.testing.assert_allclose(n.forward([[15.0, 200.0], [10.0, 100.0], [20.0, 300.0]]),
                               [[0.5, 0.5], [0.0, 0.0], [1.0, 1.0]])
    with pytest.raises(ValueError, match="nadir"):
        Normalization([0.0, 0.0], [1.0, 0.0])
    with pytest.raises(ValueError, match="nadir"):
        Normalization([0.0, 0.0], [1.0])


def test_hypervolume_staircase():
    # normalised points (0,1), (0.5,0.5), (1,0), ref (1.1,1.1). Sweep in x:
    # [0,0.5) height 0.1 -> 0.05; [0.5,1) height 0.6 -> 0.3; [1,1.1) height 1.1
    # -> 0.11. Total 0.46.
    F = np.array([[10.0, 300.0], [15.0, 200.0], [20.0, 100.0]])
    assert hypervolume(F, IDEAL, NADIR) == pytest.approx(0.46)
    # a point beyond the reference in F1 (normalised (1.5, -0.25)) adds nothing
    F2 = np.vstack([F, [[25.0, 50.0]]])
    assert hypervolume(F2, IDEAL, NADIR) == pytest.approx(0.46)
    # ideal point alone: full box 1.1^2 = 1.21; with ref_factor 2: 4
    assert hypervolume([IDEAL], IDEAL, NADIR) == pytest.approx(1.21)
    assert hypervolume([IDEAL], IDEAL, NADIR, ref_factor=2.0) == pytest.approx(4.0)
    # dominated point (normalised (0.6, 0.6)) adds nothing
    F3 = np.vstack([F, [[16.0, 220.0]]])
    assert hypervolume(F3, IDEAL, NADIR) == pytest.approx(0.46)


def test_hypervolume_edge_cases():
    assert hypervolume(np.zeros((0, 2)), IDEAL, NADIR) == 0.0
    # only points outside the reference box -> 0
    assert hypervolume([[30.0, 400.0]], IDEAL, NADIR) == 0.0
    with pytest.raises(ValueError, match="ref_factor"):
        hypervolume([IDEAL], IDEAL, NADIR, ref_factor=0.0)
    with pytest.raises(ValueError, match="nadir"):
        hypervolume([IDEAL], IDEAL, IDEAL)
    with pytest.raises(ValueError, match="F"):
        hypervolume(np.ones((2, 3)), IDEAL, NADIR)


def test_igd_plus_hand():
    # normalised pf = (0,1), (1,0); in raw units (10,300), (20,100)
    pf = np.array([[10.0, 300.0], [20.0, 100.0]])
    # F = {(0,1), (0.5,0.5)} normalised.
    # z=(0,1): a=(0,1) -> 0.  z=(1,0): a=(0,1) -> max((-1,1),0)=(0,1) -> 1;
    #          a=(0.5,0.5) -> (0,0.5) -> 0.5; min 0.5.  mean (0+0.5)/2 = 0.25
    F = np.array([[10.0, 300.0], [15.0, 200.0]])
    assert igd_plus(F, pf, IDEAL, NADIR) == pytest.approx(0.25)
    # the knee alone: both z at modified distance 0.5 -> 0.5
    assert igd_plus([[15.0, 200.0]], pf, IDEAL, NADIR) == pytest.approx(0.5)
    # the ideal point weakly dominates the whole pf -> 0
    assert igd_plus([IDEAL], pf, IDEAL, NADIR) == pytest.approx(0.0)
    # the normalisation matters: (1, 1) normalised is the nadir; to z=(0,1)
    # distance (1,0) -> 1, to z=(1,0) distance (0,1) -> 1 -> mean 1
    assert igd_plus([NADIR], pf, IDEAL, NADIR) == pytest.approx(1.0)


def test_igd_plus_edge_cases():
    pf = np.array([[10.0, 300.0], [20.0, 100.0]])
    assert igd_plus(np.zeros((0, 2)), pf, IDEAL, NADIR) == math.inf
    with pytest.raises(ValueError, match="pf"):
        igd_plus([IDEAL], np.zeros((0, 2)), IDEAL, NADIR)


def test_convergence_curve_matches_per_generation_hypervolume():
    # the curve's last point is the hypervolume of the run's final feasible front, and the
    # evaluation counts are those pymoo reports after each generation (pop 20: 20, 40, 60, ...)
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.optimize import minimize
    from pymoo.problems import get_problem
    from wmr_pymoo.metrics import convergence_curve, hypervolume
    res = minimize(get_problem("zdt1"), NSGA2(pop_size=20), ("n_gen", 6), seed=3, save_history=True)
    ideal, nadir = np.zeros(2), np.array([1.0, 6.0])
    n, hv = convergence_curve(res.history, ideal, nadir)
    np.testing.assert_array_equal(n, 20 * np.arange(1, 7))
    assert hv[-1] == pytest.approx(hypervolume(res.F, ideal, nadir))
    assert hv[0] == pytest.approx(hypervolume(res.history[0].opt.get("F"), ideal, nadir))
