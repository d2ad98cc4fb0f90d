"""Fronts of many runs: the non-dominated union, its normalization, one front's indicators."""
import numpy as np
import pytest

from wmr_pymoo.experiments.fronts import REF_FACTOR, front_indicators, nondominated_union, normalization_of
from wmr_pymoo.indicators import Normalization


def test_nondominated_union_is_unique_sorted_and_keeps_only_the_front():
    a = np.array([[3.0, 1.0], [1.0, 3.0], [2.0, 2.5]])
    b = [[2.0, 2.0], [1.0, 3.0], [4.0, 4.0]]  # a duplicate of a's (1, 3); (4, 4) and a's (2, 2.5) are dominated
    U = nondominated_union([a, b, np.empty((0, 2))])
    np.testing.assert_array_equal(U, [[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])
    assert nondominated_union([[], np.empty((0, 2))]).shape == (0, 2)
    assert nondominated_union([np.array([[1.0, 2.0, 3.0], [0.5, 2.0, 4.0]])], n_obj=3).shape == (2, 3)


def test_normalization_of_a_front_and_a_single_point():
    n = normalization_of([[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]])
    np.testing.assert_array_equal(n.ideal, [1.0, 1.0])
    np.testing.assert_array_equal(n.nadir, [3.0, 3.0])
    one = normalization_of([[2.0, 5.0]])  # no spread: nadir = ideal + 1
    np.testing.assert_array_equal(one.nadir, [3.0, 6.0])


def test_front_indicators_by_hand():
    ref = np.array([[0.0, 1.0], [0.5, 0.5], [1.0, 0.0]])
    norm = Normalization([0.0, 0.0], [1.0, 1.0])
    F = np.array([[0.0, 1.0], [1.0, 0.0]])
    ind = front_indicators(F, ref, norm)
    # HV with the reference point (1.1, 1.1): two strips 1.1 x 0.1 and 0.1 x 1.1 overlap in 0.1 x 0.1
    assert ind["hv"] == pytest.approx(2 * 1.1 * 0.1 - 0.01) and REF_FACTOR == 1.1
    # IGD+: only (0.5, 0.5) is not weakly dominated; nearest is 0.5 away in one coordinate
    assert ind["igd_plus"] == pytest.approx(0.5 / 3)
    # SSM with the reference's end points as extremes: d_f = d_l = 0, one gap -> 0
    assert ind["ssm"] == pytest.approx(0.0)
    raw = front_indicators(F * [10.0, 1.0], ref * [10.0, 1.0], Normalization([0.0, 0.0], [10.0, 1.0]),
                           ssm_normalized=False)
    assert raw["hv"] == pytest.approx(ind["hv"]) and raw["ssm"] == pytest.approx(0.0)
    assert front_indicators(np.empty((0, 2)), ref, norm) == {"hv": 0.0, "igd_plus": float("inf"), "ssm": None}
    assert front_indicators(F, None, norm) == {"hv": 0.0, "igd_plus": float("inf"), "ssm": None}
