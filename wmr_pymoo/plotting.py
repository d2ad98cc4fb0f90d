"""Figures: the scene and planned path, the Pareto front, the profiles (the only matplotlib import)."""
from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.collections import LineCollection, PatchCollection  # noqa: E402
from matplotlib.patches import Circle, Polygon  # noqa: E402
import numpy as np  # noqa: E402

from .export import atomic_output  # noqa: E402


#: Scenes with more obstacles draw their fixed obstacles as one collection and without name labels.
MAX_DRAWN_ONE_BY_ONE = 32


def _save(fig, path) -> Path:
    """Save atomically: write a temporary file in the same folder, then rename it."""
    try:
        with atomic_output(path) as tmp:
            fig.savefig(tmp, dpi=120, bbox_inches="tight")
    finally:
        plt.close(fig)
    return Path(path)


def draw_scene(ax, scene, times=(0.0,), trajectory=None, obstacles: bool = True):
    """Workspace, obstacles (moving ones at each of ``times``, fading), start and goal(s).

    Parameters
    ----------
    ax : matplotlib Axes
    scene : Scene
    times : sequence of float
        Times (s) at which moving obstacles and a moving goal are drawn.
    trajectory : TrajectorySamples, optional
        If given, the robot footprint is drawn at the same times.
    obstacles : bool
        Draw the obstacles (``animate`` draws its own, moved frame by frame).
    """
    x0, x1, y0, y1 = scene.workspace
    ax.add_patch(Polygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], fill=False, ls="--", lw=0.8, ec="0.5"))
    cmap = plt.get_cmap("viridis")
    times = list(times)
    many = len(scene.obstacles) > MAX_DRAWN_ONE_BY_ONE
    fixed = []
    for ob in scene.obstacles if obstacles else ():
        moving = bool(np.any(ob.velocity))
        for i, t in enumerate(times if moving else [0.0]):
            color = cmap(i / max(1, len(times) - 1)) if moving else "0.35"
            alpha = 0.85 if not moving else 0.35 + 0.5 * (i + 1) / len(times)
            if ob.kind == "circle":
                patch = Circle(ob.at(t), ob.radius, fc=color, ec="k", lw=0.5, alpha=alpha)
            else:
                patch = Polygon(ob.at(t), closed=True, fc=color, ec="k", lw=0.5, alpha=alpha)
            if many and not moving:
                fixed.append(patch)
            else:
                ax.add_patch(patch)
        if not many:
            ax.annotate(ob.name, ob.centroid, fontsize=7, ha="center", va="center", color="k",
                        bbox=dict(boxstyle="round,pad=0.15", fc="w", ec="none", alpha=0.7))
    if fixed:  # one artist for a large field of fixed obstacles, unlabelled (drawing stays fast)
        ax.add_collection(PatchCollection(fixed, match_original=True))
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
    """``plot_path`` saved to a PNG."""
    return _save(plot_path(scene, samples, n_times=n_times, title=title), path)


def front_figure(fronts: dict, path, best: dict | None = None, title: str = "") -> Path:
    """``plot_fronts`` saved to a PNG."""
    return _save(plot_fronts(fronts, best=best, title=title), path)


def profiles_figure(samples, limits, robot, path, title: str = "") -> Path:
    """``plot_profiles`` saved to a PNG."""
    return _save(plot_profiles(samples, limits, robot, title=title), path)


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


# --- figures for notebooks and scripts: each returns its matplotlib Figure, nothing is saved ---

def plot_path(scene, samples, n_times: int = 6, ax=None, title: str = ""):
    """Scene, path coloured by speed, footprint and moving items at ``n_times`` common times.

    Returns the Figure. The path is the ``LineCollection`` in ``ax.collections`` whose segments join
    consecutive ``(samples.x, samples.y)``; footprints are the unfilled circles of robot radius.
    """
    fig, ax = _fig_ax(ax, (6.5, 6))
    times = np.linspace(0.0, samples.t[-1], n_times)
    draw_scene(ax, scene, times, trajectory=samples)
    pts = np.column_stack([samples.x, samples.y])
    lc = LineCollection(np.stack([pts[:-1], pts[1:]], axis=1), cmap="plasma", linewidths=2.5)
    lc.set_array(0.5 * (samples.v[:-1] + samples.v[1:]))
    lc.set_gid("path")
    ax.add_collection(lc)
    fig.colorbar(lc, ax=ax, label="speed (m/s)", shrink=0.8)
    ax.set_title(title or f"{scene.name}: T = {samples.t[-1]:.2f} s", fontsize=9)
    ax.legend(loc="best", fontsize=7)
    return fig


def plot_fronts(fronts: dict, best: dict | None = None, ax=None, title: str = ""):
    """Pareto fronts (label -> F (n, 2)), sorted by T, with compromise solutions as stars."""
    fig, ax = _fig_ax(ax, (6, 4.5))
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
    return fig


def plot_profiles(samples, limits, robot, title: str = ""):
    """v, omega, |p''|, |p'''|, tau_r, tau_l over time (first line of each axes) with limit lines."""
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
    return fig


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
        pax.set_title(f"T = {front_F[k, 0]:.1f} s, effort = {front_F[k, 1]:.3g}", fontsize=8)
    ax.set_xlabel("T (s)")
    ax.set_ylabel("effort")
    ax.set_title("front", fontsize=9)
    fig.tight_layout()
    return fig


def plot_convergence(curves: dict, ax=None, title: str = ""):
    """Hypervolume against evaluations; ``curves`` maps label -> (n_evals, hv) or a list of such
    pairs (one per seed; drawn thin, with their median on a common grid drawn thick)."""
    fig, ax = _fig_ax(ax, (6, 4))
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
    ax.set_xlabel("evaluations")
    ax.set_ylabel("hypervolume (normalized)")
    ax.set_title(title, fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return fig


def _fig_ax(ax, size):
    if ax is None:
        fig, ax = plt.subplots(figsize=size)
        return fig, ax
    return ax.figure, ax


def animation_frames(samples, fps: float, max_frames: int = 300) -> np.ndarray:
    """Frame times: ``fps`` frames per second of trajectory time, at most ``max_frames``."""
    T = float(samples.t[-1])
    n = int(min(max_frames, max(2, np.ceil(T * fps) + 1)))
    return np.linspace(0.0, T, n)


def animate(scene, samples, path, fps: float = 10.0, max_frames: int = 300, interval_ms: int = 50) -> Path:
    """Animate the robot driving ``samples`` among the (moving) obstacles to a GIF or an MP4.

    GIF through Pillow; ``.mp4`` needs ffmpeg (``matplotlib.animation.FFMpegWriter.isAvailable()``).
    The file is written atomically.  Frame i shows the robot and the moving items at time
    ``animation_frames(samples, fps, max_frames)[i]``.
    """
    from matplotlib import animation

    path = Path(path)
    if path.suffix not in (".gif", ".mp4"):
        raise ValueError(f"animation file must end in .gif or .mp4, got {path.name!r}")
    if path.suffix == ".mp4" and not animation.FFMpegWriter.isAvailable():
        raise ValueError("MP4 needs ffmpeg, which is not installed; write a .gif instead")
    frames = animation_frames(samples, fps, max_frames)
    fig, ax = plt.subplots(figsize=(6, 6))
    draw_scene(ax, scene, [0.0], obstacles=False)
    ax.plot(samples.x, samples.y, color="0.6", lw=1, ls="--")
    obstacle_patches = []
    for ob in scene.obstacles:
        patch = Circle(ob.at(0.0), ob.radius) if ob.kind == "circle" else Polygon(ob.at(0.0), closed=True)
        patch.set(fc="0.35", ec="k", lw=0.5, alpha=0.85)
        ax.add_patch(patch)
        obstacle_patches.append((ob, patch))
    robot = Circle((samples.x[0], samples.y[0]), scene.robot.radius, fc="tab:blue", alpha=0.35, ec="tab:blue")
    ax.add_patch(robot)
    heading, = ax.plot([], [], color="tab:blue", lw=2)
    goal, = ax.plot([], [], "*", color="tab:red", ms=14)
    label = ax.text(0.02, 0.97, "", transform=ax.transAxes, va="top", fontsize=9)

    def update(i):
        t = frames[i]
        k = int(np.clip(np.searchsorted(samples.t, t), 0, len(samples.t) - 1))
        x, y, th = samples.x[k], samples.y[k], samples.theta[k]
        robot.center = (x, y)
        r = scene.robot.radius
        heading.set_data([x, x + r * np.cos(th)], [y, y + r * np.sin(th)])
        for ob, patch in obstacle_patches:
            if ob.kind == "circle":
                patch.center = tuple(ob.at(t))
            else:
                patch.set_xy(ob.at(t))
        g = scene.goal_at(t) if np.any(scene.goal_velocity) else scene.goal
        goal.set_data([g[0]], [g[1]])
        label.set_text(f"t = {t:5.1f} s   v = {samples.v[k]:.3f} m/s")
        return [robot, heading, goal, label] + [p for _, p in obstacle_patches]

    anim = animation.FuncAnimation(fig, update, frames=len(frames), interval=interval_ms, blit=False)
    writer = animation.PillowWriter(fps=1000.0 / interval_ms) if path.suffix == ".gif" \
        else animation.FFMpegWriter(fps=1000.0 / interval_ms)
    try:
        with atomic_output(path) as tmp:
            anim.save(tmp, writer=writer)
    finally:
        plt.close(fig)
    return path


# --------------------------------------------------------------------------------------------
# benchmark figures (wmr_pymoo.benchmark.report)
# --------------------------------------------------------------------------------------------

def _panel_grid(n: int, ncols: int = 5, size=(3.2, 2.6)):
    ncols = max(1, min(ncols, n))
    nrows = max(1, -(-n // ncols))
    fig, axes = plt.subplots(nrows, ncols, figsize=(size[0] * ncols, size[1] * nrows), squeeze=False)
    for ax in axes.ravel()[n:]:
        ax.set_visible(False)
    return fig, axes.ravel()


def _algo_colors(names):
    cmap = plt.get_cmap("tab20")
    return {a: cmap(i % 20) for i, a in enumerate(names)}


def benchmark_convergence_figure(curves: dict, path, labels: dict | None = None) -> Path:
    """One panel per problem: median hypervolume against evaluations, one line per algorithm.

    ``curves``: problem -> algorithm -> (n_eval list, median HV list).
    """
    labels = labels or {}
    names = list(dict.fromkeys(a for c in curves.values() for a in c))
    colors = _algo_colors(names)
    fig, axes = _panel_grid(len(curves))
    for ax, (prob, per_alg) in zip(axes, curves.items()):
        for a, (x, y) in per_alg.items():
            lw = 2.2 if a == "hmode" else 1.1
            ax.plot(x, y, color=colors[a], lw=lw, label=labels.get(a, a))
        ax.set_title(prob, fontsize=9)
        ax.set_xlabel("evaluations", fontsize=8)
        ax.set_ylabel("median HV", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
    handles = [plt.Line2D([], [], color=colors[a], lw=2.2 if a == "hmode" else 1.1, label=labels.get(a, a))
               for a in names]
    fig.legend(handles=handles, loc="lower center", ncol=min(7, len(names)), fontsize=8, frameon=False,
               bbox_to_anchor=(0.5, -0.02 - 0.03 * (len(names) > 7)))
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    return _save(fig, path)


def benchmark_boxplot_figure(values: dict, path, labels: dict | None = None, ylabel: str = "",
                             log: bool = False) -> Path:
    """One panel per problem: box plot of the per-seed values of each algorithm.

    ``values``: problem -> algorithm -> list of values; non-finite values (IGD+ of a run without a
    feasible point) are left out, and an algorithm with none is shown as an empty slot; with
    ``log`` values <= 0 are left out too.
    """
    labels = labels or {}
    names = list(dict.fromkeys(a for c in values.values() for a in c))
    colors = _algo_colors(names)
    fig, axes = _panel_grid(len(values))
    for ax, (prob, per_alg) in zip(axes, values.items()):
        algs = list(per_alg)
        data = []
        for a in algs:
            v = np.asarray([x for x in per_alg[a] if x is not None], dtype=float)
            v = v[np.isfinite(v)]
            if log:
                v = v[v > 0]
            data.append(v if len(v) else np.array([np.nan]))
        bp = ax.boxplot(data, patch_artist=True, widths=0.6, showfliers=True,
                        flierprops={"markersize": 2})
        for patch, a in zip(bp["boxes"], algs):
            patch.set_facecolor(colors[a])
            patch.set_alpha(0.8)
        ax.set_xticks(range(1, len(algs) + 1))
        ax.set_xticklabels([labels.get(a, a) for a in algs], rotation=75, fontsize=6)
        if log and any(np.isfinite(d).any() for d in data):
            ax.set_yscale("log")
        ax.set_title(prob, fontsize=9)
        ax.set_ylabel(ylabel, fontsize=7)
        ax.tick_params(axis="y", labelsize=7)
        ax.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    return _save(fig, path)


def benchmark_attainment_figure(data: dict, path, labels: dict | None = None, show=("hmode", "mode",
                                "nsga2_paper", "nsga2", "smsemoa")) -> Path:
    """One panel per problem: median empirical attainment surfaces (staircases) of some algorithms.

    ``data``: problem -> {"surfaces": algorithm -> (n, 2) points, "reference": (m, 2) or None}.
    Only the algorithms in ``show`` are drawn (all of them if none of ``show`` is present).
    """
    labels = labels or {}
    names = list(dict.fromkeys(a for d in data.values() for a in d["surfaces"]))
    colors = _algo_colors(names)
    fig, axes = _panel_grid(len(data))
    for ax, (prob, d) in zip(axes, data.items()):
        ref = d.get("reference")
        if ref is not None and len(ref):
            r = np.asarray(ref)
            ax.plot(r[:, 0], r[:, 1], ".", color="0.6", ms=2, label="reference front")
        surf = {a: s for a, s in d["surfaces"].items() if a in show} or d["surfaces"]
        for a, S in surf.items():
            S = np.asarray(S, dtype=float).reshape(-1, 2)
            if not len(S):
                continue
            S = S[np.argsort(S[:, 0])]
            ax.step(S[:, 0], S[:, 1], where="post", color=colors[a], lw=1.4 if a == "hmode" else 1.0,
                    label=labels.get(a, a))
        ax.set_title(prob, fontsize=9)
        ax.set_xlabel("f1", fontsize=8)
        ax.set_ylabel("f2", fontsize=8)
        ax.tick_params(labelsize=7)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=6)
    fig.tight_layout()
    return _save(fig, path)
