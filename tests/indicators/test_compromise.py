"""AFMF (eq. 23): fuzzy memberships, the compromise and common bounds on hand-computed cases."""
import dataclasses

import numpy as np
import pytest

from wmr_pymoo.indicators import Compromise, afmf, fuzzy_membership, union_bounds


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


def test_afmf_decision_is_a_pymoo_decision_maker_with_afmfs_choice():
    from pymoo.core.decision_making import DecisionMaking

    from wmr_pymoo.indicators import AFMFDecision
    F = np.array([[1.0, 10.0], [2.0, 4.0], [3.0, 3.0], [6.0, 0.0]])
    # bounds of F: F1 in [1, 6], F2 in [0, 10]; mu_avg = (1 + 0)/2, (0.8 + 0.6)/2, (0.6 + 0.7)/2, (0 + 1)/2
    assert isinstance(AFMFDecision(), DecisionMaking)
    assert AFMFDecision().do(F) == 1
    k, best = AFMFDecision().do(F, return_compromise=True)
    np.testing.assert_allclose(best.mu_avg, [0.5, 0.7, 0.65, 0.5])
    # given bounds (pymoo's ideal and nadir): F1 in [1, 21] weighs T less, mu1 = 1, 0.95, 0.9, 0.75, so
    # mu_avg = 0.5, 0.775, 0.8, 0.875 and the slowest, least effort row wins
    assert AFMFDecision(ideal=[1.0, 0.0], nadir=[21.0, 10.0]).do(F) == 3
    # a point on its own, and no point: pymoo's conventions for decision makers
    assert AFMFDecision().do(np.array([2.0, 3.0])) == 0
    assert AFMFDecision().do(np.empty((0, 2))) is None
