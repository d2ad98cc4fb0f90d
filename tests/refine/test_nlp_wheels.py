"""The NLP's rows of the wheel-speed, turn-rate and motor limits (``nlp.optional_rows``) against the
NumPy model's quantities at the same samples, and the margins they share (``sweep.fold_excess``)."""
from dataclasses import replace

import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from wmr_pymoo.model.robot import Limits, RobotParams  # noqa: E402
from wmr_pymoo.model.timelaw import PiecewiseLaw  # noqa: E402
from wmr_pymoo.refine.nlp import OPTIONAL_MARGIN, NLPFormulation  # noqa: E402
from wmr_pymoo.refine.nlp.formulation import scene_parameters  # noqa: E402
from wmr_pymoo.refine.sweep import fold_excess  # noqa: E402
from wmr_pymoo.trajectory import Trajectory, TrajectoryModel  # noqa: E402
from wmr_pymoo.world.geometry import CircleObstacle  # noqa: E402
from wmr_pymoo.world.scene import Scene  # noqa: E402

ROBOT = replace(RobotParams(), wheel_speed_max=1.5, motor_no_load_speed=2.5)
LIMITS = Limits(v_max=0.3, a_max=0.2, j_max=0.5, omega_max=0.4)


def field(robot=ROBOT, limits=LIMITS):
    return Scene(name="field", robot=robot, limits=limits, workspace=(-1.0, 3.0, -2.0, 2.0),
                 start=np.array([0.0, 0.0]), goal=np.array([2.0, 0.0]),
                 obstacles=(CircleObstacle("c", np.array([1.0, 1.2]), 0.2),))


def rows_at(nlp, ctrl, law, margins=(0.0,) * 5):
    """The NLP's per-sample rows (S m, rows per sample) at a trajectory, the margins given."""
    g = ca.Function("g", [nlp._x, nlp._p], [nlp._g])
    p = np.concatenate([[law.T], ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), margins])
    values = np.array(g(nlp.pack(ctrl, law), p)).ravel()
    n = nlp._n_span_rows // nlp.m
    return values[:nlp._n_span_rows * nlp.S].reshape(nlp.S * nlp.m, n)


def test_optional_rows_are_the_numpy_models_wheel_speeds_turn_rate_and_motor_lines():
    sc = field()
    S, m = 4, 7
    weights = (1.0,) * (S + 3)
    nlp = NLPFormulation(sc, S, weights, m=m)
    x = np.linspace(0.0, 2.0, S + 3)
    ctrl = np.column_stack([x, 0.4 * np.sin(np.pi * x)])
    law = PiecewiseLaw.from_durations(np.full(S, 5.0))
    rows = rows_at(nlp, ctrl, law)
    assert rows.shape[1] == 5 + 2 + 1 + 4 + 1  # the five limits, 2 wheels, turn, 2 x 2 motor lines, 1 disc
    # the NumPy trajectory at the NLP's sample times (every span at both ends: spans major)
    t = (np.concatenate([[0.0], np.cumsum(law.h)[:-1]])[:, None] + law.h[:, None] * np.linspace(0, 1, m)).ravel()
    t = np.minimum(t, law.T)
    model = TrajectoryModel(sc, spans=(S, weights))
    s = Trajectory.from_law(model, ctrl, law).sample(t)
    right, left = s.omega_right, s.omega_left
    want = np.column_stack([right / 1.5, left / 1.5, s.omega / 0.4,
                            s.tau_r / 1.0 + right / 2.5, s.tau_r / 1.0 - right / 2.5,
                            s.tau_l / 1.0 + left / 2.5, s.tau_l / 1.0 - left / 2.5])
    # inside the spans (at a knot the NLP's span-end sample is its own span's, the NumPy sample the
    # next span's: the paper's law on equal durations has a torque step there)
    inner = np.tile(np.arange(m), S) % (m - 1) != 0
    np.testing.assert_allclose(rows[inner, 5:12], want[inner], rtol=1e-9, atol=1e-9)
    np.testing.assert_allclose(rows[:, 5:8], want[:, :3], rtol=1e-9, atol=1e-9)  # speeds: continuous
    # the rows' bounds: [-1, 1] each
    lbg = nlp._lbg[:nlp._n_span_rows].reshape(m, -1)
    ubg = nlp._ubg[:nlp._n_span_rows].reshape(m, -1)
    assert np.all(lbg[:, 5:12] == -1.0) and np.all(ubg[:, 5:12] == 1.0)
    # each row scales with the margin it shares: the speed's for the wheels and the turn, the torque's
    # for the motor
    scaled = rows_at(nlp, ctrl, law, margins=(0.1, 0.0, 0.0, 0.2, 0.0))
    np.testing.assert_allclose(scaled[:, 5:8], 1.1 * rows[:, 5:8], rtol=1e-12)
    np.testing.assert_allclose(scaled[:, 8:12], 1.2 * rows[:, 8:12], rtol=1e-12)
    assert OPTIONAL_MARGIN == {"wheel_speed": 0, "turn_rate": 0, "motor": 3}


def test_without_the_keys_the_nlp_has_the_five_limit_rows_only():
    nlp = NLPFormulation(field(robot=RobotParams(), limits=Limits(0.3, 0.2, 0.5)), 3, (1.0,) * 6, m=5)
    assert nlp._n_span_rows == (5 + 1) * 5


def test_fold_excess_raises_the_margin_an_optional_limit_shares():
    excess = np.array([1.0, 1.2, 1.0, 1.05, 1.3, 1.1, 1.4])  # four, then wheel_speed, turn_rate, motor
    np.testing.assert_allclose(fold_excess(excess, ("wheel_speed", "turn_rate", "motor")), [1.3, 1.2, 1.0, 1.4])
    np.testing.assert_allclose(fold_excess(excess[:5], ("turn_rate",)), [1.3, 1.2, 1.0, 1.05])
    np.testing.assert_allclose(fold_excess(excess[:4], ()), excess[:4])


def test_the_optional_rows_derivatives_match_central_differences():
    # CasADi differentiates the rows; central differences along random directions are the independent
    # check (the rows are smooth: polynomials and quotients of the path's and the law's coefficients)
    sc = field()
    S, m = 3, 5
    nlp = NLPFormulation(sc, S, (1.0,) * (S + 3), m=m)
    x_ = np.linspace(0.0, 2.0, S + 3)
    ctrl = np.column_stack([x_, 0.4 * np.sin(np.pi * x_)])
    law = PiecewiseLaw.from_durations(np.full(S, 5.0))
    n_rows = nlp._n_span_rows // m
    pick = np.zeros((S * m, n_rows), bool)
    pick[:, 5:12] = True  # the optional rows of every sample
    idx = np.flatnonzero(pick.ravel())
    g = ca.Function("g", [nlp._x, nlp._p], [nlp._g[idx.tolist()]])
    J = ca.Function("J", [nlp._x, nlp._p], [ca.jacobian(nlp._g[idx.tolist()], nlp._x)])
    x0 = nlp.pack(ctrl, law)
    p = np.concatenate([[law.T], ctrl[1:-1].T.ravel(), scene_parameters(sc), [0.01, 0.01, 0.01, 0.01, 0.0]])
    rng = np.random.default_rng(7)
    Jx = np.array(J(x0, p))
    for _ in range(3):
        d = rng.standard_normal(x0.size) * np.maximum(np.abs(x0), 1e-2)
        eps = 1e-6
        fd = (np.array(g(x0 + eps * d, p)) - np.array(g(x0 - eps * d, p))).ravel() / (2 * eps)
        np.testing.assert_allclose(Jx @ d, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
