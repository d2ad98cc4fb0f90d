"""The refinement NLP against analytic optima of a straight rest-to-rest motion, and its invariants."""
import math
import shutil

import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.trajectory import Trajectory, TrajectoryModel
from wmr_pymoo.refine import sweep_times
from wmr_pymoo.refine.nlp import TrajectoryNLP, bernstein_to_power
from wmr_pymoo.refine.starts import refined_weights, straight_line
from wmr_pymoo.world.geometry import CircleObstacle
from wmr_pymoo.world.scene import Scene

D = 2.0  # m, start to goal
LIMITS = Limits(v_max=0.3, a_max=0.2, j_max=0.5)


def open_field(obstacles=()):
    return Scene(name="field", robot=RobotParams(), limits=LIMITS, workspace=(-1.0, 3.0, -2.0, 2.0),
                 start=np.array([0.0, 0.0]), goal=np.array([D, 0.0]), obstacles=tuple(obstacles))


def jerk_limited_min_time(d, v, a, j):
    """Least time of a rest-to-rest straight motion over d with |v| <= v, |a| <= a, |j| <= j (zero
    acceleration at both ends): the classic seven-phase profile (Biagiotti and Melchiorri, 2008, 3.4)."""
    def accel(vp):  # time and distance to reach speed vp from rest, jerk-limited
        if vp * j >= a * a:
            t = vp / a + a / j
        else:
            t = 2.0 * math.sqrt(vp / j)
        return t, 0.5 * vp * t
    t_a, d_a = accel(v)
    if 2.0 * d_a <= d:
        return 2.0 * t_a + (d - 2.0 * d_a) / v
    lo, hi = 0.0, v  # the peak speed is not reached: bisect on it
    for _ in range(200):
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if 2.0 * accel(mid)[1] < d else (lo, mid)
    return 2.0 * accel(lo)[0]


@pytest.fixture(scope="module")
def nlp():
    scene = open_field()
    return TrajectoryNLP(scene, n_spans=8, weights=refined_weights(scene, 2), m=11)


def test_bernstein_to_power_matches_the_definition():
    d = 6
    P = bernstein_to_power(d)
    b = np.random.default_rng(0).normal(size=d + 1)
    x = np.linspace(0, 1, 7)
    bern = sum(b[i] * math.comb(d, i) * x ** i * (1 - x) ** (d - i) for i in range(d + 1))
    np.testing.assert_allclose(np.polynomial.polynomial.polyval(x, P @ b), bern, atol=1e-12)


def test_pack_unpack_round_trip(nlp):
    start = straight_line(nlp.scene, 2, 20.0)
    ctrl, law = nlp.unpack(nlp.pack(start.ctrl, start.law))
    np.testing.assert_allclose(ctrl, start.ctrl, atol=1e-12)
    np.testing.assert_allclose(law.A, start.law.A, atol=1e-10)
    np.testing.assert_allclose(law.h, start.law.h)


@pytest.mark.slow  # an NLP solve
def test_min_time_approaches_the_jerk_limited_optimum(nlp):
    # the NLP's time law is a polynomial per span, so it can only approach the bang-bang optimum from
    # above; the 1 % margins on the limits alone cost about 1 %
    T_opt = jerk_limited_min_time(D, LIMITS.v_max, LIMITS.a_max, LIMITS.j_max)
    start = straight_line(nlp.scene, 2, 3 * T_opt)
    sol = nlp.solve("min_time", start.ctrl, start.law)
    assert sol.success
    assert T_opt <= sol.law.T <= 1.04 * T_opt
    # and it drives straight: every control point stays on the start-goal line
    np.testing.assert_allclose(sol.ctrl[:, 1], 0.0, atol=1e-6)


def test_one_span_has_the_quintic_smoothstep_law_that_rest_at_both_ends_fixes():
    # with one span, u' = u'' = 0 at t = 0 and t = T fix all four inner Bernstein coefficients of the
    # quintic (0, 0, 1, 1): xi(x) = 10 x^3 - 15 x^4 + 6 x^5, whatever the solve; only the geometry
    # and the duration are variables
    scene = open_field()
    one = TrajectoryNLP(scene, n_spans=1, weights=np.ones(4), m=11)
    smoothstep = np.array([[0.0, 0.0, 0.0, 10.0, -15.0, 6.0]])
    np.testing.assert_allclose((bernstein_to_power(5) @ np.array([0, 0, 0, 1, 1, 1.0]))[None], smoothstep,
                               atol=1e-12)
    ctrl = np.vstack([scene.start, np.linspace(scene.start, scene.goal, 4)[1:3], scene.goal])
    law = PiecewiseLaw(np.array([20.0]), smoothstep)
    assert one.pack(ctrl, law).shape == (2 * 2 + 1,)  # two free control points and h
    slow = one.solve("min_effort", ctrl, law, T=20.0)
    fast = one.solve("min_time", ctrl, law)
    for sol in (slow, fast):
        assert sol.success
        np.testing.assert_allclose(sol.law.A, smoothstep, atol=1e-12)
    assert slow.law.T == pytest.approx(20.0, rel=1e-9)
    # no rest-to-rest motion over D is faster than the jerk-limited profile
    assert jerk_limited_min_time(D, LIMITS.v_max, LIMITS.a_max, LIMITS.j_max) <= fast.law.T < 20.0


def test_min_effort_at_fixed_time_is_near_the_cubic_profile_bound(nlp):
    # effort = 2 (m r / 2)^2 int a^2 dt / tau_max^2 on a straight line; rest to rest in time T,
    # int a^2 dt >= 12 D^2 / T^3 (the cubic position profile; zero end accelerations only raise it)
    T = 30.0
    k = RobotParams().k_linear
    bound = 2 * k * k * 12 * D * D / T ** 3
    start = straight_line(nlp.scene, 2, T)
    sol = nlp.solve("min_effort", start.ctrl, start.law, T=T)
    assert sol.success and sol.law.T == pytest.approx(T, rel=1e-9)
    model = TrajectoryModel(nlp.scene, n_samples=8 * 401, limit_margin=0.0, spans=(8, nlp.weights))
    effort = model.evaluate_law(sol.ctrl, sol.law).F[0, 1]
    assert bound <= effort <= 1.1 * bound


def _iterates(nlp, kind, start, T, caps, warm=None):
    """IPOPT's iterate after j iterations, for each cap j: the same solver (options, derivatives,
    warm start) without the iteration callback, stopped at j (IPOPT is deterministic): (objective,
    violation of every row and bound, x) per cap."""
    import casadi as ca

    from wmr_pymoo.refine.nlp import IPOPT_OPTIONS, WARM_OPTIONS
    x0, p, lbx, ubx, lbg, ubg, weight, _ = nlp.pose(kind, start.ctrl, start.law, T, warm=warm)
    H, J = nlp.derivatives()
    args = dict(x0=x0, p=p, lbx=lbx, ubx=ubx, lbg=lbg, ubg=ubg)
    if warm is not None:
        args.update(lam_x0=warm.lam_x * weight / warm.weight, lam_g0=warm.lam_g * weight / warm.weight)
    out = []
    for cap in caps:
        opts = dict(IPOPT_OPTIONS, **{"ipopt.max_iter": cap, "expand": True, "hess_lag": H, "jac_g": J})
        opts.update(WARM_OPTIONS if warm is not None else {})
        r = ca.nlpsol("raw", "ipopt", nlp.problem(), opts)(**args)
        x, g = np.array(r["x"]).ravel(), np.array(r["g"]).ravel()
        out.append((float(r["f"]), float(np.max(np.concatenate([[0.0], lbg - g, g - ubg, lbx - x, x - ubx]))), x))
    return out


@pytest.mark.slow  # IPOPT stopped at each of up to 40 iteration caps, one solver built per cap
def test_an_unconverged_least_effort_solve_returns_its_best_feasible_iterate():
    from wmr_pymoo.refine.nlp import BEST_ITERATE_GAP, FEASIBLE_TOL
    scene = open_field([CircleObstacle("disc", np.array([1.0, 0.5]), 0.3)])
    weights = refined_weights(scene, 2)
    probe = TrajectoryNLP(scene, n_spans=8, weights=weights, m=11, max_iter=120)
    first = straight_line(scene, 2, 12.0)
    warm = probe.solve("min_effort", first.ctrl, first.law, T=12.0)  # a sweep's point at 12 s, carried to 20 s
    # the first cap whose last iterate misses a row although an earlier one met every row with less
    # effort than the first iterate and at most BEST_ITERATE_GAP more than the last: where the last
    # iterate would have been a failure
    its, cap = _iterates(probe, "min_effort", warm, 20.0, [0], warm=warm), None
    while cap is None and len(its) <= 40:
        its += _iterates(probe, "min_effort", warm, 20.0, [len(its)], warm=warm)
        f_last = its[-1][0]
        if its[-1][1] > FEASIBLE_TOL and any(f < its[0][0] and f <= (1 + BEST_ITERATE_GAP) * f_last
                                             and v <= FEASIBLE_TOL for f, v, _ in its[:-1]):
            cap = len(its) - 1
    assert cap is not None, "no such cap in the first 40 iterations: choose another case"
    f0 = its[0][0]
    _, _, x_best = min((it for it in its[:cap + 1] if it[1] <= FEASIBLE_TOL and it[0] < f0), key=lambda it: it[0])
    nlp = TrajectoryNLP(scene, n_spans=8, weights=weights, m=11, max_iter=2 * cap)  # warm solves: half the cap
    sol = nlp.solve("min_effort", warm.ctrl, warm.law, T=20.0, warm=warm)
    assert sol.iterations == cap and sol.success and sol.status.endswith("(least-objective feasible iterate)")
    # that iterate: IPOPT's returned point and its callback's iterate agree to about 1e-9, while the
    # other iterates lie farther from it than 1e-5
    np.testing.assert_allclose(sol.x, x_best, rtol=1e-7, atol=1e-9)
    assert min(np.max(np.abs(x - x_best)) for _, _, x in its[:cap + 1] if x is not x_best
               and np.max(np.abs(x - x_best)) > 0) > 1e-5
    assert sol.violation <= FEASIBLE_TOL
    # the minimum-time solve keeps its last iterate, a failure where that misses a row
    t_its = _iterates(probe, "min_time", warm, None, [cap], warm=warm)
    fast = nlp.solve("min_time", warm.ctrl, warm.law, warm=warm)
    np.testing.assert_allclose(fast.x, t_its[0][2], rtol=1e-7, atol=1e-9)
    assert fast.success == (t_its[0][1] <= FEASIBLE_TOL)


@pytest.mark.slow  # NLP solves
def test_give_up_stops_a_solve_whose_effort_must_exceed_the_limit(nlp):
    # every rest-to-rest motion over D in time T has effort >= the cubic bound (the torques' linear
    # part alone gives it, on any path at least D long): with a limit of half the bound, IPOPT cannot
    # reach a solution without an iterate above the limit, so it must be stopped there
    T = 30.0
    k = RobotParams().k_linear
    bound = 2 * k * k * 12 * D * D / T ** 3
    start = straight_line(nlp.scene, 2, T)
    model = TrajectoryModel(nlp.scene, n_samples=8 * 401, limit_margin=0.0, spans=(8, nlp.weights))
    effort0 = model.evaluate_law(start.ctrl, start.law).F[0, 1]
    plain = nlp.solve("min_effort", start.ctrl, start.law, T=T)
    stopped = nlp.solve("min_effort", start.ctrl, start.law, T=T, give_up=0.5 * bound / effort0)
    assert plain.success and not plain.gave_up
    assert stopped.gave_up and stopped.status == "User_Requested_Stop"
    assert stopped.iterations <= plain.iterations  # the same iterates up to the first above the limit
    # a limit no iterate reaches changes nothing: the same iterates, bit for bit
    same = nlp.solve("min_effort", start.ctrl, start.law, T=T, give_up=1e12)
    assert not same.gave_up and same.iterations == plain.iterations
    np.testing.assert_array_equal(same.x, plain.x)
    # and the minimum-time problem, whose objective is the time, ignores it
    fast = nlp.solve("min_time", start.ctrl, start.law)
    fast_g = nlp.solve("min_time", start.ctrl, start.law, give_up=1e-9)
    assert not fast_g.gave_up and fast_g.law.T == fast.law.T


#: A travel time at which the fixture's least-effort solve converges with either evaluation of the
#: derivatives (compiled C, or CasADi's virtual machine as the suite runs it).  Its path through IPOPT
#: moves with the rounding of the expressions: at T = 25 s and T = 22 s, a change of the rows by 1e-14
#: relative (the one physics for both backends) or the virtual machine instead of the C code ran
#: the solve to its iteration cap; T = 18 s and 30 s converged in every variant measured.
SETTLED_T = 30.0


def test_solutions_are_rest_to_rest_and_increasing(nlp):
    start = straight_line(nlp.scene, 2, SETTLED_T)
    sol = nlp.solve("min_effort", start.ctrl, start.law, T=SETTLED_T)
    assert sol.converged
    x = np.linspace(0, 1, 201)
    s = sol.law.local(x)
    assert s.s1[0, 0, 0] == pytest.approx(0.0, abs=1e-9) and s.s2[0, 0, 0] == pytest.approx(0.0, abs=1e-9)
    assert s.s1[0, -1, -1] == pytest.approx(0.0, abs=1e-9) and s.s2[0, -1, -1] == pytest.approx(0.0, abs=1e-9)
    A = sol.law.A
    deriv = lambda A, x: np.array([np.polynomial.polynomial.polyval(x, np.polynomial.polynomial.polyder(a)) for a in A])
    assert np.all(deriv(A, x) >= -1e-9)  # xi increasing on every span: the robot never reverses
    # u' and u'' continuous at the junctions
    np.testing.assert_allclose(s.s1[0, :-1, -1], s.s1[0, 1:, 0], atol=1e-8)
    np.testing.assert_allclose(s.s2[0, :-1, -1], s.s2[0, 1:, 0], atol=1e-8)


@pytest.mark.slow  # an NLP solve
def test_moving_obstacle_is_avoided_at_its_own_times():
    # a disc crossing the straight line at mid-time: the NLP's clearance rows use the obstacle's
    # position at each sample's time, so the dense re-check (independent NumPy model) passes
    crossing = CircleObstacle("crossing", np.array([1.0, -0.8]), 0.15, np.array([0.0, 0.1]))
    scene = open_field([crossing])
    nlp = TrajectoryNLP(scene, n_spans=8, weights=refined_weights(scene, 2), m=11)
    start = straight_line(scene, 2, 24.0)
    sol = nlp.solve("min_effort", start.ctrl, start.law, T=24.0)
    assert sol.success
    check = TrajectoryModel(scene, n_samples=8 * 161, limit_margin=0.0, spans=(8, nlp.weights))
    G = check.evaluate_law(sol.ctrl, sol.law).G[0]
    assert G[4] <= 0.0
    # ...whereas the straight start itself, at that time law, runs into it
    assert check.evaluate_law(start.ctrl, start.law).G[0, 4] > 0.0


def test_trajectory_parameters_round_trip():
    scene = open_field()
    start = straight_line(scene, 2, 20.0)
    model = TrajectoryModel(scene, spans=(8, refined_weights(scene, 2)))
    ctrl = start.ctrl.copy()
    ctrl[0], ctrl[-1] = scene.start, scene.goal_at(start.law.T)  # as the NLP returns them
    t = Trajectory.from_law(model, ctrl, start.law)
    back = Trajectory.from_parameters(model, t.parameters(), t.law.degree)
    np.testing.assert_array_equal(back.control_points, t.control_points)
    np.testing.assert_array_equal(back.law.A, t.law.A)
    assert back.sample(n=50).table().tolist() == t.sample(n=50).table().tolist()
    with pytest.raises(ValueError, match="expected"):
        Trajectory.from_parameters(model, t.parameters()[:-1], t.law.degree)


def test_sweep_times_are_dense_near_the_fastest():
    T = sweep_times(10.0, 2.5, 4)
    np.testing.assert_allclose(T, 10.0 * (1 + 1.5 * (np.arange(1, 5) / 4) ** 2))
    assert np.all(np.diff(np.diff(T)) > 0)  # the steps grow away from T_min


@pytest.fixture(scope="module")
def compile_cache(tmp_path_factory):
    """One compile cache (``WMR_PYMOO_CACHE``) for this module's tests of the compiled path: the NLP of
    ``_derivative_nlp()`` and the KKT solver are compiled once (a few seconds each), then loaded."""
    return tmp_path_factory.mktemp("compiled")


def _derivative_nlp(free_geometry=True, degree=5):
    """An NLP with every kind of row: a moving disc, a rectangle, a triangle, a moving goal, a
    start heading, and the wheel-speed, turn-rate and motor limits."""
    from wmr_pymoo.world.geometry import PolygonObstacle
    obstacles = [CircleObstacle("disc", np.array([1.0, -0.8]), 0.15, np.array([0.0, 0.1])),
                 PolygonObstacle("box", np.array([[0.5, 0.4], [0.9, 0.4], [0.9, 0.7], [0.5, 0.7]])),
                 PolygonObstacle("tri", np.array([[1.4, -0.6], [1.8, -0.5], [1.5, -0.3]]))]
    base = open_field(obstacles)
    from dataclasses import replace
    robot = replace(base.robot, wheel_speed_max=2.0, motor_no_load_speed=3.0)
    scene = Scene(name="field", robot=robot, limits=replace(base.limits, omega_max=0.5), workspace=base.workspace,
                  start=base.start,
                  goal=base.goal, obstacles=base.obstacles, goal_velocity=np.array([0.01, 0.02]), start_heading=0.3)
    return TrajectoryNLP(scene, n_spans=4, weights=refined_weights(scene, 1), m=5, free_geometry=free_geometry,
                         degree=degree)


@pytest.mark.parametrize("free_geometry, degree", [
    (True, 5),  # full
    pytest.param(False, 6, marks=pytest.mark.slow)])  # retime with a richer law: a second compile, slow lane
def test_sample_assembled_derivatives_and_values_equal_those_of_the_whole_nlp(compile_cache, monkeypatch, free_geometry,
                                                                             degree):
    # the Hessian and the Jacobian that IPOPT is given are assembled sample by sample (through the affine
    # map to each span's local inputs); CasADi's differentiation of the whole NLP at once is the
    # independent reference, at a random point with random multipliers
    import casadi as ca
    nlp = _derivative_nlp(free_geometry, degree)
    prob = nlp.problem()
    lam_f, lam_g = ca.MX.sym("lam_f"), ca.MX.sym("lam_g", prob["g"].shape[0])
    lagrangian = lam_f * prob["f"] + ca.dot(lam_g, prob["g"])
    reference = ca.Function("ref", [prob["x"], prob["p"], lam_f, lam_g],
                            [ca.triu(ca.hessian(lagrangian, prob["x"])[0]), prob["g"],
                             ca.jacobian(prob["g"], prob["x"]), prob["f"], ca.gradient(prob["f"], prob["x"])]).expand()
    rng = np.random.default_rng(3)
    start = straight_line(nlp.scene, 1, 20.0)
    x = nlp.pack(start.ctrl, start.law) + 0.01 * rng.standard_normal(prob["x"].shape[0])
    from wmr_pymoo.refine.nlp.formulation import scene_parameters
    p = np.concatenate([[20.0], start.ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), [0.01, 0.02, 0.03, 0.04, 0.05],
                        [0.3, 2.0]])
    lg = rng.standard_normal(prob["g"].shape[0])
    H_ref, g_ref, J_ref, f_ref, grad_ref = (np.array(ca.densify(v)) for v in reference(x, p, 1.7, lg))
    # block by block: per sample (what is compiled) and per span (what CasADi's virtual machine runs)
    functions = [(nlp.hessian_function(per_sample), nlp.jacobian_function(per_sample)) for per_sample in (True, False)]
    values = [nlp.value_functions(per_sample) for per_sample in (True, False)]
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(compile_cache))
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")
    compiled = nlp.derivatives()  # what the solvers use: compiled C where there is a compiler
    if shutil.which("cc") or shutil.which("gcc"):
        assert [f.class_name() for f in compiled] == ["External", "External"]
    functions.append(compiled)
    if nlp.compiled:  # the objective, the rows and the gradient are then compiled too
        values.append(nlp._values)
        assert [f.class_name() for f in nlp._values] == ["External"] * 3
    for F, G, GF in values:
        np.testing.assert_allclose(float(F(x, p)), f_ref.item(), rtol=1e-12)
        np.testing.assert_allclose(np.array(G(x, p)).ravel(), g_ref.ravel(), rtol=1e-12, atol=1e-12)
        f, grad = (np.array(v).ravel() for v in GF(x, p))
        np.testing.assert_allclose(f, f_ref.ravel(), rtol=1e-12)
        np.testing.assert_allclose(grad, grad_ref.ravel(), rtol=1e-10, atol=1e-10 * np.abs(grad_ref).max())
    for H_fun, J_fun in functions:
        H = np.array(ca.densify(H_fun(x, p, 1.7, lg)))
        np.testing.assert_allclose(H, H_ref, rtol=1e-9, atol=1e-9 * np.abs(H_ref).max())
        g, J = (np.array(ca.densify(v)) for v in J_fun(x, p))
        np.testing.assert_allclose(g.ravel(), g_ref.ravel(), rtol=1e-12, atol=1e-12)
        np.testing.assert_allclose(J, J_ref, rtol=1e-10, atol=1e-10 * np.abs(J_ref).max())
    assert H_ref[np.tril_indices_from(H_ref, -1)].tolist() == [0.0] * (len(H_ref) * (len(H_ref) - 1) // 2)


def test_a_solve_takes_the_same_steps_with_compiled_and_with_casadis_functions(compile_cache, monkeypatch):
    # the same least-effort solve, once with the functions evaluated by CasADi's virtual machine
    # (compilation off: the expanded NLP, per-span derivatives) and once compiled (per sample): the
    # same values to rounding, so the same iterates until rounding grows (IPOPT's path is chaotic:
    # after 20-40 iterations the two may converge to different local optima of this scene)
    from wmr_pymoo.refine import native
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(compile_cache))
    runs = []
    for flag in ("0", "1"):
        monkeypatch.setenv("WMR_PYMOO_COMPILE", flag)
        nlp = _derivative_nlp()
        nlp.max_iter = 8
        start = straight_line(nlp.scene, 1, 24.0)
        sol = nlp.solve("min_effort", start.ctrl, start.law, T=24.0)
        assert sol.iterations == 8
        assert nlp.compiled == (native.compiler() is not None)  # compiled where this pass finds a compiler
        runs.append((nlp.compiled, sol.x))
    assert not runs[0][0]
    x0, x1 = runs[0][1], runs[1][1]
    assert np.max(np.abs(x0 - nlp.pack(start.ctrl, start.law))) > 1e-2  # the solve has moved
    np.testing.assert_allclose(x1, x0, rtol=0, atol=1e-6)


def test_a_solve_takes_the_same_steps_with_the_kkt_solver_and_with_mumps(compile_cache, monkeypatch):
    # IPOPT's linear solver (refine/kkt.c, where it compiles) against MUMPS on the same compiled NLP:
    # both solve the same KKT systems exactly up to rounding, so the first iterates agree
    from wmr_pymoo.refine import kkt
    if shutil.which("cc") is None and shutil.which("gcc") is None:
        pytest.skip("no C compiler")
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(compile_cache))
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")
    runs = []
    for keep_mumps in (False, True):
        if keep_mumps:
            monkeypatch.setattr(kkt, "options", lambda blas, core=0: {})
        nlp = _derivative_nlp()
        nlp.max_iter = 8
        start = straight_line(nlp.scene, 1, 24.0)
        sol = nlp.solve("min_effort", start.ctrl, start.law, T=24.0)
        assert sol.iterations == 8
        runs.append((nlp.linear_solver, sol.x))
    assert [r[0] for r in runs] == ["kkt", "mumps"]
    assert np.max(np.abs(runs[0][1] - nlp.pack(start.ctrl, start.law))) > 1e-2  # the solve has moved
    np.testing.assert_allclose(runs[0][1], runs[1][1], rtol=0, atol=1e-6)


def test_a_library_that_does_not_load_leaves_the_derivatives_to_casadi(tmp_path, monkeypatch):
    # a damaged file in the cache (or one built for another machine) must not stop the refinement
    from wmr_pymoo.refine import native
    bad = tmp_path / "derivatives-damaged.so"
    bad.write_text("not a shared library")
    monkeypatch.setattr(native, "shared_library", lambda source, name, link=(): str(bad))
    monkeypatch.setattr(native, "compiler", lambda: "cc")  # as on a machine with a compiler
    nlp = _derivative_nlp()
    H, J = nlp.derivatives()
    assert not nlp.compiled
    assert [f.class_name() for f in (H, J)] != ["External", "External"]
    start = straight_line(nlp.scene, 1, 24.0)
    sol = nlp.solve("min_effort", start.ctrl, start.law, T=24.0)
    # the solve runs on CasADi's functions: the same iterates as where no compiler is found, to the bit
    monkeypatch.setattr(native, "compiler", lambda: None)
    plain = _derivative_nlp()
    ref = plain.solve("min_effort", start.ctrl, start.law, T=24.0)
    assert not plain.compiled and sol.iterations == ref.iterations > 0 and sol.status == ref.status
    np.testing.assert_array_equal(sol.x, ref.x)
    assert np.max(np.abs(sol.x - nlp.pack(start.ctrl, start.law))) > 1e-2  # and it has moved


def test_stalled_asks_for_a_tenth_less_violation_every_window_above_the_floor():
    from wmr_pymoo.refine.nlp import STALL_PROGRESS, STALL_VIOLATION, STALL_WINDOW, stalled

    W = STALL_WINDOW
    flat = np.full(2 * W, 5.0 * STALL_VIOLATION)
    assert not stalled(flat[:-1]) and stalled(flat)  # two windows are needed, then no progress is a stall
    k = np.arange(10 * W)
    slow = 1e3 * STALL_VIOLATION * (0.5 * (1.0 + STALL_PROGRESS)) ** (k / W)  # 5 % less per window
    fast = 1e3 * STALL_VIOLATION * (0.9 * STALL_PROGRESS) ** (k / W)  # 19 % less per window
    assert stalled(slow[:2 * W]) and stalled(slow)
    assert not any(stalled(fast[:n]) for n in range(1, len(fast) + 1) if fast[n - 1] > STALL_VIOLATION)
    dip = flat.copy()
    dip[-1] = 0.5 * STALL_VIOLATION  # one iterate of the last window below the floor: not a stall
    assert not stalled(dip)


@pytest.mark.slow
def test_a_stalled_solve_is_stopped_where_it_would_only_have_failed_at_the_cap(nlp, monkeypatch):
    # a straight start through the centre of a disc (radius 0.3 m), in 30 s: symmetric, neither side
    # is preferred, and IPOPT fails at its iteration cap; the stall rule stops it long before (of
    # the radii 0.3-0.5 m and times 15-40 s tried, 9 of 16 such solves were stopped, and all 16
    # failed without the rule: at the cap, or in the restoration phase)
    from wmr_pymoo.refine import nlp as N

    # Which of these symmetric solves stall depends on rounding (IPOPT's path through a symmetric
    # start turns on the last bits: the order the tests run in a process moved the first case to the
    # cap once); the rule must stop the first of them that stalls, and each case below did stall on
    # some machine state (CasADi-evaluated derivatives), so the first that does is the test's case
    CAP = 3 * N.STALL_WINDOW  # room for the rule (it needs 2 windows) and a cap a stalled solve would reach
    for radius, T in ((0.3, 30.0), (0.5, 40.0), (0.35, 20.0), (0.45, 30.0)):
        scene = open_field([CircleObstacle("disc", np.array([0.5 * D, 0.0]), radius)])
        disc = TrajectoryNLP(scene, n_spans=8, weights=refined_weights(scene, 2), m=11, max_iter=CAP)
        start = straight_line(scene, 2, T)
        stopped = disc.solve("min_time", start.ctrl, start.law)
        if stopped.stalled:
            break
    assert stopped.stalled and stopped.status == "User_Requested_Stop" and not stopped.success
    assert 2 * N.STALL_WINDOW <= stopped.iterations < CAP
    assert stopped.violation > N.STALL_VIOLATION
    from wmr_pymoo.refine.nlp import solver
    monkeypatch.setattr(solver, "stalled", lambda violations: False)  # the rule off: the same solve runs to
    capped = disc.solve("min_time", start.ctrl, start.law)  # the cap and fails there
    assert not capped.stalled and capped.iterations == CAP and not capped.success
    # a solve that converges is not stopped (the fixtures' rest-to-rest motion)
    plain = nlp.solve("min_effort", *(lambda s: (s.ctrl, s.law))(straight_line(nlp.scene, 2, SETTLED_T)), T=SETTLED_T)
    assert plain.success and not plain.stalled


def _generated_source(monkeypatch):
    """The C source ``TrajectoryNLP.derivatives`` hands to the compiler for ``_derivative_nlp()``, as
    generated and as compiled (``unoptimized``), captured before compiling (the NLP then falls back to
    CasADi's virtual machine)."""
    from wmr_pymoo.refine import native
    from wmr_pymoo.refine.nlp import derivatives
    seen = []
    monkeypatch.setattr(native, "compiler", lambda: "cc")
    monkeypatch.setattr(native, "shared_library", lambda source, name, link=(): seen.append(source))
    monkeypatch.setattr(derivatives, "unoptimized", lambda source: seen.append(source) or source)
    _derivative_nlp().derivatives()
    return seen[0], derivatives.OPTIMIZED


def test_only_the_per_sample_blocks_are_compiled_optimized(monkeypatch):
    # every generated function but the per-sample blocks and their loops over the samples is marked
    # for -O0: the assembly over the spans, the rows of the junctions, the reverse derivatives
    import re
    from wmr_pymoo.refine.nlp.derivatives import unoptimized
    source, keep = _generated_source(monkeypatch)
    heads = re.findall(r"/\* ([A-Za-z0-9_]+):\(.*?\)->\(.*?\) \*/\n((?:__attribute__\(\(optimize\(\"O0\"\)\)\) )?)",
                       unoptimized(source))
    marked = {name for name, attribute in heads if attribute}
    kept = {name for name, attribute in heads if not attribute}
    assert {"block_hess", "block_jac", "block_grad"} <= kept  # (no map here: no "position")
    assert {f"map{4 * 5}_block_hess", f"map{4 * 5}_block_jac"} <= kept  # 4 spans of 5 samples
    assert all(keep.fullmatch(name) for name in kept) and not any(keep.fullmatch(name) for name in marked)
    assert {"hess_lag", "jac_g", "nlp_f", "nlp_g", "grad_f", "adj1_nlp_f", "adj1_nlp_g", "rest_hess"} <= marked
    assert unoptimized(source).replace('__attribute__((optimize("O0"))) ', "") == source  # nothing else changed


@pytest.mark.slow
def test_the_functions_compiled_at_two_levels_give_the_bits_of_those_at_one(monkeypatch, compile_cache):
    # the library as compiled (the blocks at -O1, the rest at -O0) against the same source at -O1
    # throughout: every function's outputs equal to the bit at a random point.  The module's cache:
    # the library as compiled is the one test_sample_assembled_derivatives_and_values_equal_those_of_
    # the_whole_nlp[True-5] built there (the same source, compiler and flags, so the same file name),
    # found instead of compiled a second time (3-5 s of CPU)
    import casadi as ca
    from wmr_pymoo.refine import native
    from wmr_pymoo.refine.nlp.derivatives import unoptimized
    source, _ = _generated_source(monkeypatch)
    monkeypatch.undo()
    monkeypatch.setenv("WMR_PYMOO_CACHE", str(compile_cache))
    monkeypatch.setenv("WMR_PYMOO_COMPILE", "1")
    if native.compiler() is None:
        pytest.skip("no C compiler")
    libs = [native.shared_library(text, "derivatives") for text in (source, unoptimized(source))]
    assert None not in libs and libs[0] != libs[1]
    rng = np.random.default_rng(5)
    for name in ("hess_lag", "jac_g", "nlp_f", "nlp_g", "grad_f", "adj1_nlp_f", "adj1_nlp_g"):
        f = [ca.external(name, lib) for lib in libs]
        args = [rng.standard_normal(f[0].sparsity_in(i).shape) for i in range(f[0].n_in())]
        out = [[np.asarray(ca.DM(v).nonzeros()) for v in (g(*args) if g.n_out() > 1 else [g(*args)])] for g in f]
        assert all(np.array_equal(a, b) for a, b in zip(*out)), name
