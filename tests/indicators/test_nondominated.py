"""Non-dominance and RNI (eq. 24) on hand-computed cases, the mask against pymoo's sorting."""
import numpy as np
import pytest

from wmr_pymoo.indicators import non_dominated_mask, rni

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
