"""OO (eq. 26) and AE (eq. 27), with the paper's Table IX numbers."""
import pytest

from wmr_pymoo.indicators import algorithm_effort, optimizer_overhead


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
