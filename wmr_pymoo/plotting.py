"""Figures: the scene and planned path, the Pareto front, the profiles (the only matplotlib import)."""
from __future__ import annotations

import os
from pathlib import Path
import tempfile

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402
import numpy as np  # noqa: E402


def _save(fig, path) -> Path:
    """Save atomically: write a temporary file in the same folder, then rename it."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.stem}-", suffix=path.suffix, dir=path.parent)
    os.close(fd)
    try:
        fig.savefig(tmp, dpi=120, bbox_inches="tight")
        os.replace(tmp, path)
    finally:
        plt.close(fig)
        if os.path.exists(tmp):
            os.unlink(tmp)
    return path


def draw_scene(ax, scene, times=(0.0,), trajectory=None):
    """Workspace, obstacles (moving ones at each of ``times``, fading), start and goal(s).

    Parameters
    ----------
    ax : matplotlib Axes
    scene : Scene
    times : sequence of float
        Times (s) at which moving obstacles and a moving goal are drawn.
    trajectory : TrajectorySamples, optional
        If given, the robot footprint is drawn at the same times.
    """
    x0, x1, y0, y1 = scene.workspace
    ax.add_patch(Polygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], fill=False, ls="--", lw=0.8, ec="0.5"))
    cmap = plt.get_cmap("viridis")
    times = list(times)
    for ob in scene.obstacles:
        moving = bool(np.any(ob.velocity))
        for i, t in enumerate(times if moving else [0.0]):
            color = cmap(i / max(1, len(times) - 1)) if moving else "0.35"
            alpha = 0.85 if not moving else 0.35 + 0.5 * (i + 1) / len(times)
            if ob.kind == "circle":
                ax.add_patch(Circle(ob.at(t), ob.radius, fc=color, ec="k", lw=0.5, alpha=alpha))
            else:
                ax.add_patch(Polygon(ob.at(t), closed=True, fc=color, ec="k", lw=0.5, alpha=alpha))
        label_at = ob.centroid
        ax.annotate(ob.name, label_at, fontsize=7, ha="center", va="center", color="w" if not moving else "k")
    ax.plot(*scene.start, "o", color="tab:green", ms=8, label="start")
    if np.any(scene.goal_velocity):
        ts = np.asarray(times if len(times) > 1 else [0.0])
        track = scene.goal_at(ts)
        ax.plot(track[:, 0], track[:, 1], ":", color="tab:red", lw=1)
        for i, g in enumerate(track):
            ax.plot(*g, "*", color=cmap(i / max(1, len(track) - 1)), ms=10, mec="tab:red")
        ax.plot([], [], "*", color="tab:red", ms=10, label="goal (moving)")
    else:
        ax.plot(*scene.goal, "*", color="tab:red", ms=12, label="goal")
    if trajectory is not None:
        for i, t in enumerate(times):
            k = int(np.argmin(np.abs(trajectory.t - t)))
            ax.add_patch(Circle((trajectory.x[k], trajectory.y[k]), scene.robot.radius, fill=False,
                                ec=cmap(i / max(1, len(times) - 1)), lw=1.2))
    pad = scene.robot.radius
    ax.set_xlim(x0 - pad, x1 + pad)
    ax.set_ylim(y0 - pad, y1 + pad)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def scene_figure(scene, path, n_times: int = 5, horizon: float | None = None) -> Path:
    """Draw a scene alone (moving things at ``n_times`` times over ``horizon`` s) to a PNG."""
    fig, ax = plt.subplots(figsize=(6, 6))
    moving = any(np.any(o.velocity) for o in scene.obstacles) or np.any(scene.goal_velocity)
    horizon = horizon if horizon is not None else scene.duration_bounds[1] * scene.segments / 2
    times = np.linspace(0.0, horizon, n_times) if moving else [0.0]
    draw_scene(ax, scene, times)
    ax.set_title(f"{scene.name}: {scene.description}" + (f"\n(moving items at t = 0 ... {horizon:.0f} s)" if moving else ""),
                 fontsize=9)
    ax.legend(loc="best", fontsize=7)
    return _save(fig, path)


def path_figure(scene, samples, path, n_times: int = 6, title: str = "") -> Path:
    """Scene with the path coloured by speed and the footprint at ``n_times`` times."""
    fig, ax = plt.subplots(figsize=(6.5, 6))
    times = np.linspace(0.0, samples.t[-1], n_times)
    draw_scene(ax, scene, times, trajectory=samples)
    pts = np.column_stack([samples.x, samples.y])
    segs = np.stack([pts[:-1], pts[1:]], axis=1)
    lc = LineCollection(segs, cmap="plasma", linewidths=2.5)
    lc.set_array(0.5 * (samples.v[:-1] + samples.v[1:]))
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="speed (m/s)", shrink=0.8)
    ax.set_title(title or f"{scene.name}: T = {samples.t[-1]:.2f} s", fontsize=9)
    ax.legend(loc="best", fontsize=7)
    return _save(fig, path)


def front_figure(fronts: dict, path, best: dict | None = None, title: str = "") -> Path:
    """Pareto fronts (label -> F of shape (n, 2)) with the compromise solutions marked."""
    fig, ax = plt.subplots(figsize=(6, 4.5))
    for label, F in fronts.items():
        F = np.asarray(F)
        order = np.argsort(F[:, 0])
        line, = ax.plot(F[order, 0], F[order, 1], "o-", ms=4, lw=0.8, label=f"{label} ({len(F)})")
        if best and label in best:
            b = np.asarray(best[label])
            ax.plot(b[0], b[1], "*", ms=16, color=line.get_color(), mec="k", label=f"{label} compromise")
    ax.set_xlabel("F1 = travel time T (s)")
    ax.set_ylabel("F2 = actuator effort")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)


def profiles_figure(samples, limits, robot, path, title: str = "") -> Path:
    """v, omega, |p''|, |p'''|, tau_r, tau_l over time with their limits as dashed lines."""
    fig, axes = plt.subplots(3, 2, figsize=(9, 7), sharex=True)
    rows = [("v (m/s)", samples.v, limits.v_max), ("omega (rad/s)", samples.omega, None),
            ("|p''| (m/s^2)", samples.acc, limits.a_max), ("|p'''| (m/s^3)", samples.jerk, limits.j_max),
            ("tau_r (N m)", samples.tau_r, robot.tau_max), ("tau_l (N m)", samples.tau_l, robot.tau_max)]
    for ax, (label, y, lim) in zip(axes.ravel(), rows):
        ax.plot(samples.t, y, lw=1.2)
        if lim is not None:
            ax.axhline(lim, color="r", ls="--", lw=0.8)
            if label.startswith("tau"):
                ax.axhline(-lim, color="r", ls="--", lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    for ax in axes[-1]:
        ax.set_xlabel("t (s)")
    fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return _save(fig, path)


def compromise_paths_figure(scene, paths: dict, path, times=(0.0,), title: str = "") -> Path:
    """Scene with several compromise paths (label -> TrajectorySamples), moving items at ``times``.

    Parameters
    ----------
    scene : Scene
    paths : dict
        Label -> ``TrajectorySamples`` of that algorithm's compromise solution.
    path : str or Path
        PNG to write.
    times : sequence of float
        Times (s) at which moving obstacles and a moving goal are drawn.
    title : str
    """
    fig, ax = plt.subplots(figsize=(6.5, 6))
    draw_scene(ax, scene, times)
    for label, s in paths.items():
        ax.plot(s.x, s.y, lw=2, label=f"{label}: T = {s.t[-1]:.2f} s")
        for t in times:  # where the robot is when the moving items are drawn
            k = int(np.argmin(np.abs(s.t - t)))
            ax.plot(s.x[k], s.y[k], ".", color="k", ms=4)
    ax.set_title(title or scene.name, fontsize=9)
    ax.legend(loc="best", fontsize=7)
    return _save(fig, path)


def fronts_comparison_figure(fronts: dict, path, highlight: dict | None = None, best: dict | None = None,
                             title: str = "") -> Path:
    """Several runs' fronts per algorithm: all thin, one highlighted run per algorithm bold.

    Parameters
    ----------
    fronts : dict
        Label -> list of fronts, each an (n, 2) array (one per seed).
    path : str or Path
        PNG to write.
    highlight : dict, optional
        Label -> index into that label's list of the front drawn bold (default: none).
    best : dict, optional
        Label -> (F1, F2) of a compromise solution, marked with a star.
    title : str
    """
    fig, ax = plt.subplots(figsize=(6.5, 4.8))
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
    ax.set_xlabel("F1 = travel time T (s)")
    ax.set_ylabel("F2 = actuator effort")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return _save(fig, path)
