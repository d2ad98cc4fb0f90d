"""Wheel torques (eq. 19-20) and path kinematics against hand computations."""
import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams, path_kinematics, wheel_torques


def test_torques_by_hand():
    r = RobotParams()  # m 5, r 0.15, b 0.05, I 26
    # m r / 2 = 0.375; r I / (2 b) = 0.15 * 26 / 0.1 = 39
    tr, tl = wheel_torques(r, np.array([0.2]), np.array([0.01]))
    assert tr[0] == pytest.approx(0.375 * 0.2 + 39 * 0.01)
    assert tl[0] == pytest.approx(0.375 * 0.2 - 39 * 0.01)


def test_circle_at_constant_rate():
    # P(u) = R (cos u, sin u), u(t) = w t: v = R w, omega = w, vdot = 0, omegadot = 0,
    # |p''| = R w^2 (centripetal), |p'''| = R w^3
    R, w = 2.0, 0.3
    u = np.linspace(0, 1, 7)
    d1 = R * np.stack([-np.sin(u), np.cos(u)], -1)
    d2 = R * np.stack([-np.cos(u), -np.sin(u)], -1)
    d3 = R * np.stack([np.sin(u), -np.cos(u)], -1)
    one = np.ones_like(u)
    k = path_kinematics(d1, d2, d3, w * one, 0 * one, 0 * one)
    np.testing.assert_allclose(k.v, R * w)
    np.testing.assert_allclose(k.omega, w)
    np.testing.assert_allclose(k.vdot, 0, atol=1e-14)
    np.testing.assert_allclose(k.omegadot, 0, atol=1e-14)
    np.testing.assert_allclose(k.acc, R * w ** 2)
    np.testing.assert_allclose(k.jerk, R * w ** 3)
    np.testing.assert_allclose(np.unwrap(k.theta), u + np.pi / 2)


def test_matches_paper_equations_when_moving():
    # eq. (7), (9), (10) from the time derivatives of p directly (valid where v > 0)
    rng = np.random.default_rng(2)
    d1, d2, d3 = rng.normal(size=(3, 20, 2))
    s1, s2, s3 = rng.uniform(0.1, 1, 20), rng.normal(size=20), rng.normal(size=20)
    k = path_kinematics(d1, d2, d3, s1, s2, s3)
    pd = d1 * s1[:, None]
    pdd = d2 * (s1 ** 2)[:, None] + d1 * s2[:, None]
    v = np.hypot(pd[:, 0], pd[:, 1])
    np.testing.assert_allclose(k.v, v)
    np.testing.assert_allclose(k.vdot, (pd * pdd).sum(1) / v)
    np.testing.assert_allclose(k.omega, (pd[:, 0] * pdd[:, 1] - pd[:, 1] * pdd[:, 0]) / v ** 2)


def test_omegadot_is_derivative_of_omega():
    # along a NURBS-like smooth curve with a smooth time law, omegadot = d omega / dt numerically
    t = np.linspace(0.5, 1.5, 5)
    h = 1e-6

    def kin(t):
        u = t ** 2 / 2 + t  # u' = t + 1, u'' = 1, u''' = 0
        d1 = np.stack([np.cos(u), 2 * np.cos(2 * u)], -1)  # P = (sin u, sin 2u)
        d2 = np.stack([-np.sin(u), -4 * np.sin(2 * u)], -1)
        d3 = np.stack([-np.cos(u), -8 * np.cos(2 * u)], -1)
        return path_kinematics(d1, d2, d3, t + 1, np.ones_like(t), np.zeros_like(t))
    num = (kin(t + h).omega - kin(t - h).omega) / (2 * h)
    np.testing.assert_allclose(kin(t).omegadot, num, rtol=1e-5)
    numv = (kin(t + h).v - kin(t - h).v) / (2 * h)
    np.testing.assert_allclose(kin(t).vdot, numv, rtol=1e-5)


def test_degenerate_tangent_gives_finite_values():
    z = np.zeros((3, 2))
    k = path_kinematics(z, z, z, np.ones(3), np.ones(3), np.ones(3))
    for f in ("theta", "v", "omega", "vdot", "omegadot", "acc", "jerk"):
        assert np.all(np.isfinite(getattr(k, f)))


@pytest.mark.parametrize("kw,key", [({"mass": 0}, "robot.mass"), ({"radius": float("nan")}, "robot.radius"),
                                    ({"inertia": -1}, "robot.inertia")])
def test_bad_robot_parameters(kw, key):
    with pytest.raises(ValueError, match=key):
        RobotParams(**kw)


def test_bad_limits():
    with pytest.raises(ValueError, match="limits.j_max"):
        Limits(1.0, 1.0, 0.0)


@pytest.mark.parametrize("kw,key", [({"wheel_radius": 1e308}, "robot.wheel_radius"), ({"tau_max": 1e-300}, "robot.tau_max"),
                                    ({"tau_max": 1e308}, "robot.tau_max"), ({"inertia": 1e300}, "robot.inertia"),
                                    ({"mass": True}, "robot.mass")])
def test_extreme_robot_parameters_are_refused(kw, key):
    # before: accepted, and the objectives became NaN or inf (issue 13, items 10-11)
    with pytest.raises(ValueError, match=rf"^{key}: expected a number"):
        RobotParams(**kw)


def test_extreme_limits_are_refused_and_the_range_ends_accepted():
    with pytest.raises(ValueError, match=r"^limits.v_max: expected a number in \[0.0001, 100\] m/s \(got 1e\+300\)"):
        Limits(1e300, 1.0, 1.0)
    assert Limits(1e-4, 1e3, 1e5).j_max == 1e5
