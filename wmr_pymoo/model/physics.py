"""The physics of a trajectory written once, for NumPy arrays and for CasADi expressions alike.

Every function here is plain arithmetic on its arguments plus the few operations of an array
namespace ``xp`` (``ops.py``: ``ops.NUMPY``, or the refinement NLP's CasADi namespace), so the
search's model (``TrajectoryModel``, whole populations in NumPy) and the refinement NLP (symbolic
rows that IPOPT differentiates) evaluate the same expressions:

* ``cubic`` and ``rational`` -- a cubic in power form and its derivatives by Horner's scheme, and
  the derivatives of a rational curve C = N / W by Leibniz' rule on N = W C (the NURBS of
  ``nurbs.py`` on one span);
* ``power_law`` -- a time law that is a polynomial of the local time on each span
  (``timelaw.PiecewiseLaw``; the NLP's Bernstein coefficients mapped to power form by
  ``timelaw.bernstein_to_power``): the local parameter and u', u'', u''';
* ``acceleration``, ``jerk``, ``speed`` and ``kinematics`` -- the time derivatives of
  p(t) = P(u(t)), and the speed, heading, angular velocity and accelerations along the path
  (``robot.path_kinematics``, eq. 7-11);
* ``wheel_speeds`` and ``motor_lines`` -- the wheels' angular speeds (v +- b omega) / r and the two
  lines |tau| / tau_stall +- omega_w / omega_no_load of a DC motor's torque-speed limit;
* ``disc_distance``, ``box_distance``, ``polygon_distance`` -- the planar signed distances to a disc,
  a rectangle in its frame and a convex polygon (``world/geometry.py``);
* ``wall_distances`` and ``workspace_distance`` -- the distances from a point to the four walls of
  the workspace box, and to the nearest of them (the workspace edge as a wall).

The order of the operations is part of the result (floating point, and IPOPT's path through a solve
is chaotic): it is the one the NumPy model used before the physics was shared, so the search's
evaluation is unchanged to the bit (``WMRProblem.evaluate`` on app1-app5, checked); the NLP's
expressions took that order, which moved them by about 1e-14 relative.  Two NumPy callers moved by
rounding: ``CircleObstacle.signed_distance`` (``hypot``, as the clearance's discs, not
``linalg.norm``) and ``PiecewiseLaw.local``/``at`` (``power_law``, the NLP's sum, not a
Vandermonde product).
"""
from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np


# ------------------------------------------------------------------ NURBS (rational cubic) derivatives
def cubic(c0, c1, c2, c3, x, order: int = 3) -> list:
    """The cubic c0 + c1 x + c2 x^2 + c3 x^3 and its x-derivatives up to ``order`` (0-3), by Horner's
    scheme: [c, c', c'', c'''][:order + 1] (c''' = 6 c3 has the shape of c3)."""
    out = [c0 + x * (c1 + x * (c2 + x * c3))]
    if order >= 1:
        out.append(c1 + x * (2.0 * c2 + x * (3.0 * c3)))
    if order >= 2:
        out.append(2.0 * c2 + x * (6.0 * c3))
    if order >= 3:
        out.append(6.0 * c3)
    return out


def rational(N: list, W: list, order: int = 3) -> list:
    """Derivatives [C, C', C'', C'''][:order + 1] of C = N / W from those of N and W (lists of at
    least ``order + 1``), by Leibniz' rule on N = W C."""
    C = [N[0] / W[0]]
    if order >= 1:
        C.append((N[1] - W[1] * C[0]) / W[0])
    if order >= 2:
        C.append((N[2] - 2 * W[1] * C[1] - W[2] * C[0]) / W[0])
    if order >= 3:
        C.append((N[3] - 3 * W[1] * C[2] - 3 * W[2] * C[1] - W[3] * C[0]) / W[0])
    return C


# ------------------------------------------------------------------ time law
def power_law(coef, x, h, orders: int = 4) -> list:
    """A span's local parameter xi(x) = sum_k coef[k] x^k at the local times x and its time
    derivatives: [xi, u', u'', u'''][:orders], u^(j) = xi^(j)(x) / h^j.

    Parameters
    ----------
    coef : sequence of d + 1 arrays or expressions
        The power coefficients of xi in the local time (each broadcast against x).
    x : array or expression
        Local times in [0, 1].
    h : array or expression
        The span's duration, s.
    """
    zero = 0 * x  # the sums' start: the shape of x where a derivative vanishes (a law of low degree)
    return [sum((math.perm(k, order) * coef[k] * x ** (k - order) for k in range(order, len(coef))), zero)
            / h ** order for order in range(orders)]


# ------------------------------------------------------------------ kinematics along the path
def acceleration(d1, d2, s1, s2):
    """p'' = P'' u'^2 + P' u'' of p(t) = P(u(t)), from the path's u-derivatives d1, d2 and the time
    law's u', u'' (s1, s2; broadcast against the d's)."""
    return d2 * (s1 * s1) + d1 * s2


def jerk(d1, d2, d3, s1, s2, s3):
    """p''' = P''' u'^3 + 3 P'' u' u'' + P' u''' of p(t) = P(u(t)) (see ``acceleration``)."""
    return d3 * (s1 ** 3) + 3.0 * d2 * (s1 * s2) + d1 * s3


class Kinematics(NamedTuple):
    """``kinematics``' quantities (arrays or expressions of the inputs' shape)."""

    q: object  # |P'|^2 (floored), m^2
    theta: object  # heading, rad
    v: object  # speed, m/s
    omega: object  # angular velocity, rad/s
    vdot: object  # linear acceleration, m/s^2
    omegadot: object  # angular acceleration, rad/s^2


def speed(xp, x1, y1, s1):
    """Speed |P'| u' of the robot from the path's first u-derivative (x1, y1) and u' (s1)."""
    return xp.sqrt(x1 * x1 + y1 * y1) * s1


def kinematics(xp, x1, y1, x2, y2, x3, y3, s1, s2, q_floor=None) -> Kinematics:
    """``Kinematics`` of a robot following a path P(u) under a time law u(t), from the path's
    u-derivatives (x1, y1), (x2, y2), (x3, y3) and the law's u', u'' (s1, s2).

    Instead of eq. (8)-(11), which divide by the speed and are singular at rest, the heading and its
    derivatives are taken from the path tangent P'(u), which is non-zero at rest:
    theta = atan2(P'_y, P'_x), dtheta/du = kappa_u = (P' x P'') / |P'|^2, so omega = kappa_u u' and
    omegadot = kappa_u' u'^2 + kappa_u u''.  Likewise with s' = |P'|, v = s' u' and
    vdot = s'' u'^2 + s' u'' where s'' = P'.P'' / |P'|.  ``q_floor``: a floor on |P'|^2 (m^2), so
    that a degenerate path (a cusp) gives large finite values; None: no floor (the NLP's rows).
    """
    q = x1 * x1 + y1 * y1
    if q_floor is not None:
        q = xp.fmax(q, q_floor)
    sp = xp.sqrt(q)
    dot12 = x1 * x2 + y1 * y2
    cross12 = x1 * y2 - y1 * x2
    cross13 = x1 * y3 - y1 * x3
    kappa = cross12 / q
    dkappa = cross13 / q - 2.0 * cross12 * dot12 / (q * q)
    sdd = dot12 / sp
    return Kinematics(q=q, theta=xp.atan2(y1, x1), v=sp * s1, omega=kappa * s1, vdot=sdd * s1 * s1 + sp * s2,
                      omegadot=dkappa * s1 * s1 + kappa * s2)


# ------------------------------------------------------------------ wheels and motors
def wheel_speeds(v, omega, half_track: float, wheel_radius: float) -> tuple:
    """Angular speeds (rad/s) of the right and left wheels, (v + b omega) / r and (v - b omega) / r,
    from the speed v (m/s) and the angular velocity omega (rad/s); b the half track, r the wheel
    radius (m).  Plain arithmetic: arrays or expressions alike."""
    turn = half_track * omega
    return (v + turn) / wheel_radius, (v - turn) / wheel_radius


def motor_lines(tau, omega_w, tau_stall: float, no_load_speed: float) -> tuple:
    """The two lines of a DC motor's torque-speed limit tau <= tau_stall (1 - |omega_w| / omega_nl):
    (tau / tau_stall + omega_w / omega_nl, tau / tau_stall - omega_w / omega_nl).  The limit holds
    for either sign of tau and omega_w iff both lie in [-1, 1], since |a| + |b| = max(|a + b|, |a - b|):
    the NLP bounds the two smooth rows, the search takes the larger magnitude,
    |tau| / tau_stall + |omega_w| / omega_nl.  tau in N*m, omega_w in rad/s."""
    load, run = tau / tau_stall, omega_w / no_load_speed
    return load + run, load - run


# ------------------------------------------------------------------ signed distances
def disc_distance(xp, dx, dy, radius):
    """Signed distance to a disc of ``radius`` from points at offsets (dx, dy) from its centre."""
    return xp.hypot(dx, dy) - radius


def box_distance(xp, dx, dy, cos_a, sin_a, half_w, half_h):
    """Signed distance to a rectangle from points at offsets (dx, dy) from its centre; the rectangle's
    first edge at the angle whose cosine and sine are given, its half width and half height.

    In the rectangle's frame, q = |offset| - half size per axis: outside, |max(q, 0)|; inside (both
    q <= 0), max(q_x, q_y), minus the depth to the nearest face; the sum of the two terms is either."""
    qx = xp.fabs(cos_a * dx + sin_a * dy) - half_w
    qy = xp.fabs(-sin_a * dx + cos_a * dy) - half_h
    return xp.hypot(xp.fmax(qx, 0.0), xp.fmax(qy, 0.0)) + xp.fmin(xp.fmax(qx, qy), 0.0)


def polygon_edges(vertices) -> tuple:
    """The edges of a convex counter-clockwise polygon as ``polygon_distance`` takes them, NumPy
    arrays of shape (n,): the start points (ax, ay), the edge vectors (ex, ey), their squared lengths
    and the reciprocals of their lengths."""
    V = np.asarray(vertices, dtype=float)
    ax, ay = V[:, 0], V[:, 1]
    ex, ey = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
    length2 = ex * ex + ey * ey
    return ax, ay, ex, ey, length2, 1.0 / np.sqrt(length2)


def polygon_distance(xp, px, py, ax, ay, ex, ey, length2, inv):
    """Signed distance to a convex counter-clockwise polygon from points (px, py), its edges as
    ``polygon_edges`` gives them in the namespace's constants (``xp.constant``; the edges along the
    last axis, against which px and py broadcast).

    Inside, the largest signed distance to an edge's line (outward normal (ey, -ex)), minus the depth
    to the nearest edge; outside, the distance to the nearest edge segment."""
    rx, ry = px - ax, py - ay
    side = xp.max((rx * ey - ry * ex) * inv)
    f = xp.clip((rx * ex + ry * ey) / length2, 0.0, 1.0)
    cx, cy = rx - f * ex, ry - f * ey
    gap = xp.min(cx * cx + cy * cy)
    return xp.where(side <= 0.0, side, xp.sqrt0(gap))


def wall_distances(px, py, workspace) -> tuple:
    """Distances (m) from points (px, py) to the four walls of the workspace box
    ``workspace = (x_min, x_max, y_min, y_max)``, in that order: px - x_min, x_max - px, py - y_min,
    y_max - py; positive inside the box, minus the overshoot beyond a wall outside it.  A disc of
    radius R at the point lies inside the box exactly when all four are >= R (the refinement NLP's
    rows, one per wall: linear in the position, smooth)."""
    x_min, x_max, y_min, y_max = (float(w) for w in workspace)
    return px - x_min, x_max - px, py - y_min, y_max - py


def workspace_distance(xp, px, py, workspace):
    """Distance (m) from points (px, py) to the nearest wall of the workspace box: the least of
    ``wall_distances``.  Minus the footprint radius R it is the footprint's gap to the workspace
    edge, negative by the depth to which the footprint crosses it (the search's constraint and
    ``verify``)."""
    dx0, dx1, dy0, dy1 = wall_distances(px, py, workspace)
    return xp.fmin(xp.fmin(dx0, dx1), xp.fmin(dy0, dy1))


def travel_excess(xp, dt, v_near, a_max: float, v_max: float, ramp: tuple, smin=None):
    """How much (m) the bound b_a = (dt/2) v_near + a_max dt^2 / 8 of the robot centre's travel within
    dt/2 of a sample (of an interval dt long whose larger end speed is v_near) exceeds the bound the
    clearance margins keep: b_a less this.

    Two bounds hold: b_a (|p''| <= a_max) and b_v = (dt/2) v_max (|p'| <= v_max), both between
    samples by the same argument (the limits' margin at the samples; ``verify`` re-checks them
    densely).  b_a alone grows without bound on long intervals (a 100 m route at 0.22 m/s: dt = 8 s,
    b_a = 20 m against b_v = 0.9 m).  With r = a_max dt / (4 v_max) (the speed gain b_a allows for,
    over the top speed) and ``ramp`` = (r0, r1), the margins keep b_a while r <= r0, min(b_a, b_v)
    from r >= r1, and the blend b_a - w (b_a - min(b_a, b_v)) in between, w = 3 s^2 - 2 s^3,
    s = (r - r0) / (r1 - r0): continuous with its first derivative in dt (the NLP's rows have no kink
    there), an upper bound everywhere (a convex combination of two), and exactly 0 where r <= r0, so
    that b_a less it is b_a to the bit on short intervals (every shipped application's).
    ``smin(x, y)``: the minimum to use (default ``xp.fmin``; the NLP passes a smooth upper bound of it,
    which keeps the result an upper bound)."""
    b_a = 0.5 * dt * v_near + a_max * dt * dt / 8.0
    low = (smin or xp.fmin)(b_a, 0.5 * dt * v_max)
    r0, r1 = ramp
    x = xp.fmin(xp.fmax((a_max * dt / (4.0 * v_max) - r0) / (r1 - r0), 0.0), 1.0)
    return x * x * (3.0 - 2.0 * x) * (b_a - low)


def travel(xp, dt, v_near, a_max: float, v_max: float, ramp: tuple, smin=None, v_other=None):
    """The bound (m) the clearance margins keep on the robot centre's travel within dt/2 of a sample
    of an interval dt long whose larger end speed is v_near: b_a = (dt/2) v_near + a_max dt^2 / 8 less
    ``travel_excess`` (the top-speed cap on long intervals).  ``v_other`` (m/s, e.g. an obstacle's
    speed): its dt/2 added inside, (dt/2) (v_near + v_other) + a_max dt^2 / 8 less the same excess.
    The search's margins (``trajectory.model``) and the NLP's rows (``refine.nlp``) both take it."""
    v = v_near if v_other is None else v_near + v_other
    return 0.5 * dt * v + a_max * dt * dt / 8.0 - travel_excess(xp, dt, v_near, a_max, v_max, ramp, smin)
