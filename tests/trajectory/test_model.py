"""The trajectory model: rest at the ends, vectorization, quadrature accuracy, degenerate inputs."""
import numpy as np
import pytest
from scipy.integrate import trapezoid

from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.world.scenario import load_scenario
from wmr_pymoo.trajectory.model import TrajectoryModel, simpson_weights


@pytest.fixture(scope="module")
def app1():
    return WMRProblem("app1")


def _random_X(problem, n, seed=0):
    return np.random.default_rng(seed).uniform(problem.xl, problem.xu, (n, problem.n_var))


def test_decision_layout_and_travel_time(app1):
    X = _random_X(app1, 3)
    ctrl, h = app1.model.decode(X)
    assert app1.n_var == 2 * (app1.scene.segments + 1) + app1.scene.segments
    np.testing.assert_array_equal(ctrl[:, 0], np.tile(app1.scene.start, (3, 1)))
    np.testing.assert_array_equal(ctrl[:, 1:-1].reshape(3, -1), X[:, :10])
    F = app1.evaluate(X, return_values_of=["F"])
    np.testing.assert_allclose(F[:, 0], X[:, 10:].sum(axis=1))  # F1 = sum of the durations


def test_rest_at_both_ends(app1):
    x = _random_X(app1, 1, seed=4)[0]
    s = app1.trajectory(x).sample(t=[0.0, app1.trajectory(x).T])
    np.testing.assert_allclose(s.v, 0.0, atol=1e-12)
    np.testing.assert_allclose(s.acc, 0.0, atol=1e-12)
    np.testing.assert_allclose([s.x[0], s.y[0]], app1.scene.start)
    np.testing.assert_allclose([s.x[-1], s.y[-1]], app1.scene.goal, atol=1e-12)


def test_vectorized_equals_one_at_a_time(app1):
    X = _random_X(app1, 12, seed=1)
    F, G = app1.evaluate(X, return_values_of=["F", "G"])
    for i in range(12):
        Fi, Gi = app1.evaluate(X[i:i + 1], return_values_of=["F", "G"])
        np.testing.assert_allclose(Fi[0], F[i], rtol=1e-12)
        np.testing.assert_allclose(Gi[0], G[i], rtol=1e-12, atol=1e-12)


def test_effort_quadrature_within_one_percent_of_dense():
    # smooth corridor paths (what the optimizer works on): Simpson at the default 100 samples
    # against a dense trapezoid on 20,001 samples of the same trajectory
    from wmr_pymoo.operators.sampling import corridor_sample
    p = WMRProblem("app1")
    sc = p.scene
    X = corridor_sample(8, sc.start, sc.goal, p.model.n_free, 0.2, p.xl, p.xu, sc.segments,
                        np.random.default_rng(3))
    F = p.evaluate(X, return_values_of=["F"])
    for i, x in enumerate(X):
        s = p.trajectory(x).sample(n=20001)
        dense = trapezoid((s.tau_r / sc.robot.tau_max) ** 2 + (s.tau_l / sc.robot.tau_max) ** 2, s.t)
        assert F[i, 1] == pytest.approx(dense, rel=0.01)


def test_simpson_weights_integrate_cubics_exactly():
    x = np.linspace(0, 1, 9)
    assert simpson_weights(9) @ (x ** 3) == pytest.approx(0.25, abs=1e-15)
    with pytest.raises(ValueError):
        simpson_weights(8)


def test_degenerate_vectors_give_finite_objectives_and_constraints(app1):
    lo, hi = app1.xl, app1.xu
    X = np.array([
        np.r_[np.tile(app1.scene.start, 5), np.full(4, lo[-1])],   # all control points on the start
        np.r_[np.tile(app1.scene.goal, 5), np.full(4, hi[-1])],    # all on the goal
        np.r_[np.tile([0.5, 0.5], 5), lo[-4:]],                    # coincident interior points
        lo, hi,
    ])
    F, G = app1.evaluate(X, return_values_of=["F", "G"])
    assert np.all(np.isfinite(F)) and np.all(np.isfinite(G))
    s = app1.trajectory(X[0]).sample(n=50)
    for name in ("theta", "v", "omega", "vdot", "omegadot", "acc", "jerk", "tau_r", "tau_l", "clearance"):
        assert np.all(np.isfinite(getattr(s, name))), name


def test_moving_goal_is_reached_at_arrival():
    p = WMRProblem("app5")
    x = _random_X(p, 1, seed=2)[0]
    tr = p.trajectory(x)
    s = tr.sample(t=[tr.T])
    np.testing.assert_allclose([s.x[0], s.y[0]], p.scene.goal + tr.T * p.scene.goal_velocity, atol=1e-12)


@pytest.mark.parametrize("app", ["app1", "app4"])
def test_clearance_constraint_holds_between_samples(app):
    # trajectories that satisfy the sampled clearance constraints (with the inflation of
    # clearance_margin, which assumes |p''| <= a_max) are collision-free on a grid 100x denser,
    # static (app1) and moving (app4) obstacles alike
    p = WMRProblem(app, n_samples=40)
    # slow trajectories (durations in the upper half of their range) keep |p''| within a_max
    _assert_feasible_ones_are_collision_free(p, _slow_corridor_X(p), ("acceleration",))


def _slow_corridor_X(p):
    """3000 corridor-sampled decision vectors of problem p whose durations lie in the upper half of
    their range (seeds 0 and 1)."""
    from wmr_pymoo.operators.sampling import corridor_sample
    sc = p.scene
    X = corridor_sample(3000, sc.start, sc.goal, p.model.n_free, 0.5 * np.linalg.norm(sc.goal - sc.start),
                        p.xl, p.xu, sc.segments, np.random.default_rng(0))
    X[:, -sc.segments:] = np.random.default_rng(1).uniform(0.5, 1.0, (len(X), sc.segments)) * p.xu[-sc.segments:]
    return X


def _assert_feasible_ones_are_collision_free(p, X, limits):
    """At least 5 of X meet the clearance constraints and the named limits at the samples; the first
    10 of those are collision-free on a grid of 4000 samples."""
    G = p.evaluate(X, return_values_of=["G"])
    cols = [i for i, n in enumerate(p.constraint_names) if n.startswith("clearance") or n in limits]
    ok = np.all(G[:, cols] <= 0, axis=1)
    assert ok.sum() >= 5
    for x in X[ok][:10]:
        s = p.trajectory(x).sample(n=4000)
        assert s.clearance.min() >= 0.0


def _slow_app1(scale: float):
    """app1 with its durations allowed ``scale`` times longer, the adaptive subdivision between samples."""
    from dataclasses import replace
    app1 = load_scenario("app1")
    h_min, h_max = app1.duration_bounds
    return WMRProblem(replace(app1, duration_bounds=(h_min, scale * h_max), between_samples="adaptive"), n_samples=40)


def test_bad_sample_count():
    with pytest.raises(ValueError, match="n_samples"):
        TrajectoryModel(load_scenario("app1"), n_samples=2)


@pytest.mark.parametrize("kwargs,shown", [
    ({"limit_margin": np.float64(1.5)}, "limit_margin must be in [0, 1), got 1.5"),      # np.float64 is a float
    ({"clearance_floor": np.float64(-0.5)}, "finite number >= 0 or None, got -0.5"),
    ({"clearance": np.str_("best")}, "got 'best'"),
])
def test_bad_options_print_numpy_values_plainly(kwargs, shown):
    with pytest.raises(ValueError) as err:
        TrajectoryModel(load_scenario("app1"), **kwargs)
    assert str(err.value).endswith(shown) and "np." not in str(err.value)


def test_a_bad_derivative_order_prints_it_plainly():
    p = WMRProblem(load_scenario("app1"))
    traj = p.trajectory(np.mean([p.xl, p.xu], axis=0))
    with pytest.raises(ValueError) as err:
        traj.derivative(np.int64(4))
    assert str(err.value) == "derivative: expected an order k in 0 ... 3, got 4"


def _generated_field(n_obs, seed=0):
    """app3 with a field of n_obs small fixed squares and discs (the scenes of benchmarks/bench_scaling.py)."""
    from wmr_pymoo.world.generate import obstacle_field
    return obstacle_field(load_scenario("app3"), n_obs, seed)


@pytest.mark.parametrize("scene", ["app2", "app4", "field"])
def test_clearance_floor_only_saturates_satisfied_constraints(scene):
    # the floor changes no violated constraint and no feasibility: G = max(G without floor, -floor)
    sc = _generated_field(40) if scene == "field" else load_scenario(scene)
    exact = TrajectoryModel(sc, clearance_floor=None, clearance="per_obstacle")
    floored = TrajectoryModel(sc, clearance_floor=0.5, clearance="per_obstacle")
    p = WMRProblem(sc)
    X = _random_X(p, 60, seed=4)
    Ge, Gf = exact.evaluate(X).G, floored.evaluate(X).G
    np.testing.assert_array_equal(Gf[:, :4], Ge[:, :4])
    np.testing.assert_allclose(Gf[:, 4:], np.maximum(Ge[:, 4:], -0.5), atol=1e-6, rtol=0)
    assert np.any(Gf[:, 4:] == -0.5) and np.any(Ge[:, 4:] < -0.5)
    assert np.array_equal(np.all(Gf <= 0, axis=1), np.all(Ge <= 0, axis=1))


@pytest.mark.parametrize("scene", ["app2", "field"])
def test_worst_layout_is_the_max_over_obstacles(scene):
    sc = _generated_field(40) if scene == "field" else load_scenario(scene)
    per = TrajectoryModel(sc, clearance="per_obstacle")
    worst = TrajectoryModel(sc, clearance="worst")
    assert worst.constraint_names == ("speed", "acceleration", "jerk", "torque", "clearance")
    assert len(per.constraint_names) == 4 + len(sc.obstacles)
    X = _random_X(WMRProblem(sc), 60, seed=5)
    Gp, Gw = per.evaluate(X).G, worst.evaluate(X).G
    assert Gw.shape == (60, 5)
    np.testing.assert_array_equal(Gw[:, :4], Gp[:, :4])
    np.testing.assert_allclose(Gw[:, 4], Gp[:, 4:].max(axis=1), atol=1e-6, rtol=0)


def test_auto_layout_switches_above_the_threshold():
    from wmr_pymoo.trajectory.model import AUTO_PER_OBSTACLE_MAX
    small, large = _generated_field(AUTO_PER_OBSTACLE_MAX), _generated_field(AUTO_PER_OBSTACLE_MAX + 1)
    assert TrajectoryModel(small).clearance_layout == "per_obstacle"
    assert TrajectoryModel(large).clearance_layout == "worst"
    assert WMRProblem(large).n_ieq_constr == 5
    assert WMRProblem("app3").n_ieq_constr == 4 + 9  # every shipped scene: one per obstacle


@pytest.mark.parametrize("kwargs,match", [({"clearance": "nearest"}, "clearance must be one of"),
                                          ({"clearance_floor": -1.0}, "clearance_floor"),
                                          ({"clearance_floor": float("nan")}, "clearance_floor")])
def test_bad_clearance_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        TrajectoryModel(load_scenario("app1"), **kwargs)


def test_derivatives_are_the_time_derivatives_of_the_position(app1):
    # central finite differences of derivative(k - 1) give derivative(k); |p'| is the speed and its
    # direction the heading of the samples
    tr = app1.trajectory(_random_X(app1, 1, seed=7)[0])
    t = np.linspace(0.3, tr.T - 0.3, 9)
    h = 1e-5
    for k in (1, 2, 3):
        fd = (tr.derivative(k - 1)(t + h) - tr.derivative(k - 1)(t - h)) / (2 * h)
        exact = tr.derivative(k)(t)
        assert np.abs(fd - exact).max() <= 1e-6 * np.abs(exact).max()
    s, d1 = tr(t), tr.derivative(1)(t)
    np.testing.assert_allclose(np.hypot(d1[:, 0], d1[:, 1]), s.v, atol=1e-12)
    np.testing.assert_allclose(np.angle(np.exp(1j * (np.arctan2(d1[:, 1], d1[:, 0]) - s.theta))), 0.0, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*tr.derivative(2)(t).T), s.acc, atol=1e-12)
    np.testing.assert_allclose(np.hypot(*tr.derivative(3)(t).T), s.jerk, atol=1e-9)
    with pytest.raises(ValueError, match="order"):
        tr.derivative(4)


def test_long_intervals_keep_at_most_the_distance_covered_at_v_max():
    # on long sample intervals a_max dt^2 / 8 outgrows dt/2 v_max, the farthest the robot can go at its
    # top speed: the margin is the smaller of the two (``physics.travel_excess``; blended in between and
    # the acceleration bound to the bit on short intervals), computed here from the sampled speeds (app1's
    # paths, 60 times slower than its duration bounds allow)
    p = _slow_app1(60.0)
    lim = p.scene.limits
    X = _slow_corridor_X(p)
    b = p.model.sample(X[:50])
    base, _ = p.model.clearance_margin(b.h, b.kin.v)
    dt = (b.h / (p.model.m - 1))[..., None]
    vmax = np.maximum(b.kin.v[..., :-1], b.kin.v[..., 1:])
    uncapped = 0.5 * dt * vmax + lim.a_max * dt * dt / 8.0
    x = np.clip((lim.a_max * dt / (4.0 * lim.v_max) - 4.0) / 4.0, 0.0, 1.0)  # SEARCH_RAMP (4, 8): 0 on short
    w = x * x * (3.0 - 2.0 * x)  # intervals, 1 on long ones
    interval = uncapped - w * (uncapped - np.minimum(uncapped, 0.5 * dt * lim.v_max))
    want = np.concatenate([interval[..., :1], np.maximum(interval[..., :-1], interval[..., 1:]), interval[..., -1:]], axis=-1)
    np.testing.assert_allclose(base, want, rtol=1e-12, atol=0)
    assert np.mean((w > 0.5) & (uncapped > 0.5 * dt * lim.v_max)) > 0.5  # the cap decides on most intervals here
    # on app1's own (short) intervals the margin is the acceleration bound to the bit
    short = WMRProblem("app1", n_samples=40)
    b1 = short.model.sample(np.clip(X[:50], short.xl, short.xu))
    dt1 = (b1.h / (short.model.m - 1))[..., None]
    assert np.all(lim.a_max * dt1 / 4.0 <= 4.0 * lim.v_max)
    base1, _ = short.model.clearance_margin(b1.h, b1.kin.v)
    inner = 0.5 * dt1 * np.maximum(b1.kin.v[..., :-1], b1.kin.v[..., 1:]) + lim.a_max * dt1 * dt1 / 8.0
    np.testing.assert_array_equal(base1[..., 1:-1], np.maximum(inner[..., :-1], inner[..., 1:]))


def test_trajectories_that_meet_the_capped_margins_are_collision_free(monkeypatch):
    # any ramp keeps an upper bound of the travel: with the cap from r = 1 (fully from 2), app1's paths 20
    # times slower than its duration bounds allow, feasible for the sampled constraints (and the adaptive
    # subdivision, whose leaves the cap reaches there), are collision-free on a grid 100x denser
    import wmr_pymoo.trajectory.model as model_module
    monkeypatch.setattr(model_module, "SEARCH_RAMP", (1.0, 2.0))
    p = _slow_app1(20.0)
    _assert_feasible_ones_are_collision_free(p, _slow_corridor_X(p), ("acceleration", "speed"))


def test_span_products_are_the_per_point_products_to_the_bit():
    # the adaptive subdivision's numerators, each (trajectory, span) pair's product computed once and
    # gathered, against the product per point they replaced (Mw[sp] @ ctrl[ta], commit 0f0cb7e)
    from wmr_pymoo.trajectory.model import span_products
    rng = np.random.default_rng(4)
    S, n_ctrl, n_pop, N = 6, 9, 12, 5000
    Mw, ctrl = rng.normal(size=(S, 4, n_ctrl)), rng.normal(size=(n_pop, n_ctrl, 2))
    ta, sp = rng.integers(0, n_pop, N), rng.integers(0, S, N)  # many points per pair, in any order
    np.testing.assert_array_equal(span_products(Mw, ctrl, ta, sp), np.matmul(Mw[sp], ctrl[ta]))
    one = span_products(Mw, ctrl, ta[:1], sp[:1])
    np.testing.assert_array_equal(one, np.matmul(Mw[sp[:1]], ctrl[ta[:1]]))
