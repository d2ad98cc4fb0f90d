"""The time-scaling island's kernels: the structure read from a WMRProblem, the fastest feasible scale
against the analytic power laws, and scaled trials checked by evaluating them (the time law of
model/timelaw.py is exactly u(t / c) when every duration is multiplied by c, so T, the effort and the
limits follow c, c**-3 and c**-p)."""
from dataclasses import replace

import numpy as np
import pytest
from pymoo.problems import get_problem

from wmr_pymoo import WMRProblem
from wmr_pymoo.operators.adaptation import Adaptation
from wmr_pymoo.operators.sampling import CorridorSampling
from wmr_pymoo.operators.time_scaling import (fastest_runs, fastest_scale, scale_limits, time_scaled_trials,
                                             time_structure)


@pytest.fixture(scope="module")
def app1():
    p = WMRProblem("app1")
    X = CorridorSampling()._do(p, 12, random_state=np.random.default_rng(3))
    return p, X, p.evaluate(X, return_as_dictionary=True)


@pytest.fixture(scope="module")
def app3():
    """Corridor paths with durations of 8-12 s (bounds 1-80 s): room to scale both ways."""
    p = WMRProblem("app3")
    rng = np.random.default_rng(3)
    X = CorridorSampling()._do(p, 12, random_state=rng)
    X[:, p.model.n_coord:] = rng.uniform(8.0, 12.0, size=(12, p.scene.segments))
    return p, X, p.evaluate(X, return_as_dictionary=True)


def test_structure_of_a_wmr_problem_and_none_elsewhere(app1):
    p = app1[0]
    st = time_structure(p)
    assert st.start == p.model.n_coord == p.n_var - p.scene.segments  # the durations close the vector
    np.testing.assert_array_equal(st.lo, p.xl[st.start:])
    # speed, acceleration, jerk, torque: c**-1, c**-2, c**-3, c**-2 (v = ds/dt, a, j its derivatives,
    # torque linear in the accelerations); the two clearances do not move
    np.testing.assert_array_equal(st.powers, [1, 2, 3, 2, 0, 0])
    assert time_structure(get_problem("zdt1")) is None and time_structure(get_problem("mw1")) is None


def test_fastest_scale_meets_the_tightest_limit():
    powers = np.array([1.0, 2.0, 3.0, 0.0])
    G = np.array([[np.log(2.0), np.log(9.0), np.log(1.0), 5.0],  # speed 2x too fast: c = 2 (acc: 3)
                  [np.log(0.5), np.log(0.25), np.log(0.125), -1.0]])  # every limit half used: c = 1/2
    np.testing.assert_allclose(fastest_scale(G, powers), [3.0, 0.5], rtol=1e-12)  # acc: sqrt(9) = 3 > 2
    lo, hi = scale_limits(np.array([[2.0, 4.0]]), np.array([1.0, 1.0]), np.array([8.0, 8.0]))
    np.testing.assert_allclose([lo[0], hi[0]], [0.5, 2.0])  # 2 * 0.5 = 1 (lower bound), 4 * 2 = 8 (upper)


def test_scaled_trials_are_the_same_path_on_the_predicted_trade_off(app3):
    p, X, out = app3
    st = time_structure(p)
    trial, c = time_scaled_trials(X, out["G"], np.arange(len(X)), st, 1.5, np.random.default_rng(0), slow=0.5)
    np.testing.assert_array_equal(trial[:, :st.start], X[:, :st.start])  # the path is untouched
    h = X[:, st.start:]
    lo, hi = scale_limits(h, st.lo, st.hi)
    ok = (c > lo * (1 + 1e-12)) & (c < hi * (1 - 1e-12))  # not clipped by a duration bound: exact scaling
    assert ok.sum() >= 4
    np.testing.assert_allclose(trial[ok, st.start:], h[ok] * c[ok, None], rtol=1e-13)
    new = p.evaluate(trial[ok], return_as_dictionary=True)
    F0, G0 = out["F"][ok], out["G"][ok]
    np.testing.assert_allclose(new["F"][:, 0], c[ok] * F0[:, 0], rtol=1e-12)  # T = sum of the durations
    np.testing.assert_allclose(new["F"][:, 1], c[ok] ** -3 * F0[:, 1], rtol=1e-6)  # effort: c * c**-4
    np.testing.assert_allclose(new["G"][:, :4], G0[:, :4] - np.log(c[ok])[:, None] * st.powers[:4], atol=1e-9)
    fast = np.isclose(c[ok], fastest_scale(G0, st.powers), rtol=1e-6)
    assert fast.any()  # at the fastest scale the tightest limit is met, to rounding
    np.testing.assert_allclose(new["G"][fast, :4].max(axis=1), 0.0, atol=1e-8)
    assert np.all(c[ok] >= fastest_scale(G0, st.powers) * (1 - 1e-12))  # never faster than the fastest
    assert not fast.all() and np.all(c[ok] <= 1.5 * fastest_scale(G0, st.powers) * (1 + 1e-9))  # slower: <= spread


def test_fastest_runs_predict_the_evaluated_run_of_trajectories_too_fast_for_their_limits(app3):
    """A trajectory whose durations are too short for its limits (infeasible) has a fastest feasible
    run slower than itself (c > 1): evaluated, it meets every limit with the tightest just met, at the
    T and effort predicted; a trajectory through an obstacle, or whose c_fast leaves the durations'
    bounds, is not kept."""
    from pymoo.optimize import minimize
    from wmr_pymoo.algorithms import HMODE
    p = app3[0]
    st = time_structure(p)
    pop = minimize(p, HMODE(pop_size=30, adaptive=True), ("n_gen", 40), seed=2).pop  # paths that clear
    X, G = pop.get("X", "G")
    out0 = dict(G=G)
    Xf = X.copy()
    Xf[:, st.start:] *= fastest_scale(out0["G"], st.powers)[:, None] / 2  # each run twice too fast
    Xf = Xf[np.all((Xf[:, st.start:] >= st.lo) & (2 * Xf[:, st.start:] <= st.hi), axis=1)]
    out = p.evaluate(Xf, return_as_dictionary=True)
    keep, c, P = fastest_runs(out["F"], out["G"], Xf, st)
    np.testing.assert_allclose(c, 2.0, rtol=1e-9)  # the power laws: twice as slow is just feasible
    clear = np.all(out["G"][:, st.powers == 0] <= 0, axis=1)
    assert np.array_equal(keep, clear) and keep.sum() >= 3
    G_hit = out["G"].copy()
    G_hit[0, -1] = 1e-3  # the same trajectory through an obstacle
    assert not fastest_runs(out["F"], G_hit, Xf, st)[0][0]
    scaled = Xf[keep].copy()
    scaled[:, st.start:] *= c[keep, None]
    new = p.evaluate(scaled, return_as_dictionary=True)
    np.testing.assert_allclose(new["F"], P[keep], rtol=1e-6)  # T c exactly, effort c**-3 (rounding)
    np.testing.assert_allclose(new["G"][:, :4].max(axis=1), 0.0, atol=1e-8)  # the tightest limit just met
    assert np.all(new["G"][:, :4] <= 1e-8)
    narrow = _with_durations_up_to(st, 1.9 * Xf[:, st.start:].max(axis=1).min())  # no room to run twice as slow
    assert not fastest_runs(out["F"], out["G"], Xf, narrow)[0].any()
    F_nan = out["F"].copy()
    F_nan[0] = np.nan
    assert not fastest_runs(F_nan, out["G"], Xf, st)[0][0]


def _with_durations_up_to(st, hi):
    """``st`` with every duration's upper bound ``hi`` (s)."""
    return replace(st, hi=np.full_like(st.hi, hi))


def test_time_scaling_share_is_checked():
    assert Adaptation().time_scaling_size(100) == 20 and Adaptation(time_scaling=0.1).time_scaling_size(30) == 3
    assert Adaptation(time_scaling=0).time_scaling_size(100) == 0
    with pytest.raises(ValueError, match=r"time_scaling must be a number in \[0, 0.5\], got time_scaling=0.6"):
        Adaptation(time_scaling=0.6)
    with pytest.raises(ValueError, match=r"time_scaling_rejected must be a number in \[0, 1\], got time_scaling_rejected=2"):
        Adaptation(time_scaling_rejected=2)
