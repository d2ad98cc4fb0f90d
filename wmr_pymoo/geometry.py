"""Planar geometry in plain NumPy: obstacle shapes and their exact signed distances.

These closed forms serve three purposes: validating scenario files, the broadphase that picks
which samples python-fcl must query (``collision.py``), and the analytic oracle in the tests.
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
    a = vertices
    e = np.roll(vertices, -1, axis=0) - a  # (n, 2)
    length = np.linalg.norm(e, axis=1)
    normal = np.stack([e[:, 1], -e[:, 0]], axis=1) / length[:, None]  # outward for CCW
    rel = points[..., None, :] - a  # (..., n, 2)
    side = np.einsum("...nd,nd->...n", rel, normal)  # signed distance to each edge line
    inside_depth = np.max(side, axis=-1)
    s = np.clip(np.einsum("...nd,nd->...n", rel, e) / (length * length), 0.0, 1.0)
    closest = rel - s[..., None] * e
    outside = np.min(np.linalg.norm(closest, axis=-1), axis=-1)
    return np.where(inside_depth <= 0.0, inside_depth, outside)


def rectangle_vertices(center, size, angle_deg: float = 0.0) -> np.ndarray:
    """Counter-clockwise corners of a w x h rectangle rotated by angle_deg about its centre."""
    w, h = size
    corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]], dtype=float) / 2.0
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    return corners @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=float)
