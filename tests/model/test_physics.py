"""The shared physics (``model/physics.py``) in both namespaces: NumPy and CasADi agree on random
inputs, both match analytic cases, the NumPy namespace gives the package's former arithmetic to the
bit, and the CasADi namespace's smoothed square roots stay within their stated bounds."""
import math

import numpy as np
import pytest

from wmr_pymoo.model import physics
from wmr_pymoo.model.ops import NUMPY

ca = pytest.importorskip("casadi")
from wmr_pymoo.refine.nlp.backend import CASADI, EPS2, CasadiOps  # noqa: E402

EXACT = CasadiOps(eps2=0.0)  # CasADi with NumPy's exact square roots: the two must agree to rounding
RNG = np.random.default_rng(31)


def casadi_values(fn, n_args, args):
    """``fn`` evaluated in CasADi: SX symbols for its ``n_args`` scalar inputs, the Function evaluated
    column by column on ``args`` (n_args arrays of shape (k,)); a list of (k,) arrays, one per output."""
    sym = [ca.SX.sym(f"a{i}") for i in range(n_args)]
    out = fn(*sym)
    out = list(out) if isinstance(out, (list, tuple)) else [out]
    f = ca.Function("f", sym, [ca.SX(o) for o in out])
    res = f.map(len(args[0]))(*[a[None, :] for a in args])
    res = res if isinstance(res, (list, tuple)) else [res]
    return [np.asarray(r).ravel() for r in res]


def assert_agree(fn_numpy, fn_casadi, n_args, args, rtol=1e-12):
    got = casadi_values(fn_casadi, n_args, args)
    want = fn_numpy(*args)
    want = list(want) if isinstance(want, (list, tuple)) else [want]
    assert len(got) == len(want)
    for g, w in zip(got, want):
        w = np.broadcast_to(np.asarray(w, dtype=float), g.shape)
        np.testing.assert_allclose(g, w, rtol=rtol, atol=rtol * max(1.0, float(np.max(np.abs(w)))))


# ------------------------------------------------------------------ NumPy and CasADi agree
K = 400


def test_cubic_and_rational_agree():
    args = [RNG.normal(size=K) for _ in range(8)] + [RNG.uniform(0, 1, K)]
    args[4] = 1.0 + 0.3 * np.abs(args[4])  # the denominator's constant term: W > 0

    def fn(n0, n1, n2, n3, w0, w1, w2, w3, x):
        N = physics.cubic(n0, n1, n2, n3, x)
        W = physics.cubic(w0, 0.1 * w1, 0.1 * w2, 0.1 * w3, x)
        return N + W + physics.rational(N, W)

    assert_agree(fn, fn, 9, args)


def test_power_law_agrees():
    args = [RNG.normal(size=K) for _ in range(6)] + [RNG.uniform(0, 1, K), RNG.uniform(0.5, 4, K)]

    def fn(*a):
        return physics.power_law(list(a[:6]), a[6], a[7])

    assert_agree(fn, fn, 8, args)


def test_kinematics_acceleration_jerk_speed_agree():
    args = [RNG.normal(size=K) for _ in range(6)] + [RNG.uniform(0, 2, K), RNG.normal(size=K), RNG.normal(size=K)]

    def fn(xp):
        def f(x1, y1, x2, y2, x3, y3, s1, s2, s3):
            k = physics.kinematics(xp, x1, y1, x2, y2, x3, y3, s1, s2)
            return (list(k) + [physics.speed(xp, x1, y1, s1), physics.acceleration(x1, x2, s1, s2),
                               physics.jerk(y1, y2, y3, s1, s2, s3)])
        return f

    assert_agree(fn(NUMPY), fn(CASADI), 9, args)


def test_distances_agree_with_exact_square_roots():
    dx, dy = RNG.uniform(-3, 3, K), RNG.uniform(-3, 3, K)
    c, s = math.cos(0.4), math.sin(0.4)
    edges = physics.polygon_edges([[0.0, 0.0], [1.0, 0.2], [1.3, 1.1], [0.1, 1.4], [-0.5, 0.6]])

    def numpy_side(px, py):  # the polygon's edges along the last axis
        return [physics.disc_distance(NUMPY, px, py, 0.7), physics.box_distance(NUMPY, px, py, c, s, 0.8, 0.3),
                physics.polygon_distance(NUMPY, px[:, None], py[:, None], *edges)]

    def casadi_side(px, py):
        return [physics.disc_distance(EXACT, px, py, 0.7), physics.box_distance(EXACT, px, py, c, s, 0.8, 0.3),
                physics.polygon_distance(EXACT, px, py, *[EXACT.constant(e) for e in edges])]

    assert_agree(numpy_side, casadi_side, 2, [dx, dy])


def test_wall_distances_agree():
    # the workspace's walls: plain arithmetic (the NLP's rows) and their least (the search's fmin)
    px, py = RNG.uniform(-1, 5, K), RNG.uniform(-1, 4, K)
    box = (0.0, 4.0, -0.5, 3.0)
    fn = lambda xp: lambda x, y: [*physics.wall_distances(x, y, box), physics.workspace_distance(xp, x, y, box)]  # noqa: E731
    assert_agree(fn(NUMPY), fn(CASADI), 2, [px, py])


def test_smoothed_square_roots_stay_within_their_bound():
    # CASADI's hypot and sqrt0 are sqrt(. + EPS2): at most sqrt(EPS2) = 1e-7 m above the exact value
    # where the distance vanishes, and EPS2 / (2 d) above it at a distance d; their derivatives finite
    dx = np.concatenate([[0.0], np.geomspace(1e-9, 3.0, K - 1)])
    dy = np.zeros(K)
    exact = physics.disc_distance(NUMPY, dx, dy, 0.0)
    smooth = casadi_values(lambda a, b: physics.disc_distance(CASADI, a, b, 0.0), 2, [dx, dy])[0]
    ulp = np.spacing(np.maximum(exact, 1e-300))
    assert np.all(smooth >= exact - ulp)
    assert np.all(smooth - exact <= np.minimum(math.sqrt(EPS2), EPS2 / (2 * np.maximum(exact, 1e-300))) + 2 * ulp)
    assert smooth[0] == pytest.approx(math.sqrt(EPS2), rel=1e-12)
    x = ca.SX.sym("x")
    grad = ca.Function("g", [x], [ca.gradient(CASADI.sqrt0(x * x), x)])
    assert float(grad(0.0)) == 0.0 and math.isfinite(float(ca.Function("g", [x], [ca.gradient(CASADI.sqrt0(x), x)])(0.0)))


# ------------------------------------------------------------------ analytic cases
def test_cubic_derivatives_of_a_known_cubic():
    x = np.linspace(0, 1, 11)
    c, c1, c2, c3 = physics.cubic(1.0, -2.0, 0.5, 3.0, x)
    np.testing.assert_allclose(c, 1 - 2 * x + 0.5 * x ** 2 + 3 * x ** 3, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(c1, -2 + x + 9 * x ** 2, rtol=1e-15, atol=1e-15)
    np.testing.assert_allclose(c2, 1 + 18 * x, rtol=1e-15, atol=1e-15)
    assert c3 == 18.0


def test_rational_derivatives_of_one_over_one_plus_x():
    # C = 1 / (1 + x): C^(k) = (-1)^k k! / (1 + x)^(k + 1)
    x = np.linspace(0, 1, 9)
    N = physics.cubic(1.0, 0.0, 0.0, 0.0, x)
    W = physics.cubic(1.0, 1.0, 0.0, 0.0, x)
    for k, Ck in enumerate(physics.rational(N, W)):
        np.testing.assert_allclose(Ck, (-1) ** k * math.factorial(k) / (1 + x) ** (k + 1), rtol=1e-14)


def test_power_law_of_a_quadratic():
    # xi = x^2 on a span of h = 2 s: u' = 2 x / h, u'' = 2 / h^2, u''' = 0
    x = np.linspace(0, 1, 5)
    xi, s1, s2, s3 = physics.power_law([0.0, 0.0, 1.0], x, 2.0)
    np.testing.assert_allclose(xi, x ** 2)
    np.testing.assert_allclose(s1, x)
    np.testing.assert_allclose(s2, 0.5)
    np.testing.assert_allclose(s3, 0.0)


def test_kinematics_on_a_circle():
    # P(u) = R (cos u, sin u): heading u + pi/2, v = R u', omega = u', vdot = R u'', omegadot = u''
    R, u = 2.5, np.linspace(-3, 3, 13)
    s1, s2, s3 = 0.7 + 0 * u, 0.2 + 0 * u, -0.1 + 0 * u
    d1 = R * np.stack([-np.sin(u), np.cos(u)], -1)
    d2 = R * np.stack([-np.cos(u), -np.sin(u)], -1)
    d3 = R * np.stack([np.sin(u), -np.cos(u)], -1)
    k = physics.kinematics(NUMPY, *d1.T, *d2.T, *d3.T, s1, s2)
    np.testing.assert_allclose(np.cos(k.theta), np.cos(u + np.pi / 2), atol=1e-14)
    np.testing.assert_allclose(np.sin(k.theta), np.sin(u + np.pi / 2), atol=1e-14)
    np.testing.assert_allclose(k.v, R * s1)
    np.testing.assert_allclose(k.omega, s1)
    np.testing.assert_allclose(k.vdot, R * s2, atol=1e-14)
    np.testing.assert_allclose(k.omegadot, s2, atol=1e-14)
    # |p''|^2 = (R u'^2)^2 + (R u'')^2 (centripetal and tangential); p''' by finite differences in t below
    acc = physics.acceleration(d1, d2, s1[:, None], s2[:, None])
    np.testing.assert_allclose(np.hypot(*acc.T), R * np.hypot(s1 ** 2, s2))
    assert physics.jerk(d1, d2, d3, s1[:, None], s2[:, None], s3[:, None]).shape == d1.shape


def test_jerk_and_acceleration_are_the_time_derivatives_of_a_path():
    # p(t) = P(u(t)) with P(u) = (u^3, sin u) and u(t) = t + t^2 / 4: central differences in t
    def P(u, k):
        return [np.array([u ** 3, np.sin(u)]), np.array([3 * u ** 2, np.cos(u)]), np.array([6 * u, -np.sin(u)]),
                np.array([6.0, -np.cos(u)])][k]

    def u(t):
        return t + t * t / 4, 1 + t / 2, 0.5, 0.0

    t, e = 0.8, 1e-4
    xi, s1, s2, s3 = u(t)
    vel = lambda tt: P(u(tt)[0], 1) * u(tt)[1]  # noqa: E731
    acc = lambda tt: physics.acceleration(P(u(tt)[0], 1), P(u(tt)[0], 2), u(tt)[1], u(tt)[2])  # noqa: E731
    np.testing.assert_allclose(acc(t), (vel(t + e) - vel(t - e)) / (2 * e), rtol=1e-7)
    np.testing.assert_allclose(physics.jerk(P(xi, 1), P(xi, 2), P(xi, 3), s1, s2, s3),
                               (acc(t + e) - acc(t - e)) / (2 * e), rtol=1e-7)


def test_distances_of_known_points():
    assert physics.disc_distance(NUMPY, 3.0, 4.0, 1.0) == 4.0
    # box of half sizes (2, 1), rotated by 90 degrees: its x extent is 1, its y extent 2
    box = lambda dx, dy: physics.box_distance(NUMPY, dx, dy, 0.0, 1.0, 2.0, 1.0)  # noqa: E731
    assert box(0.0, 0.0) == -1.0  # the centre: depth to the nearest (long) face
    assert box(0.0, 3.0) == 1.0 and box(4.0, 0.0) == 3.0
    assert box(4.0, 6.0) == pytest.approx(5.0)  # beyond the corner (1, 2): (3, 4)
    unit = physics.polygon_edges([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    poly = lambda px, py: float(physics.polygon_distance(NUMPY, np.array([[px]]), np.array([[py]]), *unit)[0])  # noqa: E731
    assert poly(0.5, 0.5) == -0.5 and poly(0.5, 0.9) == pytest.approx(-0.1)
    assert poly(2.0, 0.5) == 1.0 and poly(4.0, 5.0) == 5.0


def test_wall_distances_of_known_points():
    box = (0.0, 4.0, 0.0, 3.0)
    # (1, 0.5): 1 from x_min, 3 from x_max, 0.5 from y_min, 2.5 from y_max; the nearest is y_min
    assert physics.wall_distances(1.0, 0.5, box) == (1.0, 3.0, 0.5, 2.5)
    assert physics.workspace_distance(NUMPY, 1.0, 0.5, box) == 0.5
    # outside, beyond x_min by 0.2: minus the overshoot; beyond a corner, the larger overshoot
    assert physics.workspace_distance(NUMPY, -0.2, 1.0, box) == pytest.approx(-0.2)
    assert physics.workspace_distance(NUMPY, 4.3, -0.1, box) == pytest.approx(-0.3)
    # a disc of radius R fits in the box exactly where the distance is >= R: (0.22, 1.5) touches x_min
    assert physics.workspace_distance(NUMPY, 0.22, 1.5, box) - 0.22 == 0.0


# ------------------------------------------------------------------ NumPy: the former arithmetic, to the bit
def test_numpy_box_and_polygon_equal_the_former_formulas_to_the_bit():
    dx, dy = RNG.uniform(-3, 3, K), RNG.uniform(-3, 3, K)
    c, s, hw, hh = math.cos(0.3), math.sin(0.3), 1.2, 0.4
    qx, qy = np.abs(c * dx + s * dy) - hw, np.abs(-s * dx + c * dy) - hh
    former = np.where((qx <= 0) & (qy <= 0), np.maximum(qx, qy), np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0)))
    assert np.array_equal(physics.box_distance(NUMPY, dx, dy, c, s, hw, hh), former)
    V = np.array([[0.0, 0.0], [1.0, 0.2], [1.3, 1.1], [0.1, 1.4], [-0.5, 0.6]])
    px, py = dx[:, None], dy[:, None]
    ax, ay = V[:, 0], V[:, 1]
    ex, ey = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
    length2 = ex * ex + ey * ey
    rx, ry = px - ax, py - ay
    side = np.max((rx * ey - ry * ex) * (1.0 / np.sqrt(length2)), axis=-1)
    f = np.clip((rx * ex + ry * ey) / length2, 0.0, 1.0)
    former = np.where(side <= 0.0, side, np.sqrt(np.min((rx - f * ex) ** 2 + (ry - f * ey) ** 2, axis=-1)))
    assert np.array_equal(physics.polygon_distance(NUMPY, px, py, *physics.polygon_edges(V)), former)


def test_wheel_speeds_of_a_straight_run_and_of_a_spin_in_place():
    b, r = 0.08, 0.033
    # straight at v: both wheels at v / r
    right, left = physics.wheel_speeds(np.array([0.22]), np.array([0.0]), b, r)
    assert right[0] == left[0] == pytest.approx(0.22 / 0.033, rel=1e-15)
    # a spin in place at omega (v = 0): the wheels at +-b omega / r, the right one forward for omega > 0
    right, left = physics.wheel_speeds(np.array([0.0]), np.array([2.0]), b, r)
    assert right[0] == pytest.approx(0.08 * 2.0 / 0.033, rel=1e-15) and left[0] == -right[0]
    # and the two namespaces agree on random inputs
    args = [RNG.uniform(0.0, 1.0, 50), RNG.uniform(-3.0, 3.0, 50)]
    assert_agree(lambda v, w: physics.wheel_speeds(v, w, b, r), lambda v, w: physics.wheel_speeds(v, w, b, r), 2, args)


def test_motor_lines_bound_the_torque_speed_sum_of_either_sign():
    tau, w = RNG.uniform(-2.0, 2.0, 200), RNG.uniform(-8.0, 8.0, 200)
    lines = physics.motor_lines(tau, w, 1.4, 6.0)
    # |a| + |b| = max(|a + b|, |a - b|): the two smooth lines in [-1, 1] are the motor's limit
    np.testing.assert_allclose(np.maximum(np.abs(lines[0]), np.abs(lines[1])), np.abs(tau) / 1.4 + np.abs(w) / 6.0,
                               rtol=1e-14)
    # on the line tau = tau_stall (1 - omega / omega_nl) the larger magnitude is exactly 1
    on = physics.motor_lines(1.4 * (1 - 2.0 / 6.0), 2.0, 1.4, 6.0)
    assert max(abs(on[0]), abs(on[1])) == pytest.approx(1.0, rel=1e-15)
    assert_agree(lambda t, s: physics.motor_lines(t, s, 1.4, 6.0), lambda t, s: physics.motor_lines(t, s, 1.4, 6.0),
                 2, [tau, w])
