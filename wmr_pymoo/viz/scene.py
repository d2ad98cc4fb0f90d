"""The scene in a matplotlib Axes: workspace, obstacles (moving ones at several times), start and goal."""
from __future__ import annotations

import matplotlib.pyplot as plt
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle, PathPatch, Polygon
from matplotlib.path import Path
import numpy as np

__all__ = ["MAX_DRAWN_ONE_BY_ONE", "draw_scene", "fig_ax", "move_patch", "obstacle_patch", "plot_scene"]

#: Scenes with more obstacles draw their fixed obstacles as one collection and without name labels.
MAX_DRAWN_ONE_BY_ONE = 32


def obstacle_patch(ob, t: float = 0.0, **style):
    """The patch of an obstacle at time t: a disc, a polygon, or a polygon with holes (a path)."""
    if ob.kind == "circle":
        return Circle(ob.at(t), ob.radius, **style)
    holes = getattr(ob, "holes", ())
    if not holes:
        return Polygon(ob.at(t), closed=True, **style)
    return PathPatch(_rings_path(ob, t), **style)


def move_patch(patch, ob, t: float) -> None:
    """Move an ``obstacle_patch`` to the obstacle's position at time t."""
    if ob.kind == "circle":
        patch.center = tuple(ob.at(t))
    elif isinstance(patch, PathPatch):
        patch.set_path(_rings_path(ob, t))
    else:
        patch.set_xy(ob.at(t))


def _rings_path(ob, t):
    shift = t * ob.velocity
    return Path.make_compound_path(*[Path(np.vstack([r + shift, r[:1] + shift]), closed=True)
                                     for r in (ob.vertices, *ob.holes)])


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
            patch = obstacle_patch(ob, t, fc=color, ec="k", lw=0.5, alpha=alpha)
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


def plot_scene(scene, n_times: int = 5, horizon: float | None = None, ax=None):
    """A scene alone, its moving obstacles and goal at ``n_times`` times over ``horizon`` s.

    ``horizon`` defaults to half the longest travel time the duration bounds allow.  Returns the
    Figure.
    """
    fig, ax = fig_ax(ax, (6, 6))
    moving = any(np.any(o.velocity) for o in scene.obstacles) or np.any(scene.goal_velocity)
    horizon = horizon if horizon is not None else scene.duration_bounds[1] * scene.segments / 2
    times = np.linspace(0.0, horizon, n_times) if moving else [0.0]
    draw_scene(ax, scene, times)
    ax.set_title(f"{scene.name}: {scene.description}" + (f"\n(moving items at t = 0 ... {horizon:.0f} s)" if moving else ""),
                 fontsize=9)
    ax.legend(loc="best", fontsize=7)
    return fig


def fig_ax(ax, size):
    """``(ax.figure, ax)``, or a new Figure of ``size`` inches with one Axes when ``ax`` is None."""
    if ax is None:
        fig, ax = plt.subplots(figsize=size)
        return fig, ax
    return ax.figure, ax
