"""Starting trajectories of the refinement: front members of the evolutionary search, straight lines,
routes through the map.

Every start is put on the refinement's path structure exactly: the NURBS of the decision vector is
knot-refined to ``factor`` times as many spans (``nurbs.refine_spans``) and its time law split the
same way (``PiecewiseLaw.split``), so the start is the very trajectory the search found.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wmr_pymoo.model.nurbs import refine_spans
from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.operators.routes import route_control_points


@dataclass(frozen=True, eq=False)
class Start:
    """A starting trajectory on the refined spans: its name, control points and time law."""

    name: str
    ctrl: np.ndarray  # (factor S + 3, 2), m
    law: PiecewiseLaw


def refined_weights(scene, factor: int) -> np.ndarray:
    """Weights of the scene's NURBS knot-refined to ``factor`` times its spans (shape (factor S + 3,))."""
    S = scene.segments
    dummy = np.zeros((S + 3, 2))
    return refine_spans(dummy, scene.weights, factor)[1]


def from_decision_vector(model, x, factor: int, name: str) -> Start:
    """The trajectory of a decision vector of ``model`` (a ``TrajectoryModel``) on refined spans."""
    ctrl, h = model.decode(np.asarray(x, dtype=float)[None])
    ctrl_r, _ = refine_spans(ctrl[0], model.scene.weights, factor)
    return Start(name, ctrl_r, PiecewiseLaw.from_durations(h[0]).split(factor))


def straight_line(scene, factor: int, T: float) -> Start:
    """The straight path from the start to the goal (where it is at T), on evenly spread control points,
    with the paper's law on equal durations: a start that turns nowhere (the least effort a path can
    have, if the obstacles allow it).  With a start or goal heading the second (second-to-last)
    control point is moved onto its heading ray, one control-point spacing from the end."""
    S = scene.segments
    goal = scene.goal_at(T)
    ctrl = scene.start + np.linspace(0.0, 1.0, S + 3)[:, None] * (goal - scene.start)
    step = float(np.linalg.norm(goal - scene.start)) / (S + 2)
    for which, i, end in (("start", 1, scene.start), ("goal", -2, goal)):  # headings: onto their rays
        if getattr(scene, f"{which}_heading", None) is not None:
            e, room = scene.heading_ray(which)
            ctrl[i] = end + max(min(step, 0.5 * room), 1e-3 * step) * e
    ctrl_r, _ = refine_spans(ctrl, scene.weights, factor)
    return Start("straight line", ctrl_r, PiecewiseLaw.from_durations(np.full(S, T / S)).split(factor))


def from_route(scene, curve, route, factor: int, T: float) -> Start:
    """A start along a route of ``world.routes.find_routes``: the refined path's free control points
    fitted to the route's polyline (``operators.routes.route_control_points``), the last one at the
    goal where it is at T, under the paper's law on equal durations of total T."""
    free = route_control_points(route.points, curve)
    ctrl = np.vstack([scene.start, free, scene.goal_at(T)])
    S = scene.segments
    return Start(f"route {route.length:.3g} m", ctrl, PiecewiseLaw.from_durations(np.full(S, T / S)).split(factor))


def spread_members(F: np.ndarray, k: int) -> list[int]:
    """Indices of up to k members of a front, spread evenly along it in order of T (both ends included)."""
    n = len(F)
    if n == 0 or k < 1:
        return []
    order = np.argsort(F[:, 0], kind="stable")
    picks = np.unique(np.round(np.linspace(0, n - 1, min(k, n))).astype(int))
    return [int(order[i]) for i in picks]
