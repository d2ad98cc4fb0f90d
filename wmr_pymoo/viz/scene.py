"""The scene in a matplotlib Axes: workspace, obstacles (moving ones at several times), start and goal."""
from __future__ import annotations

import re

from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
import matplotlib.pyplot as plt
from matplotlib.collections import PatchCollection
from matplotlib.patches import Circle, PathPatch, Polygon, Rectangle
from matplotlib.path import Path
import numpy as np

from wmr_pymoo.world.polygons import label_point

__all__ = ["MAX_DRAWN_ONE_BY_ONE", "TIME_CMAP", "draw_scene", "fig_ax", "legend_outside", "move_patch", "obstacle_patch",
           "plot_scene", "time_colorbar", "time_norm"]

#: Scenes with more obstacles draw their fixed obstacles as one collection and without name labels.
MAX_DRAWN_ONE_BY_ONE = 32


def robot_patch(robot, x: float, y: float, theta: float, **style):
    """The robot's footprint at (x, y) m with heading theta rad: its oriented polygon
    (``robot.footprint``) or the disc of ``robot.radius``."""
    if getattr(robot, "footprint", None) is None:
        return Circle((x, y), robot.radius, **style)
    return Polygon(robot_outline(robot, x, y, theta), closed=True, **style)


def robot_outline(robot, x: float, y: float, theta: float) -> np.ndarray:
    """World vertices (F, 2) of the oriented footprint at (x, y), heading theta (the footprint turned
    by theta about the robot's origin, ``model.footprint.place``)."""
    from wmr_pymoo.model.footprint import place
    return place(robot.footprint, np.array([x, y], dtype=float), np.asarray(theta, dtype=float))


def move_robot(patch, robot, x: float, y: float, theta: float) -> None:
    """Move a ``robot_patch`` to (x, y) with heading theta."""
    if isinstance(patch, Circle):
        patch.center = (x, y)
    else:
        patch.set_xy(robot_outline(robot, x, y, theta))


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
    rings = [ob.place(r, t) for r in (ob.vertices, *ob.holes)]  # displaced, and turned if it turns
    return Path.make_compound_path(*[Path(np.vstack([r, r[:1]]), closed=True) for r in rings])


#: The colour map of time: footprints, moving obstacles and the moving goal drawn at several times.
TIME_CMAP = "viridis"


def time_norm(times):
    """The ``Normalize`` of the time colours over ``times`` (s), or None for a single time."""
    times = np.asarray(list(times), dtype=float)
    if times.size < 2 or times.max() <= times.min():
        return None
    return Normalize(float(times.min()), float(times.max()))


def time_colorbar(fig, ax, times, label: str = "time t (s): footprints, moving obstacles, goal",
                  beside: bool = False):
    """A colour bar of the time colours beside ``ax`` (nothing for a single time); returns it or None.
    ``beside``: another colour bar is already there (``plot_path``'s speed): this one goes between
    them with its ticks and label on its left, clear of the other one."""
    norm = time_norm(times)
    if norm is None:
        return None
    cb = fig.colorbar(ScalarMappable(norm=norm, cmap=TIME_CMAP), ax=ax, label=label, shrink=0.8,
                      pad=0.16 if beside else 0.02)
    if beside:
        cb.ax.yaxis.set_ticks_position("left")
        cb.ax.yaxis.set_label_position("left")
    return cb


def _map_groups(obstacles) -> dict:
    """Obstacles named ``NAME[k]`` (the connected components of a map, the parts of a polygon) by NAME,
    for names with at least two of them."""
    groups = {}
    for ob in obstacles:
        m = re.fullmatch(r"(.*)\[(\d+)\]", ob.name)
        if m:
            groups.setdefault(m.group(1), []).append(ob)
    return {name: obs for name, obs in groups.items() if len(obs) > 1}


def _label(ax, ob, window) -> None:
    """The obstacle's name at a point inside it and inside the drawn window (none if it lies outside)."""
    if ob.kind == "circle":
        c = ob.at(0.0)
        x0, x1, y0, y1 = window
        point = c if (x0 <= c[0] <= x1 and y0 <= c[1] <= y1) else None
    else:
        point = label_point(ob.vertices, getattr(ob, "holes", ()), window)
    if point is not None:
        ax.annotate(ob.name, point, fontsize=7, ha="center", va="center", color="k",
                    bbox=dict(boxstyle="round,pad=0.15", fc="w", ec="none", alpha=0.7))


def draw_scene(ax, scene, times=(0.0,), trajectory=None, obstacles: bool = True):
    """Workspace, obstacles (moving ones at each of ``times``, coloured by time), start and goal(s),
    the start and goal headings the scene sets.

    Moving obstacles, a moving goal and the footprints are coloured by their time with ``TIME_CMAP``
    over ``times`` (``time_colorbar`` draws its scale).  Obstacles are named at a point inside them
    and inside the drawn window; the components of a map (``NAME[1]``, ``NAME[2]``, ...) are not
    named one by one: the legend names the map once.

    Parameters
    ----------
    ax : matplotlib Axes
    scene : Scene
    times : sequence of float
        Times (s) at which moving obstacles and a moving goal are drawn.
    trajectory : TrajectorySamples, optional
        If given, the robot footprint is drawn at the same times, with its heading and ``t =`` label.
    obstacles : bool
        Draw the obstacles (``animate`` draws its own, moved frame by frame).
    """
    x0, x1, y0, y1 = scene.workspace
    ax.add_patch(Polygon([[x0, y0], [x1, y0], [x1, y1], [x0, y1]], fill=False, ls="--", lw=0.8, ec="0.5",
                         label="workspace"))
    cmap = plt.get_cmap(TIME_CMAP)
    times = list(times)
    norm = time_norm(times)
    colour = (lambda t: cmap(norm(t))) if norm is not None else (lambda t: cmap(0.0))
    pad = scene.robot.radius
    window = (x0 - pad, x1 + pad, y0 - pad, y1 + pad)
    many = len(scene.obstacles) > MAX_DRAWN_ONE_BY_ONE
    groups = _map_groups(scene.obstacles) if obstacles else {}
    grouped = {id(o) for obs in groups.values() for o in obs}
    fixed = []
    labelled_fixed = labelled_moving = False
    for ob in scene.obstacles if obstacles else ():
        moving = ob.moving
        for i, t in enumerate(times if moving else [0.0]):
            color = colour(t) if moving else "0.35"
            alpha = 0.85 if not moving else 0.35 + 0.5 * (i + 1) / len(times)
            patch = obstacle_patch(ob, t, fc=color, ec="k", lw=0.5, alpha=alpha)
            if many and not moving:
                fixed.append(patch)
            else:
                ax.add_patch(patch)
        if ob.track is not None:  # the recorded track: where the obstacle's centre goes
            path = ob.place(ob.centroid, ob.track.t)
            ax.plot(path[:, 0], path[:, 1], ":", color="0.3", lw=0.8)
        if not many and id(ob) not in grouped:
            _label(ax, ob, window)
        labelled_fixed |= not moving
        labelled_moving |= moving
    if fixed:  # one artist for a large field of fixed obstacles, unlabelled (drawing stays fast)
        ax.add_collection(PatchCollection(fixed, match_original=True))
    for name, obs in groups.items():
        ax.add_patch(Rectangle((np.nan, np.nan), 0, 0, fc="0.35", ec="k", lw=0.5, gid="legend",
                               label=f"{name}: {len(obs)} occupied regions"))
    if labelled_fixed and not groups:
        ax.add_patch(Rectangle((np.nan, np.nan), 0, 0, fc="0.35", ec="k", lw=0.5, gid="legend", label="obstacle"))
    if labelled_moving:
        ax.add_patch(Rectangle((np.nan, np.nan), 0, 0, fc=cmap(0.6), ec="k", lw=0.5, alpha=0.7, gid="legend",
                               label="moving obstacle at the times of the colour bar"))
    ax.plot(*scene.start, "o", color="tab:green", ms=8, label="start")
    if np.any(scene.goal_velocity):
        ts = np.asarray(times if len(times) > 1 else [0.0])
        track = scene.goal_at(ts)
        ax.plot(track[:, 0], track[:, 1], ":", color="tab:red", lw=1)
        for t, g in zip(ts, track):
            ax.plot(*g, "*", color=colour(t), ms=10, mec="tab:red")
        ax.plot([], [], "*", color="tab:red", ms=10, label="goal (moving)")
    else:
        ax.plot(*scene.goal, "*", color="tab:red", ms=12, label="goal")
    L = 2.5 * scene.robot.radius
    for which, point in (("start", scene.start), ("goal", scene.goal)):
        heading = getattr(scene, f"{which}_heading")
        if heading is not None:
            ax.annotate("", xy=point + L * np.array([np.cos(heading), np.sin(heading)]), xytext=point,
                        arrowprops=dict(arrowstyle="-|>", color="tab:green" if which == "start" else "tab:red", lw=1.5))
            ax.plot([], [], color="tab:green" if which == "start" else "tab:red", lw=1.5,
                    label=f"{which} heading {np.degrees(heading):.0f}°")
    if trajectory is not None:
        r = scene.robot.radius
        for t in times:
            k = int(np.argmin(np.abs(trajectory.t - t)))
            x, y, th = trajectory.x[k], trajectory.y[k], trajectory.theta[k]
            ax.add_patch(robot_patch(scene.robot, x, y, th, fill=False, ec=colour(t), lw=1.2))
            ax.plot([x, x + r * np.cos(th)], [y, y + r * np.sin(th)], color=colour(t), lw=1.2)
            ax.annotate(f"t={t:.1f}", (x, y), xytext=(x + 1.1 * r * np.cos(th + np.pi / 2),
                                                      y + 1.1 * r * np.sin(th + np.pi / 2)),
                        fontsize=6, ha="center", va="center", color="k")
        shape = "oriented footprint" if getattr(scene.robot, "footprint", None) is not None else f"footprint (r = {r:g} m)"
        ax.plot([], [], "s" if "oriented" in shape else "o", mfc="none", mec=cmap(0.5), ms=8,
                label=f"{shape} and heading at t (s)")
    ax.set_xlim(window[0], window[1])
    ax.set_ylim(window[2], window[3])
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")


def legend_outside(ax, ncol: int = 2):
    """The Axes' legend below it, outside the map (``bbox_inches="tight"`` keeps it in the file)."""
    handles, labels = ax.get_legend_handles_labels()
    if handles:
        ax.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.12), ncol=ncol, fontsize=7,
                  frameon=False)


def plot_scene(scene, n_times: int = 5, horizon: float | None = None, ax=None):
    """A scene alone, its moving obstacles and goal at ``n_times`` times over ``horizon`` s.

    ``horizon`` defaults to half the longest travel time the duration bounds allow.  Returns the
    Figure.
    """
    fig, ax = fig_ax(ax, (6, 6))
    moving = any(o.moving for o in scene.obstacles) or np.any(scene.goal_velocity)
    horizon = horizon if horizon is not None else scene.duration_bounds[1] * scene.segments / 2
    times = np.linspace(0.0, horizon, n_times) if moving else [0.0]
    draw_scene(ax, scene, times)
    time_colorbar(fig, ax, times, label="time t (s) of the moving obstacles and goal")
    ax.set_title(f"{scene.name}: {scene.description}" + (f"\n(moving items at t = 0 ... {horizon:.0f} s)" if moving else ""),
                 fontsize=9)
    legend_outside(ax)
    return fig


def fig_ax(ax, size):
    """``(ax.figure, ax)``, or a new Figure of ``size`` inches with one Axes when ``ax`` is None."""
    if ax is None:
        fig, ax = plt.subplots(figsize=size)
        return fig, ax
    return ax.figure, ax
