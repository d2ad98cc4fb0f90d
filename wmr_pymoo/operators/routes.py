"""``RouteSampling``: an initial population laid along the topologically distinct routes of the map.

``world/routes.find_routes`` gives the k shortest collision-free polylines from start to goal in
distinct homotopy classes (around a block left or right, through an aisle or a door).  The
population is shared among them in proportion to (L_1 / L_i)^4 (L_1 the shortest length: a route
twice as long gets 1/16 of the shortest's share); each individual's
free control points are put on its route (``route_control_points``): the route's corners get
control points of their own, the other points are spread over its edges by arc length (where the
route has more corners than free points, as a map's route past jagged cells does, and the spread
keeps every bend, the points are spread by arc length instead and moved onto its bends:
``_even_points``, ``keeps_bends``), and the
points are then moved so that the NURBS passes through their places on the route (a few fixed-point
steps of B-spline interpolation), with a small random jitter along and across the route.  The
travel time is drawn log-uniformly between 1.2 and 3 times the route length over v_max (at most the
longest the duration bounds allow), split equally over the segments.  Where the straight segment
from start to goal is free (the shortest route has no bend), where there is no route or no obstacle,
the population is ``CorridorSampling``'s, which spreads around exactly that segment.
"""
from __future__ import annotations

import numpy as np
from pymoo.core.sampling import Sampling

from wmr_pymoo.model.nurbs import NurbsCurveFamily
from wmr_pymoo.operators.sampling import CorridorSampling, encode_paths
from wmr_pymoo.validation import plain
from wmr_pymoo.world.routes import BEND_ANGLE, find_routes, turn_angles

__all__ = ["RouteSampling", "route_control_points"]


def _corner_points(route: np.ndarray, n: int) -> np.ndarray:
    """n points on the polyline ``route`` (m, 2), its inner corners among them (as far as n allows,
    the sharpest turns first), the rest where the gaps between those are longest; both ends
    excluded.  Shape (n, 2).

    Where the route has more corners than points, the corners kept decide the points' spacing: on a
    map, whose routes' corners are mostly jogs of a few degrees past jagged cells, the points bunch
    at the sharpest jogs and the path's long stretches get none (the 100 m warehouse's pair 3: 29
    corners, 5 free points, all at 56-88 m of 93.6 m); ``RouteSampling`` then spreads them evenly
    (``_even_points``).  Where every corner gets a point, a wiggle of bends keeps a point on each
    (arena_2: -127, +90 and +87 degrees within 0.7 m round a pillar), which the even spread cuts."""
    seg = np.linalg.norm(np.diff(route, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    L = cum[-1]
    corners = cum[1:-1]
    if len(corners) > n:  # keep the n corners with the sharpest turns
        corners = np.sort(corners[np.argsort(-turn_angles(route))[:n]])
    # the remaining points on the edges, where the gaps between fixed arc lengths are longest
    fixed = list(corners)
    for _ in range(n - len(fixed)):
        marks = np.concatenate([[0.0], np.sort(fixed), [L]])
        gaps = np.diff(marks)
        g = int(np.argmax(gaps))
        fixed.append(marks[g] + 0.5 * gaps[g])
    s = np.sort(np.asarray(fixed))
    x = np.interp(s, cum, route[:, 0])
    y = np.interp(s, cum, route[:, 1])
    return np.column_stack([x, y])


def _even_points(route: np.ndarray, fractions: np.ndarray) -> np.ndarray:
    """Points on the polyline ``route`` (m, 2) at the arc-length fractions ``fractions`` (n,), increasing in
    (0, 1), each moved onto the polyline's bend nearest to it (a turn of more than ``BEND_ANGLE``) if that
    lies within half the spacing of the fractions there: the sharpest bends first, each point onto one
    bend at most.  Shape (n, 2).

    Spread by arc length, the points of a NURBS fitted through them at uniform parameters
    (``route_control_points``) advance about as far per span, so a time law of equal durations drives
    the path at an even speed; a bend needs a point of its own, or the path cuts it.  Turns of a few
    degrees (a route past a wall's jagged cells) are not bends; nor is a second bend closer than half
    the spacing to one already taken: the points cannot resolve it."""
    seg = np.linalg.norm(np.diff(route, axis=0), axis=1)
    cum = np.concatenate([[0.0], np.cumsum(seg)])
    L = cum[-1]
    s = L * np.asarray(fractions, dtype=float)
    edges = np.concatenate([[0.0], s, [L]])
    half = 0.25 * (edges[2:] - edges[:-2])  # half the spacing around each point
    turn = turn_angles(route)
    taken = np.zeros(len(s), bool)
    for b in np.argsort(-turn, kind="stable"):
        if turn[b] <= BEND_ANGLE:
            break
        j = int(np.argmin(np.abs(s - cum[b + 1])))
        if not taken[j] and abs(s[j] - cum[b + 1]) <= half[j]:
            s[j], taken[j] = cum[b + 1], True
    x = np.interp(s, cum, route[:, 0])
    y = np.interp(s, cum, route[:, 1])
    return np.column_stack([x, y])


def _free_greville(curve: NurbsCurveFamily) -> np.ndarray:
    """The Greville abscissae of the free control points (all but the first and last) of the cubic
    family's clamped uniform knots: where each has the most influence, in [0, n_spans]."""
    knots = np.concatenate([np.zeros(4), np.arange(1, curve.n_spans), np.full(4, curve.n_spans)])
    return np.array([knots[i + 1:i + 4].mean() for i in range(curve.n_ctrl)])[1:-1]


def keeps_bends(route: np.ndarray, curve: NurbsCurveFamily) -> bool:
    """Whether the even spread (``_even_points`` at the free control points' Greville fractions)
    gives every bend of ``route`` (turns of more than ``BEND_ANGLE``) a point of its own."""
    route = np.asarray(route, dtype=float)
    bends = route[1:-1][turn_angles(route) > BEND_ANGLE]
    if len(bends) == 0:
        return True
    P = _even_points(route, _free_greville(curve) / curve.n_spans)
    return bool(all(np.min(np.linalg.norm(P - b, axis=1)) < 1e-9 for b in bends))


def route_control_points(route: np.ndarray, curve: NurbsCurveFamily, steps: int = 8,
                         placement: str = "corners") -> np.ndarray:
    """Free control points (n_ctrl - 2, 2) whose NURBS (start and goal fixed at the route's ends) passes
    near the route: targets on the route at the parameters where each control point has the most
    influence (the Greville abscissae), then ``steps`` fixed-point corrections V += target - C(u_target).
    The targets (``placement``): ``"corners"``, the route's corners and points in the longest gaps
    between them (``_corner_points``); ``"even"``, spread by arc length in proportion to the Greville
    abscissae and moved onto the route's bends (``_even_points``: the path advances about as far per
    span)."""
    greville = _free_greville(curve)
    route = np.asarray(route, dtype=float)
    if placement not in ("corners", "even"):
        raise ValueError(f"placement: expected 'corners' or 'even', got {plain(placement)}")
    if placement == "even":
        targets = _even_points(route, greville / curve.n_spans)
    else:
        targets = _corner_points(route, len(greville))
    ctrl = np.vstack([route[0], targets, route[-1]])
    for _ in range(steps):
        C = curve.evaluate_at(ctrl, greville, order=0)[0]
        ctrl[1:-1] += targets - C
    return ctrl[1:-1]


class RouteSampling(Sampling):
    """Initial population along the distinct routes of ``find_routes``, shorter routes more (see the module docstring).

    Parameters
    ----------
    k : int
        Number of routes asked for (default 4); the population is shared among those found.
    jitter : float
        Standard deviation of the control points' random offsets, in robot radii (default 0.25).
    """

    def __init__(self, k: int = 4, jitter: float = 0.25):
        super().__init__()
        if isinstance(k, bool) or not isinstance(k, int) or k < 1:
            raise ValueError(f"k must be a positive integer, got {plain(k)}")
        if not jitter >= 0:
            raise ValueError(f"jitter must be >= 0, got {plain(jitter)}")
        self.k, self.jitter = k, float(jitter)

    def _do(self, problem, n_samples, random_state=None, **kwargs):
        scene, model = getattr(problem, "scene", None), getattr(problem, "model", None)
        if scene is None or not hasattr(model, "n_free"):
            raise ValueError(f"RouteSampling samples paths of a WMRProblem (it reads problem.scene and "
                             f"problem.model); {type(problem).__name__} has none: use sampling='uniform'")
        routes = find_routes(scene, self.k) if scene.obstacles else ()
        if not routes or routes[0].corners == 0:  # the straight line is free: the corridor is the seed
            return CorridorSampling()._do(problem, n_samples, random_state=random_state)
        n_route = n_samples
        base = [route_control_points(r.points, model.curve, placement="even" if r.corners > model.n_free
                                     and keeps_bends(r.points, model.curve) else "corners") for r in routes]
        share = np.array([(routes[0].length / r.length) ** 4 for r in routes])  # shorter routes get more
        pick = np.minimum(np.searchsorted(np.cumsum(share / share.sum()), (np.arange(n_route) + 0.5) / n_route),
                          len(routes) - 1)
        R = scene.robot.radius
        pts = np.stack([base[i] for i in pick]) + random_state.normal(0.0, self.jitter * R, size=(n_route,) +
                                                                         base[0].shape)
        x0, x1, y0, y1 = scene.workspace
        pts[..., 0] = np.clip(pts[..., 0], x0, x1)
        pts[..., 1] = np.clip(pts[..., 1], y0, y1)
        S = scene.segments
        lo, hi = scene.duration_bounds
        fastest = 1.2 * np.array([routes[i].length for i in pick]) / scene.limits.v_max
        T = np.exp(random_state.uniform(np.log(fastest), np.log(np.clip(2.5 * fastest, fastest, S * hi))))
        h = np.clip(T[:, None] / S * np.ones(S), lo, hi)
        return encode_paths(model, pts, h)
