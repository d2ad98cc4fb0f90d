"""The refinement NLP's clearance rows of an obstacle that follows a track (``formulation.track_function``,
a CasADi linear interpolant): its values against the NumPy track (``ObstacleTrack.position``, np.interp),
the hold at both ends, a track of a constant velocity against the ``velocity`` obstacle's rows, and
the derivatives against central differences."""
import dataclasses

import numpy as np
import pytest

ca = pytest.importorskip("casadi")

from wmr_pymoo.model.robot import Limits, RobotParams  # noqa: E402
from wmr_pymoo.model.timelaw import PiecewiseLaw  # noqa: E402
from wmr_pymoo.refine.nlp import NLPFormulation  # noqa: E402
from wmr_pymoo.refine.nlp.formulation import _signed_distance, scene_parameters, track_function  # noqa: E402
from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices  # noqa: E402
from wmr_pymoo.world.scene import Scene  # noqa: E402
from wmr_pymoo.world.tracks import ObstacleTrack  # noqa: E402

# a walk with a bend, a stop and irregular sample times (no two segments alike)
TRACK = ObstacleTrack([0.5, 2.0, 3.1, 5.0, 6.0, 9.5], [[1.0, 1.2], [1.1, 0.9], [1.4, 0.8], [1.4, 0.8], [1.2, 0.4],
                                                    [0.6, 0.3]])


def scene_with(*obstacles):
    return Scene(name="tracks", robot=RobotParams(), limits=Limits(v_max=0.3, a_max=0.2, j_max=0.5),
                 workspace=(-1.0, 3.0, -2.0, 2.0), start=np.array([0.0, 0.0]), goal=np.array([2.0, 0.0]),
                 obstacles=tuple(obstacles))


@pytest.mark.parametrize("even", [False, True])  # bisection, and the exact lookup of evenly spaced samples
def test_the_interpolant_is_the_numpy_track_and_holds_at_both_ends(even):
    track = ObstacleTrack(np.linspace(0.5, 9.5, 6), TRACK.xy) if even else TRACK
    s = ca.SX.sym("t")
    p = track_function(track, "walk")(s)
    position = ca.Function("p", [s], [p])
    t = np.concatenate([np.linspace(-5.0, 15.0, 401), track.t])  # before, on, at the samples, after
    got = np.array(position.map(len(t))(t[None])).T
    np.testing.assert_allclose(got, track.position(t), rtol=0, atol=1e-15)
    # exact slopes inside the segments, zero second derivative, zero slope where held
    d1 = ca.Function("d1", [s], [ca.jacobian(p[0], s)])
    d2 = ca.Function("d2", [s], [ca.hessian(p[0], s)[0]])
    for k in range(track.n_samples - 1):
        mid = 0.5 * (track.t[k] + track.t[k + 1])
        slope = (track.xy[k + 1, 0] - track.xy[k, 0]) / (track.t[k + 1] - track.t[k])
        assert float(d1(mid)) == pytest.approx(slope, rel=1e-12, abs=1e-15)
        assert float(d2(mid)) == 0.0
    assert float(d1(-3.0)) == 0.0 and float(d1(20.0)) == 0.0


# the walk's headings: turning by up to 1.2 rad, through +-pi (unwrapped: a small step, not a jump)
TURNING = ObstacleTrack(TRACK.t, TRACK.xy, np.array([3.0, -3.1, -2.5, -2.5, -2.0, -1.9]))


@pytest.mark.parametrize("kind", ["circle", "rectangle", "polygon", "turning rectangle", "turning polygon"])
def test_the_signed_distance_of_a_tracked_obstacle_is_the_numpy_one(kind):
    track = TURNING if kind.startswith("turning") else TRACK
    if kind == "turning rectangle":
        ob = PolygonObstacle("r", rectangle_vertices(TRACK.origin, (0.3, 0.2), 25.0), track=track)
    elif kind == "turning polygon":
        ob = PolygonObstacle("p", TRACK.origin + np.array([[0.0, 0.0], [0.3, -0.1], [0.2, 0.25]]), track=track)
    elif kind == "circle":
        ob = CircleObstacle("c", TRACK.origin.copy(), 0.2, track=TRACK)
    elif kind == "rectangle":
        ob = PolygonObstacle("r", rectangle_vertices(TRACK.origin, (0.3, 0.2), 25.0), track=TRACK)
    else:
        ob = PolygonObstacle("p", TRACK.origin + np.array([[0.0, 0.0], [0.3, -0.1], [0.2, 0.25]]), track=TRACK)
    px, py, t = ca.SX.sym("px"), ca.SX.sym("py"), ca.SX.sym("t")
    at = track_function(track, "walk")
    f = ca.Function("d", [px, py, t], [_signed_distance(ob, px, py, t, at)])
    assert ob.turning == kind.startswith("turning")
    rng = np.random.default_rng(5)
    P = rng.uniform([-0.5, -0.5], [2.5, 2.0], (300, 2))
    T = rng.uniform(-1.0, 12.0, 300)
    got = np.array(f(P[:, 0], P[:, 1], T)).ravel()
    # independent: the obstacle's exact NumPy distance to its vertices placed at each time
    want = np.array([PolygonObstacle("at t", ob.at(tk)).signed_distance(P[k:k + 1])[0] if ob.kind == "polygon"
                     else np.linalg.norm(P[k] - ob.at(tk)) - ob.radius for k, tk in enumerate(T)])
    # the NLP's square roots are smoothed, sqrt(x + 1e-14) (backend.EPS2): up to 1e-7 m off inside a
    # rectangle, where the depth's root is of 0; exact to rounding elsewhere
    outside = want > 1e-3
    np.testing.assert_allclose(got[outside], want[outside], rtol=0, atol=1e-9)
    np.testing.assert_allclose(got, want, rtol=0, atol=1.01e-7)
    assert np.any(want < 0) and np.any(outside)  # points inside and outside the moving obstacle


def rows_function(nlp):
    return ca.Function("g", [nlp._x, nlp._p], [nlp._g]), ca.Function("J", [nlp._x, nlp._p], [ca.jacobian(nlp._g, nlp._x)])


def trajectory(S):
    x = np.linspace(0.0, 2.0, S + 3)
    ctrl = np.column_stack([x, 0.5 * np.sin(np.pi * x)])
    # spans of 2.6 s: their ends (2.6, 5.2, 7.8 s) are none of the track's sample times, where its
    # derivative in t is one-sided
    return ctrl, PiecewiseLaw.from_durations(np.full(S, 2.6))


def test_a_track_of_a_constant_velocity_gives_the_velocity_obstacles_rows():
    v = np.array([0.05, -0.08])
    moving = CircleObstacle("c", np.array([1.0, 1.2]), 0.2, velocity=v)
    t = np.linspace(-1.0, 40.0, 1000)
    tracked = dataclasses.replace(moving, velocity=np.zeros(2), track=ObstacleTrack(t, moving.center + t[:, None] * v))
    S, m = 3, 5
    ctrl, law = trajectory(S)
    values = []
    for ob in (moving, tracked):
        nlp = NLPFormulation(scene_with(ob), S, (1.0,) * (S + 3), m=m)
        g, _ = rows_function(nlp)
        p = np.concatenate([[law.T], ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), [0.0, 0.0, 0.0, 0.0, 0.01]])
        values.append(np.array(g(nlp.pack(ctrl, law), p)).ravel())
    np.testing.assert_allclose(values[1], values[0], rtol=0, atol=1e-12)


def test_the_rows_derivatives_match_central_differences():
    # the clearance rows of a tracked disc and a tracked rectangle: CasADi's Jacobian against central
    # differences along random directions (off the sample times the rows are smooth in the variables;
    # the directions are random, so a difference step meets a kink with probability ~ 1e-6)
    obstacles = (CircleObstacle("c", TRACK.origin.copy(), 0.2, track=TRACK),
                 PolygonObstacle("r", rectangle_vertices(TRACK.origin + [0.3, -0.6], (0.3, 0.2), 25.0), track=TRACK),
                 PolygonObstacle("turning", rectangle_vertices(TRACK.origin, (0.5, 0.2), 0.0), track=TURNING))
    S, m = 3, 5
    nlp = NLPFormulation(scene_with(*obstacles), S, (1.0,) * (S + 3), m=m)
    ctrl, law = trajectory(S)
    n_rows = nlp._n_span_rows // m
    pick = np.zeros((S * m, n_rows), bool)
    pick[:, -3:] = True  # the three clearance rows of every sample
    idx = np.flatnonzero(pick.ravel()).tolist()
    g = ca.Function("g", [nlp._x, nlp._p], [nlp._g[idx]])
    J = ca.Function("J", [nlp._x, nlp._p], [ca.jacobian(nlp._g[idx], nlp._x)])
    x0 = nlp.pack(ctrl, law)
    p = np.concatenate([[law.T], ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), [0.01, 0.01, 0.01, 0.01, 0.0]])
    Jx = np.array(J(x0, p))
    assert np.count_nonzero(Jx[:, S * 0 + 2 * nlp.n_free:2 * nlp.n_free + S]) > 0  # the durations move the obstacle's time
    rng = np.random.default_rng(11)
    for _ in range(4):
        d = rng.standard_normal(x0.size) * np.maximum(np.abs(x0), 1e-2)
        eps = 1e-6
        fd = (np.array(g(x0 + eps * d, p)) - np.array(g(x0 - eps * d, p))).ravel() / (2 * eps)
        np.testing.assert_allclose(Jx @ d, fd, rtol=1e-6, atol=1e-7 * np.abs(fd).max())


@pytest.mark.parametrize("compiled", [False, pytest.param(True, marks=pytest.mark.slow)])  # a compile: slow lane
def test_the_hessian_ipopt_is_given_matches_differences_of_the_gradient(tmp_path, monkeypatch, compiled):
    # the block-assembled Hessian of the Lagrangian (``NLPDerivatives``: the interpolant's second
    # derivative is zero off the sample times) against central differences of CasADi's gradient of the
    # whole Lagrangian, at a trajectory that passes near the tracked disc and a turning rectangle (its
    # rows hold cos and sin of the interpolated heading), random multipliers
    from wmr_pymoo.refine.nlp.derivatives import NLPDerivatives
    S, m = 3, 5
    scene = scene_with(CircleObstacle("c", TRACK.origin.copy(), 0.2, track=TRACK),
                       PolygonObstacle("turning", rectangle_vertices(TRACK.origin, (0.5, 0.2), 0.0), track=TURNING))
    nlp = NLPDerivatives(scene, S, (1.0,) * (S + 3), m=m)
    prob = nlp.problem()
    lam_g = ca.MX.sym("lam_g", prob["g"].shape[0])
    lagrangian = 1.3 * prob["f"] + ca.dot(lam_g, prob["g"])
    grad = ca.Function("grad", [prob["x"], prob["p"], lam_g], [ca.gradient(lagrangian, prob["x"])])
    ctrl, law = trajectory(S)
    x0 = nlp.pack(ctrl, law)
    p = np.concatenate([[law.T], ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), [0.01, 0.02, 0.03, 0.04, 0.05],
                        [0.3, 2.0]])
    rng = np.random.default_rng(2)
    lg = rng.standard_normal(prob["g"].shape[0])
    if compiled:
        monkeypatch.setenv("WMR_PYMOO_CACHE", str(tmp_path))
        monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")
        H_fun = nlp.derivatives()[0]
    else:
        H_fun = nlp.hessian_function(False)
    H = np.array(ca.densify(H_fun(x0, p, 1.3, lg)))
    H = np.triu(H) + np.triu(H, 1).T  # the upper triangle is given
    eps = 1e-6
    for _ in range(3):
        d = rng.standard_normal(x0.size) * np.maximum(np.abs(x0), 1e-2)
        fd = (np.array(grad(x0 + eps * d, p, lg)) - np.array(grad(x0 - eps * d, p, lg))).ravel() / (2 * eps)
        np.testing.assert_allclose(H @ d, fd, rtol=1e-5, atol=1e-6 * np.abs(fd).max())
