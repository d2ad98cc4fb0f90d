"""Figures: the artists present and the data they plot equal the trajectory (not pixels)."""
import re

import numpy as np
import pytest
from matplotlib.collections import LineCollection
import matplotlib.pyplot as plt
from matplotlib.patches import Circle

from wmr_pymoo import WMRProblem, viz
from wmr_pymoo.viz.figures import LIMIT_SHOWN
from wmr_pymoo.operators.sampling import corridor_sample


@pytest.fixture(scope="module")
def app4():
    p = WMRProblem("app4")
    sc = p.scene
    X = corridor_sample(6, sc.start, sc.goal, p.model.n_free, 0.5, p.xl, p.xu, sc.segments, np.random.default_rng(0))
    F = p.evaluate(X, return_values_of=["F"])
    return p, X, F, p.trajectory(X[0]).sample(n=300)


def test_path_figure_plots_the_trajectory(app4):
    p, _, _, s = app4
    fig = viz.plot_path(p.scene, s, n_times=5)
    ax = fig.axes[0]
    lc = [c for c in ax.collections if isinstance(c, LineCollection) and c.get_gid() == "path"][0]
    segs = np.array(lc.get_segments())
    np.testing.assert_allclose(segs[:, 0], np.column_stack([s.x, s.y])[:-1])
    np.testing.assert_allclose(segs[:, 1], np.column_stack([s.x, s.y])[1:])
    np.testing.assert_allclose(lc.get_array(), 0.5 * (s.v[:-1] + s.v[1:]))  # coloured by speed
    R = p.scene.robot.radius
    feet = [c for c in ax.patches if isinstance(c, Circle) and not c.get_fill() and np.isclose(c.radius, R)
            and c.get_gid() != "collision"]
    assert len(feet) == 5  # the footprint at the five common times
    times = np.linspace(0, s.t[-1], 5)
    for c, t in zip(feet, times):
        k = int(np.argmin(np.abs(s.t - t)))
        np.testing.assert_allclose(c.center, (s.x[k], s.y[k]))
    # every app4 obstacle moves: each is drawn at the five times
    moving = [c for c in ax.patches if c.get_fill() and not np.isclose(getattr(c, "radius", -1), R)
              and c.get_gid() != "legend"]
    assert len(moving) == 3 * 5


def test_path_figure_reads_time_headings_and_the_collision(app4):
    p, _, _, s = app4
    fig = viz.plot_path(p.scene, s, n_times=5)
    ax = fig.axes[0]
    fig.canvas.draw()
    # a time colour bar over the footprints' times, beside the speed's
    bars = {a.get_ylabel(): a for a in fig.axes[1:]}
    assert set(bars) == {"speed along the path (m/s)", "time t (s): footprints, moving obstacles, goal"}
    assert bars["time t (s): footprints, moving obstacles, goal"].get_ylim() == pytest.approx((0.0, s.t[-1]))
    times = np.linspace(0, s.t[-1], 5)
    assert [t.get_text() for t in ax.texts if t.get_text().startswith("t=")] == [f"t={t:.1f}" for t in times]
    # each footprint's heading: a segment of one radius from its centre along theta
    R = p.scene.robot.radius
    k = int(np.argmin(np.abs(s.t - times[2])))
    seg = [np.column_stack(l.get_data()) for l in ax.lines if len(l.get_xdata()) == 2]
    assert any(np.allclose(q, [[s.x[k], s.y[k]], [s.x[k] + R * np.cos(s.theta[k]), s.y[k] + R * np.sin(s.theta[k])]])
               for q in seg)
    # this random corridor path runs into an obstacle: its deepest sample is marked with its time
    assert s.clearance.min() < 0
    j = int(np.argmin(s.clearance))
    cross = [l for l in ax.lines if l.get_marker() == "x"]
    assert len(cross) == 1 and cross[0].get_xdata()[0] == s.x[j] and cross[0].get_ydata()[0] == s.y[j]
    assert f"collision\nt = {s.t[j]:.2f} s" in [t.get_text() for t in ax.texts]
    # the legend below the map, outside it
    legend = ax.get_legend().get_window_extent()
    assert legend.y1 < ax.get_window_extent().y0


def test_front_figure_data(app4):
    _, _, F, _ = app4
    fig = viz.plot_fronts({"A": F}, best={"A": F[2]})
    line = fig.axes[0].lines[0]
    order = np.argsort(F[:, 0])
    np.testing.assert_allclose(line.get_xdata(), F[order, 0])
    np.testing.assert_allclose(line.get_ydata(), F[order, 1])
    star = fig.axes[0].lines[1]
    assert star.get_marker() == "*" and star.get_xdata()[0] == F[2, 0]


def test_profiles_plot_each_quantity_and_its_limit(app4):
    p, _, _, s = app4
    robot, limits = p.scene.robot, p.scene.limits
    fig = viz.plot_profiles(s, limits, robot)
    axes = fig.axes
    assert len(axes) == 6
    # the wheel speeds, (v +- b omega) / r, of the differential drive
    w_r = (s.v + robot.half_track * s.omega) / robot.wheel_radius
    w_l = (s.v - robot.half_track * s.omega) / robot.wheel_radius
    for ax, ys in zip(axes, [[s.v], [s.omega], [s.acc], [s.jerk], [s.tau_r, s.tau_l], [w_r, w_l]]):
        for line, y in zip(ax.lines, ys):
            np.testing.assert_allclose(line.get_xdata(), s.t)
            np.testing.assert_allclose(line.get_ydata(), y)
    assert axes[0].lines[1].get_ydata()[0] == limits.v_max
    assert sorted(l.get_ydata()[0] for l in axes[4].lines[2:]) == [-1.0, 1.0]  # +-tau_max
    assert len(axes[1].lines) == 1  # omega has no limit line
    for ax in axes:  # units on every axis
        assert re.search(r"\((m/s|rad/s|m/s²|m/s³|N·m)\)$", ax.get_ylabel()), ax.get_ylabel()
    assert axes[-1].get_xlabel() == "t (s)"


def test_profiles_are_scaled_to_small_torques_and_say_where_the_limit_is(app4):
    """A robot whose motors are 100 times stronger (tau_max = 100 N m) drives the same trajectory at
    under 1 % of its torque limit: at the limit's scale its torques would be a flat line."""
    import dataclasses
    p, _, _, s = app4
    robot, limits = dataclasses.replace(p.scene.robot, tau_max=100.0), p.scene.limits
    peak = max(np.abs(s.tau_r).max(), np.abs(s.tau_l).max())
    assert peak < LIMIT_SHOWN * robot.tau_max  # the case this test is about
    ax = viz.plot_profiles(s, limits, robot).axes[4]
    lo, hi = ax.get_ylim()
    assert hi < robot.tau_max and lo > -robot.tau_max  # the limit lines lie outside the axis
    data = np.concatenate([s.tau_r, s.tau_l])
    assert lo <= data.min() and data.max() <= hi and hi - lo <= 1.2 * (data.max() - data.min())  # the data fill it
    assert [t.get_text() for t in ax.texts] == [f"limit ±100 N·m off scale: peak {peak:.1f} % of it"]
    # the speed reaches more than LIMIT_SHOWN of its limit: the limit is inside its axis, with no text
    assert s.v.max() >= LIMIT_SHOWN * limits.v_max
    v_ax = viz.plot_profiles(s, limits, robot).axes[0]
    assert v_ax.get_ylim()[1] > limits.v_max and not v_ax.texts


def test_profiles_into_given_axes(app4):
    p, _, _, s = app4
    fig, axes = plt.subplots(2, 3)
    assert viz.plot_profiles(s, p.scene.limits, p.scene.robot, ax=axes) is fig
    w_r = (s.v + p.scene.robot.half_track * s.omega) / p.scene.robot.wheel_radius
    for ax, y in zip(axes.flat, [s.v, s.omega, s.acc, s.jerk, s.tau_r, w_r]):  # row order
        np.testing.assert_allclose(ax.lines[0].get_ydata(), y)
    with pytest.raises(ValueError, match=r"six \(or seven"):
        viz.plot_profiles(s, p.scene.limits, p.scene.robot, ax=axes[0])


def test_compromise_paths_and_fronts_comparison_into_given_axes(app4):
    p, X, F, s = app4
    fig, (a, b) = plt.subplots(1, 2)
    assert viz.plot_compromise_paths(p.scene, {"A": s}, times=[0.0, s.t[-1]], ax=a) is fig
    line = next(l for l in a.lines if l.get_label().startswith("A: T = "))
    np.testing.assert_allclose(line.get_xdata(), s.x)
    assert viz.plot_fronts_comparison({"A": [F, F[:3]]}, highlight={"A": 0}, ax=b) is fig
    bold = next(l for l in b.lines if "highlighted" in l.get_label())
    np.testing.assert_allclose(bold.get_xdata(), np.sort(F[:, 0]))


def test_front_to_paths_draws_the_chosen_solutions(app4):
    p, X, F, _ = app4
    fig = viz.plot_front_to_paths(p, X, F, n=3, n_samples=100)
    assert len(fig.axes) == 4
    order = np.argsort(F[:, 0])
    picks = order[np.unique(np.round(np.linspace(0, 5, 3)).astype(int))]
    for ax, k in zip(fig.axes[1:], picks):
        s = p.trajectory(X[k]).sample(n=100)
        np.testing.assert_allclose(ax.lines[-1].get_xdata(), s.x)


def test_convergence_median_line():
    a = (np.array([10, 20, 30]), np.array([0.1, 0.3, 0.4]))
    b = (np.array([10, 20, 30]), np.array([0.3, 0.5, 0.6]))
    fig = viz.plot_convergence({"X": [a, b]})
    med = fig.axes[0].lines[-1]
    np.testing.assert_allclose(med.get_ydata(), [0.2, 0.4, 0.5])


def test_animation_frames_and_gif(app4, tmp_path):
    p, _, _, s = app4
    frames = viz.animation_frames(s, fps=2.0, max_frames=300)
    assert frames[0] == 0 and frames[-1] == s.t[-1]
    assert np.allclose(np.diff(frames), np.diff(frames)[0]) and np.diff(frames)[0] <= 0.5
    assert len(viz.animation_frames(s, fps=1000.0, max_frames=40)) == 40
    gif = viz.animate(p.scene, s, tmp_path / "a.gif", fps=0.5, max_frames=12)
    from PIL import Image
    assert Image.open(gif).n_frames == len(viz.animation_frames(s, 0.5, 12))
    with pytest.raises(ValueError, match="gif"):
        viz.animate(p.scene, s, tmp_path / "a.avi")


def test_large_field_is_one_collection_without_labels():
    import dataclasses
    from matplotlib.collections import PatchCollection
    from wmr_pymoo.world.geometry import CircleObstacle
    from wmr_pymoo.world.scenario import load_scenario
    base = load_scenario("app3")
    n = viz.MAX_DRAWN_ONE_BY_ONE + 8
    obs = tuple(CircleObstacle(f"d{k}", np.array([1.0 + 0.8 * k, 2.0]), 0.2) for k in range(n))
    sc = dataclasses.replace(base, obstacles=obs)
    fig, ax = plt.subplots()
    viz.draw_scene(ax, sc)
    coll = [c for c in ax.collections if isinstance(c, PatchCollection)]
    assert len(coll) == 1 and len(coll[0].get_paths()) == n
    assert not ax.texts  # no name labels
    few = dataclasses.replace(base, obstacles=obs[:3])
    fig, ax = plt.subplots()
    viz.draw_scene(ax, few)
    assert [t.get_text() for t in ax.texts] == ["d0", "d1", "d2"]


def test_profiles_draw_the_turn_rate_and_wheel_speed_limits_when_given(app4):
    """+-omega_max on the omega panel, +-wheel_speed_max on the wheel-speed panel (in place of
    +-v_max / r) when the scene gives them."""
    from dataclasses import replace
    p, _, _, s = app4
    robot = replace(p.scene.robot, wheel_speed_max=3.0, motor_no_load_speed=4.0)
    limits = replace(p.scene.limits, omega_max=0.5)
    axes = viz.plot_profiles(s, limits, robot).axes
    assert sorted(l.get_ydata()[0] for l in axes[1].lines[1:]) == [-0.5, 0.5]  # +-omega_max
    assert sorted(l.get_ydata()[0] for l in axes[5].lines[2:]) == [-3.0, 3.0]  # +-wheel_speed_max


def test_profiles_motor_panel_draws_each_wheel_in_its_motors_plane(app4):
    """A robot with a DC motor line gets a seventh panel: each wheel's (omega_w, tau) against the
    diamond |tau| / tau_max + |omega_w| / omega_nl = 1, and the peak of that sum in a line of text."""
    import dataclasses
    p, _, _, s = app4
    nl = 3.0  # rad/s, below app4's wheel speeds' peak so the diamond and the traces meet
    robot = dataclasses.replace(p.scene.robot, motor_no_load_speed=nl, wheel_speed_max=2.5)
    fig = viz.plot_profiles(s, p.scene.limits, robot)
    assert len(fig.axes) == 7
    motor = fig.axes[6]
    w_r = (s.v + robot.half_track * s.omega) / robot.wheel_radius
    w_l = (s.v - robot.half_track * s.omega) / robot.wheel_radius
    for line, (w, tau) in zip(motor.lines, [(w_r, s.tau_r), (w_l, s.tau_l)]):
        np.testing.assert_allclose(line.get_xdata(), w)
        np.testing.assert_allclose(line.get_ydata(), tau)
    diamond = [l for l in motor.lines if l.get_gid() == "motor line"][0]
    xs, ys = np.asarray(diamond.get_xdata()), np.asarray(diamond.get_ydata())
    np.testing.assert_allclose(np.abs(ys) / robot.tau_max + np.abs(xs) / nl, 1.0)  # its corners on the limit
    assert sorted(set(np.round(xs, 12))) == [-nl, 0.0, nl]
    verticals = sorted(l.get_xdata()[0] for l in motor.lines if l.get_linestyle() == ":")
    assert verticals == [-2.5, 2.5]  # +-wheel_speed_max
    peak = max(np.max(np.abs(tau) / robot.tau_max + np.abs(w) / nl) for w, tau in [(w_r, s.tau_r), (w_l, s.tau_l)])
    assert [t.get_text() for t in motor.texts] == [f"peak of |tau|/tau_max + |omega_w|/omega_nl: {peak:.3g} (limit 1)"]
    # the first six panels are those of a robot without a motor line, sharing their time axis
    np.testing.assert_allclose(fig.axes[5].lines[0].get_ydata(), w_r)
    assert fig.axes[5].get_shared_x_axes().joined(fig.axes[0], fig.axes[5])
    assert len(viz.plot_profiles(s, p.scene.limits, p.scene.robot).axes) == 6  # no motor line: no panel
