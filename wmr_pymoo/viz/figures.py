"""Figures of trajectories, fronts and runs: each ``plot_*`` returns its matplotlib Figure and takes
``ax=`` to draw into an existing Axes (``plot_profiles``: six Axes, seven with a motor line); nothing is saved here
(``files.py`` writes them to PNG files)."""
from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.collections import LineCollection
import numpy as np

from wmr_pymoo.model.physics import motor_lines, wheel_speeds
from wmr_pymoo.viz.scene import draw_scene, fig_ax, legend_outside, robot_patch, time_colorbar

__all__ = ["LIMIT_SHOWN", "mark_collision", "plot_compromise_paths", "plot_convergence", "plot_front_to_paths", "plot_fronts", "plot_fronts_comparison",
           "plot_path", "plot_profiles"]


def plot_path(scene, samples, n_times: int = 6, ax=None, title: str = ""):
    """Scene, path coloured by speed, footprint (with heading and ``t =``) and moving items at
    ``n_times`` common times, coloured by time (its colour bar beside the speed's).

    Returns the Figure. The path is the ``LineCollection`` in ``ax.collections`` whose segments join
    consecutive ``(samples.x, samples.y)``; footprints are the unfilled circles of robot radius.  A
    trajectory that enters an obstacle (negative clearance) has its deepest sample marked with a
    red cross and its footprint there, labelled with the time and the clearance; the legend sits
    below the map.
    """
    fig, ax = fig_ax(ax, (6.5, 6))
    times = np.linspace(0.0, samples.t[-1], n_times)
    draw_scene(ax, scene, times, trajectory=samples)
    pts = np.column_stack([samples.x, samples.y])
    lc = LineCollection(np.stack([pts[:-1], pts[1:]], axis=1), cmap="plasma", linewidths=2.5)
    lc.set_array(0.5 * (samples.v[:-1] + samples.v[1:]))
    lc.set_gid("path")
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="speed along the path (m/s)", shrink=0.8, pad=0.02)
    time_colorbar(fig, ax, times, beside=True)
    mark_collision(ax, scene, samples)
    ax.set_title(title or f"{scene.name}: T = {samples.t[-1]:.2f} s", fontsize=9)
    legend_outside(ax)
    return fig


def mark_collision(ax, scene, samples):
    """Mark where ``samples`` is deepest inside an obstacle (clearance < 0): a red cross at the
    robot's centre, its footprint in red, and ``collision at t = ... s`` with the clearance.
    Returns the sample's index, or None when the clearance never goes below zero."""
    c = np.asarray(samples.clearance, dtype=float)
    if not np.any(np.isfinite(c) & (c < 0)):
        return None
    k = int(np.nanargmin(c))
    x, y = samples.x[k], samples.y[k]
    ax.add_patch(robot_patch(scene.robot, x, y, samples.theta[k], fill=False, ec="red", lw=1.8, ls="-", gid="collision"))
    ax.plot([x], [y], "x", color="red", ms=10, mew=2.5,
            label=f"collision at t = {samples.t[k]:.2f} s (clearance {c[k]:.3f} m)")
    ax.annotate(f"collision\nt = {samples.t[k]:.2f} s", (x, y), xytext=(12, 12), textcoords="offset points",
                fontsize=8, color="red", fontweight="bold",
                bbox=dict(boxstyle="round,pad=0.2", fc="w", ec="red", alpha=0.85))
    return k


def plot_fronts(fronts: dict, best: dict | None = None, ax=None, title: str = ""):
    """Pareto fronts (label -> F (n, 2)), sorted by T, with compromise solutions as stars."""
    fig, ax = fig_ax(ax, (6, 4.5))
    for label, F in fronts.items():
        F = np.asarray(F)
        order = np.argsort(F[:, 0])
        line, = ax.plot(F[order, 0], F[order, 1], "o-", ms=4, lw=0.8, label=f"{label} ({len(F)})")
        if best and label in best:
            b = np.asarray(best[label])
            ax.plot(b[0], b[1], "*", ms=16, color=line.get_color(), mec="k", label=f"{label} compromise")
    _front_axes(ax, title)
    return fig



#: A profile's axis includes its limit when the data reach this fraction of it; below, the axis is
#: scaled to the data and a line of text gives the limit (a small robot's torques are 1 % of theirs).
LIMIT_SHOWN = 0.2


def plot_profiles(samples, limits, robot, title: str = "", ax=None):
    """v, omega, |p''|, |p'''|, the wheel torques and the wheel speeds over time, with the limits.

    Each panel is scaled to its data; the limit lines (dashed red) are drawn in every panel that has
    one, and where the data stay below ``LIMIT_SHOWN`` of the limit, the line lies outside the
    axis and a line of text in the panel gives the limit and the peak's share of it.  The omega panel
    draws +-``limits.omega_max`` when the scene gives it.  Panels 5 and 6 hold two lines each: tau_r
    then tau_l (N m, limit +-tau_max) and the right then left wheel speed (v +- b omega) / r (rad/s;
    the dashed lines +-``robot.wheel_speed_max`` when given, else +-v_max / r, driving straight at
    v_max).  Samples without wheel speeds (a ``best.csv`` of 11 columns) get them from v and omega
    (``physics.wheel_speeds``).

    When the robot has a DC motor line (``robot.motor_no_load_speed``), a seventh panel, the full
    width of a fourth row, draws each wheel's path in its motor's torque-speed plane (omega_w, tau):
    the motor's limit |tau| / tau_max + |omega_w| / omega_nl <= 1 (the diamond, ``gid`` "motor
    line"), +-tau_max and +-``robot.wheel_speed_max`` when given, and a line of text with the peak
    of the left-hand side over both wheels (``physics.motor_lines``: the search's and the NLP's rows).

    Parameters
    ----------
    samples : TrajectorySamples
    limits : Limits
    robot : RobotParams
    title : str
        Figure title (only when the Figure is made here).
    ax : array of six (or seven) matplotlib Axes, optional
        Drawn into in row order (e.g. ``plt.subplots(3, 2)[1]`` or six Axes of a larger figure); a
        seventh Axes gets the motor panel (when the robot has a motor line); default: a new Figure,
        3 x 2 with shared time axes, plus the motor row when there is a motor line.

    Returns the Figure.
    """
    motor = robot.motor_no_load_speed is not None
    if ax is None:
        if motor:
            fig = plt.figure(figsize=(9, 10))
            grid = fig.add_gridspec(4, 2, height_ratios=(1, 1, 1, 1.3))
            first = fig.add_subplot(grid[0, 0])
            axes = np.array([first] + [fig.add_subplot(grid[i // 2, i % 2], sharex=first) for i in range(1, 6)]
                            + [fig.add_subplot(grid[3, :])], dtype=object)
        else:
            fig, axes = plt.subplots(3, 2, figsize=(9, 7.5), sharex=True)
    else:
        axes = np.asarray(ax, dtype=object)
        if axes.size not in (6, 7):
            raise ValueError(f"ax: expected six (or seven, the motor panel's last) Axes, got {axes.size}")
        fig = axes.flat[0].figure
    w_r, w_l = samples.omega_right, samples.omega_left
    if w_r is None or w_l is None:
        w_r, w_l = wheel_speeds(samples.v, samples.omega, robot.half_track, robot.wheel_radius)
    wheel_limit = robot.wheel_speed_max if robot.wheel_speed_max is not None else limits.v_max / robot.wheel_radius
    rows = [("speed v (m/s)", [("v", samples.v)], limits.v_max, False, "m/s"),
            ("turn rate omega (rad/s)", [("omega", samples.omega)], limits.omega_max, True, "rad/s"),
            ("acceleration |p''| (m/s²)", [("|p''|", samples.acc)], limits.a_max, False, "m/s²"),
            ("jerk |p'''| (m/s³)", [("|p'''|", samples.jerk)], limits.j_max, False, "m/s³"),
            ("wheel torque (N·m)", [("tau_r (right)", samples.tau_r), ("tau_l (left)", samples.tau_l)],
             robot.tau_max, True, "N·m"),
            ("wheel speed (rad/s)", [("right", w_r), ("left", w_l)], wheel_limit, True, "rad/s")]
    flat = list(axes.flat)
    if len(flat) == 7:
        if motor:
            _motor_panel(flat[6], samples.tau_r, samples.tau_l, w_r, w_l, robot)
        flat = flat[:6]
    for a, (label, lines, lim, symmetric, unit) in zip(flat, rows):
        for name, y in lines:
            a.plot(samples.t, y, lw=1.2, label=name)
        values = np.concatenate([np.asarray(y, dtype=float) for _, y in lines])
        lo, hi = float(np.nanmin(values)), float(np.nanmax(values))
        peak = max(abs(lo), abs(hi))
        if lim is not None:
            a.axhline(lim, color="r", ls="--", lw=0.8)
            if symmetric:
                a.axhline(-lim, color="r", ls="--", lw=0.8)
            if peak >= LIMIT_SHOWN * lim:
                hi = max(hi, lim)
                lo = min(lo, -lim) if symmetric else lo
            else:
                what = ("v_max / r" if label.startswith("wheel speed") and robot.wheel_speed_max is None
                        else "limit")
                a.text(0.01, 0.03, f"{what} {'±' if symmetric else ''}{lim:.3g} {unit} off scale: peak "
                       f"{100 * peak / lim:.1f} % of it", transform=a.transAxes, fontsize=7, color="r")
        lo = lo if symmetric else min(lo, 0.0)
        margin = 0.08 * max(hi - lo, 1e-12)
        a.set_ylim(lo - margin, hi + margin)
        a.set_ylabel(label, fontsize=8)
        a.grid(alpha=0.3)
        if len(lines) > 1:
            a.legend(fontsize=7, loc="upper right")
    for a in flat[-2:]:
        a.set_xlabel("t (s)")
    if ax is None:
        fig.suptitle(title, fontsize=9)
        fig.tight_layout()
    return fig


def _motor_panel(a, tau_r, tau_l, w_r, w_l, robot) -> None:
    """Each wheel's (omega_w, tau) against its DC motor's limit (``plot_profiles``' seventh panel)."""
    nl, tau_max = robot.motor_no_load_speed, robot.tau_max
    a.plot(w_r, tau_r, lw=1.0, label="right wheel")
    a.plot(w_l, tau_l, lw=1.0, label="left wheel")
    line, = a.plot([nl, 0.0, -nl, 0.0, nl], [0.0, tau_max, 0.0, -tau_max, 0.0], color="r", lw=0.8,
                   label="motor limit |tau|/tau_max + |omega_w|/omega_nl = 1")
    line.set_gid("motor line")
    for sign in (1.0, -1.0):
        a.axhline(sign * tau_max, color="r", ls="--", lw=0.8)
        if robot.wheel_speed_max is not None:
            a.axvline(sign * robot.wheel_speed_max, color="r", ls=":", lw=0.8)
    use = max(float(np.max(np.abs(np.concatenate(motor_lines(np.asarray(tau), np.asarray(w), tau_max, nl)))))
              for tau, w in ((tau_r, w_r), (tau_l, w_l)))
    a.text(0.01, 0.03, f"peak of |tau|/tau_max + |omega_w|/omega_nl: {use:.3g} (limit 1)", transform=a.transAxes,
           fontsize=7, color="r")
    a.set_xlabel("wheel speed omega_w (rad/s)", fontsize=8)
    a.set_ylabel("wheel torque (N·m)", fontsize=8)
    a.grid(alpha=0.3)
    a.legend(fontsize=7, loc="upper right")


def plot_front_to_paths(problem, front_X, front_F, n: int = 4, n_samples: int = 400):
    """A few solutions spread along the front (left) and their paths side by side (right)."""
    front_F = np.asarray(front_F)
    order = np.argsort(front_F[:, 0])
    picks = order[np.unique(np.round(np.linspace(0, len(order) - 1, min(n, len(order)))).astype(int))]
    fig = plt.figure(figsize=(4 + 3.2 * len(picks), 4))
    grid = fig.add_gridspec(1, len(picks) + 1)
    ax = fig.add_subplot(grid[0, 0])
    ax.plot(front_F[order, 0], front_F[order, 1], "o-", ms=3, lw=0.8, color="0.5")
    colors = plt.get_cmap("tab10")
    for j, k in enumerate(picks):
        ax.plot(*front_F[k], "o", ms=9, color=colors(j))
        pax = fig.add_subplot(grid[0, j + 1])
        s = problem.trajectory(front_X[k]).sample(n=n_samples)
        draw_scene(pax, problem.scene, np.linspace(0, s.t[-1], 4))
        pax.plot(s.x, s.y, color=colors(j), lw=2)
        pax.set_title(f"T = {front_F[k, 0]:.1f} s, effort = {front_F[k, 1]:.3g} s", fontsize=8)
    ax.set_xlabel("T (s)")
    ax.set_ylabel("effort (s)")
    ax.set_title("front", fontsize=9)
    fig.tight_layout()
    return fig


def plot_convergence(curves: dict, ax=None, title: str = ""):
    """Hypervolume against evaluations; ``curves`` maps label -> (n_evals, hv) or a list of such
    pairs (one per seed; drawn thin, with their median on a common grid drawn thick)."""
    fig, ax = fig_ax(ax, (6, 4))
    for j, (label, runs) in enumerate(curves.items()):
        runs = [runs] if isinstance(runs, tuple) else list(runs)
        color = plt.get_cmap("tab10")(j)
        for n_eval, hv in runs:
            ax.plot(n_eval, hv, color=color, lw=0.6 if len(runs) > 1 else 1.5, alpha=0.5 if len(runs) > 1 else 1)
        if len(runs) > 1:
            grid = np.asarray(runs[0][0], dtype=float)
            med = np.median([np.interp(grid, r[0], r[1]) for r in runs], axis=0)
            ax.plot(grid, med, color=color, lw=2, label=f"{label} (median of {len(runs)})")
        else:
            ax.lines[-1].set_label(label)
    _decorate(ax, "evaluations", "hypervolume (normalized)", title)
    return fig


def plot_compromise_paths(scene, paths: dict, times=(0.0,), title: str = "", ax=None):
    """Scene with several compromise paths (label -> TrajectorySamples), moving items at ``times``.

    Parameters
    ----------
    scene : Scene
    paths : dict
        Label -> ``TrajectorySamples`` of that algorithm's compromise solution.
    times : sequence of float
        Times (s) at which moving obstacles and a moving goal are drawn, and the robot's positions
        then marked with dots.
    title : str
    ax : matplotlib Axes, optional

    Returns the Figure.
    """
    fig, ax = fig_ax(ax, (6.5, 6))
    draw_scene(ax, scene, times)
    time_colorbar(fig, ax, times, label="time t (s) of the moving items and the dots")
    for label, s in paths.items():
        ax.plot(s.x, s.y, lw=2, label=f"{label}: T = {s.t[-1]:.2f} s")
        for t in times:  # where the robot is when the moving items are drawn
            k = int(np.argmin(np.abs(s.t - t)))
            ax.plot(s.x[k], s.y[k], ".", color="k", ms=4)
    ax.set_title(title or scene.name, fontsize=9)
    legend_outside(ax)
    return fig


def plot_fronts_comparison(fronts: dict, highlight: dict | None = None, best: dict | None = None, title: str = "",
                           ax=None):
    """Several runs' fronts per algorithm: all thin, one highlighted run per algorithm bold.

    Parameters
    ----------
    fronts : dict
        Label -> list of fronts, each an (n, 2) array (one per seed).
    highlight : dict, optional
        Label -> index into that label's list of the front drawn bold (default: none).
    best : dict, optional
        Label -> (F1, F2) of a compromise solution, marked with a star.
    title : str
    ax : matplotlib Axes, optional

    Returns the Figure.
    """
    fig, ax = fig_ax(ax, (6.5, 4.8))
    colors = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for c, (label, Fs) in zip(colors, fronts.items()):
        k = (highlight or {}).get(label)
        for i, F in enumerate(Fs):
            F = np.asarray(F).reshape(-1, 2)
            o = np.argsort(F[:, 0], kind="stable")
            if i == k:
                ax.plot(F[o, 0], F[o, 1], "o-", color=c, ms=4, lw=1.0, label=f"{label} highlighted run ({len(F)})")
            else:
                ax.plot(F[o, 0], F[o, 1], ".-", color=c, ms=2, lw=0.5, alpha=0.35)
        if best and label in best:
            b = np.asarray(best[label])
            ax.plot(b[0], b[1], "*", ms=15, color=c, mec="k", label=f"{label} compromise")
    _front_axes(ax, title)
    return fig


def _front_axes(ax, title):
    _decorate(ax, "F1 = travel time T (s)", "F2 = effort (s): ∫ (τ_r² + τ_l²) / τ_max² dt", title)


def _decorate(ax, xlabel, ylabel, title):
    """Axis labels, a small title, a light grid and a small legend."""
    ax.set_xlabel(xlabel)
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
