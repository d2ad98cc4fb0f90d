"""The robot's oriented footprint: a convex polygon in the robot's frame (plain NumPy).

``[robot] footprint = [[x, y], ...]`` (x forward, as ROS 2 navigation's ``footprint`` parameter) is a
polygon that turns with the heading theta(t): its world vertices are p(t) + R(theta(t)) c_i.  Here:
its validation (``check_footprint``: one line per mistake), its circumscribed radius rho about the
robot's origin (the disc that bounds it in every heading: the broadphase's reach and the
between-samples margin's lever arm), and its placement in the world (``place``).

Why each requirement:

* at least 3 vertices, finite, distinct, not all on one line: a polygon with an area;
* simple and **convex**: the exact distances (``world/geometry.footprint_distance``, fcl's GJK) are
  those of two convex shapes.  A non-convex footprint is refused rather than decomposed: robots'
  footprints are nearly always convex, and its convex hull (conservative) can be given instead;
* it **contains the robot's origin** (the point the path follows, the axle's midpoint): a polygon
  that does not is almost always one given in world coordinates or in another unit, and the
  margins' lever arm rho would be large for no reason.

Vertices may be given in either orientation; they are kept counter-clockwise, collinear ones dropped.
"""
from __future__ import annotations

import numpy as np

from wmr_pymoo.validation import plain

#: Relative tolerance (to the footprint's size) of the collinearity and origin tests.
_TOL = 1e-9


def _segments_cross(a, b, c, d) -> bool:
    """Whether the closed segments ab and cd properly cross or touch (2-D)."""
    def orient(p, q, r):
        return (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    o1, o2, o3, o4 = orient(a, b, c), orient(a, b, d), orient(c, d, a), orient(c, d, b)
    return (o1 * o2 < 0) and (o3 * o4 < 0)


def check_footprint(vertices, key: str = "robot.footprint") -> np.ndarray:
    """The footprint's vertices, shape (n, 2), counter-clockwise, collinear vertices dropped, m.

    Raises ``ValueError`` with one line naming ``key`` and the value on any mistake (see the module
    docstring for why each requirement)."""
    def fail(msg):
        raise ValueError(f"{key}: {msg} (got {plain(vertices)})")

    try:
        V = np.asarray(vertices, dtype=float)
    except (TypeError, ValueError):
        fail("expected a list of [x, y] points")
    if V.ndim != 2 or V.shape[1] != 2:
        fail("expected a list of [x, y] points")
    if len(V) < 3:
        fail(f"expected at least 3 vertices, got {len(V)}")
    if not np.all(np.isfinite(V)):
        fail("every coordinate must be a finite number")
    size = float(np.max(np.abs(V)))
    if size == 0.0:
        fail("all vertices are at the origin")
    e = np.roll(V, -1, axis=0) - V
    if np.any(np.hypot(e[:, 0], e[:, 1]) <= _TOL * size):
        fail("two consecutive vertices coincide")
    n = len(V)
    for i in range(n):  # any two non-adjacent edges crossing: not simple
        for j in range(i + 2, n):
            if i == 0 and j == n - 1:
                continue
            if _segments_cross(V[i], V[(i + 1) % n], V[j], V[(j + 1) % n]):
                fail(f"edges {i + 1} and {j + 1} cross: the polygon is not simple")
    area = 0.5 * float(np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1]))
    if abs(area) <= _TOL * size * size:
        fail("the vertices lie on one line (no area)")
    if area < 0:
        V = V[::-1]
    e = np.roll(V, -1, axis=0) - V
    prev = np.roll(e, 1, axis=0)
    cross = prev[:, 0] * e[:, 1] - prev[:, 1] * e[:, 0]  # turn at each vertex
    scale = np.hypot(prev[:, 0], prev[:, 1]) * np.hypot(e[:, 0], e[:, 1])
    straight = np.abs(cross) <= _TOL * scale
    if np.any(cross[~straight] < 0):
        k = int(np.flatnonzero((cross < 0) & ~straight)[0])
        fail(f"not convex (it turns inward at vertex {k + 1}); give its convex hull, which is "
             f"conservative (non-convex footprints are not decomposed)")
    V = V[~straight]
    turning = float(np.sum(np.arctan2(cross[~straight], np.sum(prev * e, axis=1)[~straight])))
    if abs(turning - 2.0 * np.pi) > 1e-6:
        fail("not simple (it winds round more than once)")
    # the origin inside or on the boundary: every edge's line has it on its left (or on it)
    a, d = V, np.roll(V, -1, axis=0) - V
    side = (d[:, 0] * (0.0 - a[:, 1]) - d[:, 1] * (0.0 - a[:, 0])) / np.hypot(d[:, 0], d[:, 1])
    if np.any(side < -_TOL * size):
        fail("does not contain the robot's origin (the point the path follows, x forward in the robot's "
             "frame): give the polygon in the robot's frame")
    return V


def footprint_radius(vertices) -> float:
    """The circumscribed radius rho about the robot's origin, m: the farthest vertex (the farthest
    point of a polygon from any point is one of its vertices)."""
    V = np.asarray(vertices, dtype=float)
    return float(np.max(np.hypot(V[:, 0], V[:, 1])))


def half_width(vertices) -> float:
    """The largest lateral extent |y| of the footprint, m: half the width of the strip it sweeps
    driving straight ahead (the route finder's inflation)."""
    return float(np.max(np.abs(np.asarray(vertices, dtype=float)[:, 1])))


def place(vertices, points, theta) -> np.ndarray:
    """World vertices p + R(theta) c_i of the footprint at positions ``points`` (..., 2) m and headings
    ``theta`` (...) rad; shape (..., n, 2)."""
    V = np.asarray(vertices, dtype=float)
    c, s = np.cos(theta)[..., None], np.sin(theta)[..., None]
    x = points[..., 0, None] + c * V[:, 0] - s * V[:, 1]
    y = points[..., 1, None] + s * V[:, 0] + c * V[:, 1]
    return np.stack([x, y], axis=-1)
