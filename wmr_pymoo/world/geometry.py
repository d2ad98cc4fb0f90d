"""Planar geometry in plain NumPy: obstacle shapes and their exact signed distances.

These closed forms serve three purposes: validating scenario files, the broadphase that picks
which samples python-fcl must query (``clearance.py``), and the analytic oracle in the tests.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class PolygonObstacle:
    """A convex polygon translating at constant velocity.

    Parameters
    ----------
    name : str
    vertices : ndarray, shape (n, 2)
        Vertices at t = 0 in m, counter-clockwise.
    velocity : ndarray, shape (2,)
        m/s.
    """

    name: str
    vertices: np.ndarray
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    kind = "polygon"

    @property
    def bounding_radius(self) -> float:
        return float(np.max(np.linalg.norm(self.vertices - self.centroid, axis=1)))

    @property
    def centroid(self) -> np.ndarray:
        return self.vertices.mean(axis=0)

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        return polygon_signed_distance(self.vertices, points)

    def at(self, t: float) -> np.ndarray:
        """Vertices at time t, shape (n, 2)."""
        return self.vertices + t * self.velocity


@dataclass(frozen=True, eq=False)
class CircleObstacle:
    """A disc translating at constant velocity (centre at t = 0 in m, radius in m, velocity m/s)."""

    name: str
    center: np.ndarray
    radius: float
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    kind = "circle"

    @property
    def bounding_radius(self) -> float:
        return float(self.radius)

    @property
    def centroid(self) -> np.ndarray:
        return self.center

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        return np.linalg.norm(points - self.center, axis=-1) - self.radius

    def at(self, t: float) -> np.ndarray:
        """Centre at time t, shape (2,)."""
        return self.center + t * self.velocity


def polygon_area(vertices: np.ndarray) -> float:
    """Signed area (positive for counter-clockwise vertices), m^2."""
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def is_convex_ccw(vertices: np.ndarray) -> bool:
    """True for a strictly convex counter-clockwise polygon (no collinear triples)."""
    e = np.roll(vertices, -1, axis=0) - vertices
    cross = e[:, 0] * np.roll(e, -1, axis=0)[:, 1] - e[:, 1] * np.roll(e, -1, axis=0)[:, 0]
    return bool(np.all(cross > 0))


def polygon_signed_distance(vertices: np.ndarray, points: np.ndarray) -> np.ndarray:
    """Exact signed distance from points to a convex counter-clockwise polygon.

    Negative inside (minus the depth to the nearest edge), positive outside (distance to the
    nearest edge segment).

    Parameters
    ----------
    vertices : ndarray, shape (n, 2)
    points : ndarray, shape (..., 2)

    Returns
    -------
    ndarray, shape (...)
    """
    rect = rectangle_frame(vertices)
    if rect is not None:
        return _rectangle_signed_distance(*rect, points)
    px, py = points[..., 0, None], points[..., 1, None]
    ax, ay = vertices[:, 0], vertices[:, 1]
    ex, ey = np.roll(ax, -1) - ax, np.roll(ay, -1) - ay
    length2 = ex * ex + ey * ey
    inv = 1.0 / np.sqrt(length2)
    rx, ry = px - ax, py - ay  # (..., n)
    side = (rx * ey - ry * ex) * inv  # signed distance to each edge line, outward normal (ey, -ex)
    inside_depth = np.max(side, axis=-1)
    s = np.clip((rx * ex + ry * ey) / length2, 0.0, 1.0)
    cx, cy = rx - s * ex, ry - s * ey
    outside = np.sqrt(np.min(cx * cx + cy * cy, axis=-1))
    return np.where(inside_depth <= 0.0, inside_depth, outside)


def rectangle_frame(vertices: np.ndarray):
    """(width, height, centre, angle) if the counter-clockwise polygon is a rectangle, else None."""
    if len(vertices) != 4:
        return None
    e = np.roll(vertices, -1, axis=0) - vertices
    lengths = np.linalg.norm(e, axis=1)
    dots = np.abs(np.sum(e * np.roll(e, -1, axis=0), axis=1))
    if np.any(dots > 1e-9 * lengths * np.roll(lengths, -1)):
        return None
    return float(lengths[0]), float(lengths[1]), vertices.mean(axis=0), float(np.arctan2(e[0, 1], e[0, 0]))


def box_signed_distance(dx, dy, cos_a, sin_a, half_w, half_h):
    """Exact signed distance from points to rectangles, in the rectangles' frames.

    Parameters
    ----------
    dx, dy : ndarray
        Offsets of the points from the rectangle centres, m.
    cos_a, sin_a : ndarray or float
        Cosine and sine of each rectangle's angle (its first edge against the x axis).
    half_w, half_h : ndarray or float
        Half width and half height, m.  All inputs broadcast together.

    Returns
    -------
    ndarray
        Negative inside (minus the depth to the nearest face), positive outside, m.
    """
    qx = np.abs(cos_a * dx + sin_a * dy) - half_w  # distances beyond the faces in the box frame
    qy = np.abs(-sin_a * dx + cos_a * dy) - half_h
    outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
    return np.where((qx <= 0) & (qy <= 0), np.maximum(qx, qy), outside)


def _rectangle_signed_distance(width, height, center, angle, points):
    return box_signed_distance(points[..., 0] - center[0], points[..., 1] - center[1], np.cos(angle),
                               np.sin(angle), 0.5 * width, 0.5 * height)


def rectangle_vertices(center, size, angle_deg: float = 0.0) -> np.ndarray:
    """Counter-clockwise corners of a w x h rectangle rotated by angle_deg about its centre."""
    w, h = size
    corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]], dtype=float) / 2.0
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    return corners @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=float)
