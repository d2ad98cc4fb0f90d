"""Normalization, hypervolume and IGD+ on hand-computed staircases; the convergence curve."""
import math

import numpy as np
import pytest

from wmr_pymoo.indicators import Normalization, convergence_curve, hypervolume, igd_plus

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
    res = minimize(get_problem("zdt1"), NSGA2(pop_size=20), ("n_gen", 6), seed=3, save_history=True)
    ideal, nadir = np.zeros(2), np.array([1.0, 6.0])
    n, hv = convergence_curve(res.history, ideal, nadir)
    np.testing.assert_array_equal(n, 20 * np.arange(1, 7))
    assert hv[-1] == pytest.approx(hypervolume(res.F, ideal, nadir))
    assert hv[0] == pytest.approx(hypervolume(res.history[0].opt.get("F"), ideal, nadir))
