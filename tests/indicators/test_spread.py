"""SSM (eq. 25, Deb's Delta) on hand-computed fronts."""
import math

import numpy as np
import pytest

from wmr_pymoo.indicators import Normalization, ssm

SQ2 = math.sqrt(2.0)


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
