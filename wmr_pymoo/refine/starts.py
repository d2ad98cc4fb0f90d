"""Starting trajectories of the refinement: front members of the evolutionary search, straight lines,
routes through the map.

Every start is put on the refinement's path structure exactly: the NURBS of the decision vector is
knot-refined to ``factor`` times as many spans (``nurbs.refine_spans``) and its time law split the
same way (``PiecewiseLaw.split``), so the start is the very trajectory the search found.
"""
from __future__ import annotations

from dataclasses import dataclass
import math

import numpy as np

from wmr_pymoo.model.nurbs import refine_spans, span_power_matrices
from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.operators.routes import route_control_points


@dataclass(frozen=True, eq=False)
class Start:
    """A starting trajectory on the refined spans: its name, control points and time law; ``route``:
    whether it was fitted to a route through the map (``from_route``)."""

    name: str
    ctrl: np.ndarray  # (factor S + 3, 2), m
    law: PiecewiseLaw
    route: bool = False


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


#: A straight-line start's straight end span is this many times a straight stretch's length.
DOCKING_START_SPARE = 1.1

#: A straight-line or route start runs this many times slower than the least rest-to-rest time of its
#: length (``rest_to_rest_time``): fast enough to pass ahead of what moves, with room for the turns.
START_SLOWDOWN = 1.1


def rest_to_rest_time(length: float, v_max: float, a_max: float, j_max: float) -> float:
    """The least time to travel ``length`` along a straight line from rest to rest under speed,
    acceleration and jerk limits (the jerk-limited "double S" profile, symmetric: accelerate, cruise,
    decelerate).  A lower bound on the travel time of any path at least that long."""
    length = float(length)
    if length <= 0.0:
        return 0.0

    def ramp(v):  # duration and distance of the ramp from rest to speed v
        Tr = 2.0 * math.sqrt(v / j_max) if v * j_max < a_max ** 2 else v / a_max + a_max / j_max
        return Tr, 0.5 * v * Tr

    Tr, dr = ramp(v_max)
    if 2.0 * dr <= length:
        return (length - 2.0 * dr) / v_max + 2.0 * Tr
    low, high = 0.0, v_max  # the peak speed: both ramps cover the length exactly
    for _ in range(80):
        mid = 0.5 * (low + high)
        low, high = (mid, high) if 2.0 * ramp(mid)[1] < length else (low, mid)
    return 2.0 * ramp(0.5 * (low + high))[0]


def start_time(scene, length: float) -> float:
    """The travel time of a straight-line or route start of that path length: ``START_SLOWDOWN`` times
    the least rest-to-rest time, with the acceleration also bounded by the wheel torques'."""
    lim, robot = scene.limits, scene.robot
    a_max = min(lim.a_max, robot.tau_max / robot.k_linear) if robot.k_linear > 0 else lim.a_max
    return START_SLOWDOWN * rest_to_rest_time(length, lim.v_max, a_max, lim.j_max)


def straight_line_time(scene) -> float:
    """``start_time`` of the straight line to the goal where it is then (a fixed point: the goal may move)."""
    T = start_time(scene, float(np.linalg.norm(scene.goal - scene.start)))
    for _ in range(20):
        T = start_time(scene, float(np.linalg.norm(scene.goal_at(T) - scene.start)))
    return T


def straight_line(scene, factor: int, T: float) -> Start:
    """The straight path from the start to the goal (where it is at T), on evenly spread control points,
    with the paper's law on equal durations: a start that turns nowhere (the least effort a path can
    have, if the obstacles allow it).  With a start or goal heading the second (second-to-last)
    control point is moved onto its heading ray, one control-point spacing from the end; with a
    straight stretch there the end span's three free control points, at 1, 2 and 3 times a distance
    that makes the span ``DOCKING_START_SPARE`` times the stretch's length (as the workspace allows)."""
    S = scene.segments
    goal = scene.goal_at(T)
    ctrl = scene.start + np.linspace(0.0, 1.0, S + 3)[:, None] * (goal - scene.start)
    step = float(np.linalg.norm(goal - scene.start)) / (S + 2)
    M = span_power_matrices(S)
    w = np.asarray(scene.weights, dtype=float)
    for which, i, end in (("start", 1, scene.start), ("goal", -2, goal)):  # headings: onto their rays
        if getattr(scene, f"{which}_heading", None) is not None:
            e, room = scene.heading_ray(which)
            length = scene.docking(which)
            if length is None:
                ctrl[i] = end + max(min(step, 0.5 * room), 1e-3 * step) * e
                continue
            basis = (M[0].sum(axis=0) if which == "start" else M[S - 1][0][::-1]) * (w if which == "start" else w[::-1])
            share = basis[1:4] @ np.arange(1.0, 4.0) / basis.sum()  # span length per unit distance
            unit = min(DOCKING_START_SPARE * length / share, 0.99 * room / 3.0)
            for k in range(1, 4):
                ctrl[k if which == "start" else -1 - k] = end + k * unit * e
    ctrl_r, _ = refine_spans(ctrl, scene.weights, factor)
    return Start("straight line", ctrl_r, PiecewiseLaw.from_durations(np.full(S, T / S)).split(factor))


def segment_lengths(curve, ctrl, segments: int) -> np.ndarray:
    """Arc lengths (m) of the ``segments`` equal parts of a refined path's parameter range (the
    segments of the paper's law, each ``curve.n_spans / segments`` spans), by 200 chords each."""
    per = curve.n_spans / segments
    out = np.empty(segments)
    for s in range(segments):
        P = curve.evaluate_at(ctrl, np.linspace(s * per, (s + 1) * per, 201), order=0)[0]
        out[s] = np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1))
    return out


def length_weights(curve, ctrl, segments: int) -> np.ndarray:
    """The segments' arc lengths (``segment_lengths``), each at least 10^-3 of their sum (all 1 on a
    path of no length): the weights of durations in proportion to arc length."""
    L = segment_lengths(curve, ctrl, segments)
    return np.maximum(L, 1e-3 * L.sum()) if L.sum() > 0.0 else np.ones_like(L)


def from_route(scene, curve, route, factor: int, T: float, even: bool = False) -> Start:
    """A start along a route of ``world.routes.find_routes``: the refined path's free control points
    fitted to the route's polyline (``operators.routes.route_control_points``), the last one at the
    goal where it is at T, under the paper's law with durations in proportion to the segments' arc
    lengths (total T): the fitted control points are unevenly spread along the route, and equal
    durations would drive its long segments several times faster than its short ones.  ``even``: the
    control points spread along the route by arc length and onto its bends (``route_control_points``;
    on long paths, whose routes' corners are mostly a map's small jogs)."""
    free = route_control_points(route.points, curve, placement="even" if even else "corners")
    ctrl = np.vstack([scene.start, free, scene.goal_at(T)])
    L = length_weights(curve, ctrl, scene.segments)
    return Start(f"route {route.length:.3g} m", ctrl, PiecewiseLaw.from_durations(T * L / L.sum()).split(factor),
                 route=True)


def retimed(scene, curve, start: Start, factor: int) -> Start:
    """A start's path at the pace of its length: the same control points, the paper's law with
    durations in proportion to the segments' arc lengths (as ``from_route``'s), in total
    ``start_time`` of the path's length (``START_SLOWDOWN`` times its least rest-to-rest time).

    The search's members run their segments in about equal durations whatever their lengths, and
    slowly: on arena_2 (issue 32 item 6) its fastest member took 254.9 s over 21.9 m (peak speed
    0.21 m/s, mean 0.086 against v_max 0.22), and every minimum-time solve from the starts (255-272 s)
    failed, where from this start (109.6 s) the least effort at its own time converged and the sweep
    began there (109.6 s against 160.3 s: the route's bound is 97.7 s)."""
    L = length_weights(curve, start.ctrl, scene.segments)
    T = start_time(scene, float(L.sum()))
    return Start(f"{start.name}, re-timed", start.ctrl, PiecewiseLaw.from_durations(T * L / L.sum()).split(factor))


def spread_members(F: np.ndarray, k: int) -> list[int]:
    """Indices of up to k members of a front, spread evenly along it in order of T (both ends included)."""
    n = len(F)
    if n == 0 or k < 1:
        return []
    order = np.argsort(F[:, 0], kind="stable")
    picks = np.unique(np.round(np.linspace(0, n - 1, min(k, n))).astype(int))
    return [int(order[i]) for i in picks]
