"""Planar geometry in plain NumPy: obstacle shapes and their exact signed distances.

These closed forms serve three purposes: validating scenario files, the broadphase that picks
which samples python-fcl must query (``clearance.py``), and the analytic oracle in the tests.  The
disc's, the rectangle's and the convex polygon's are ``model.physics``' (``disc_distance``,
``box_distance``, ``polygon_distance``), which the refinement NLP's clearance rows use too.

Three shapes: ``CircleObstacle`` (a disc), ``PolygonObstacle`` (a convex polygon) and
``RegionObstacle`` (any simple polygon, possibly non-convex, possibly with holes, kept with its
exact convex decomposition from ``polygons.py``).  The signed distance of a region is exact: the
distance to the nearest edge of any of its rings, negative inside (even-odd rule).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wmr_pymoo.model.ops import NUMPY
from wmr_pymoo.model.physics import box_distance, disc_distance, polygon_distance, polygon_edges


class _Motion:
    """How an obstacle moves: it translates at ``velocity`` (m/s), or follows ``track``
    (``tracks.ObstacleTrack``, with ``velocity`` zero): its shape at t = 0 displaced by d(t) and, for
    a polygon whose track turns, turned by the track's rotation about the track's point at t = 0
    (the pivot): a body point u at t = 0 is at pivot + d(t) + R(rotation(t)) (u - pivot) at t."""

    @property
    def moving(self) -> bool:
        return self.track is not None or bool(np.any(self.velocity))

    @property
    def turning(self) -> bool:
        """Whether the shape turns (a polygon whose track's heading changes; a disc never does)."""
        return self.track is not None and self.kind != "circle" and self.track.turning

    @property
    def max_speed(self) -> float:
        """A bound of the speed of every point of the obstacle at all times, m/s: |velocity|, or the
        track's fastest segment V, plus, if it turns, its fastest turn rate times the farthest vertex
        from the pivot (docs/formulation.md, "Obstacle tracks")."""
        if self.track is None:
            return float(np.linalg.norm(self.velocity))
        if not self.turning:
            return self.track.max_speed
        return self.track.max_speed + self.track.max_turn_rate * self.pivot_reach

    @property
    def pivot_reach(self) -> float:
        """The farthest vertex from the pivot, m (0 without a track)."""
        if self.track is None or self.kind == "circle":
            return 0.0
        return float(np.max(np.linalg.norm(self.vertices - self.track.origin, axis=1)))

    def displacement(self, t) -> np.ndarray:
        """d(t), shape (..., 2), m: how far the obstacle has moved since t = 0 (t v, or the track's)."""
        t = np.asarray(t, dtype=float)
        if self.track is None:
            return t[..., None] * self.velocity
        return self.track.displacement(t)

    def place(self, points, t) -> np.ndarray:
        """Where the body points ``points`` (..., 2) given at t = 0 are at the times t (broadcast), m."""
        points = np.asarray(points, dtype=float)
        if not self.turning:
            return points + self.displacement(t)
        a = self.track.rotation(t)[..., None]
        c, s = np.cos(a), np.sin(a)
        u = points - self.track.origin
        return self.track.origin + self.displacement(t) + np.stack(
            [c[..., 0] * u[..., 0] - s[..., 0] * u[..., 1], s[..., 0] * u[..., 0] + c[..., 0] * u[..., 1]], axis=-1)

    def to_frame(self, points, t) -> np.ndarray:
        """The inverse of ``place``: world points (..., 2) at times t in the obstacle's frame at t = 0, m
        (where a distance to the shape at t = 0 is the distance to the obstacle at t)."""
        points = np.asarray(points, dtype=float)
        if not self.turning:
            return points - self.displacement(t)
        a = self.track.rotation(t)
        c, s = np.cos(a), np.sin(a)
        w = points - self.displacement(t) - self.track.origin
        return self.track.origin + np.stack([c * w[..., 0] + s * w[..., 1], -s * w[..., 0] + c * w[..., 1]], axis=-1)


class _MovingVertices(_Motion):
    """What a polygon and a region share: a vertex ring (the shell, for a region) at t = 0, m, that
    moves as ``_Motion`` says."""

    @property
    def bounding_radius(self) -> float:
        return float(np.max(np.linalg.norm(self.vertices - self.centroid, axis=1)))

    @property
    def centroid(self) -> np.ndarray:
        return self.vertices.mean(axis=0)

    def at(self, t: float) -> np.ndarray:
        """Vertices (a region's shell) at time t, shape (n, 2)."""
        return self.place(self.vertices, t)


@dataclass(frozen=True, eq=False)
class PolygonObstacle(_MovingVertices):
    """A convex polygon translating at constant velocity (or following a track).

    Parameters
    ----------
    name : str
    vertices : ndarray, shape (n, 2)
        Vertices at t = 0 in m, counter-clockwise.
    velocity : ndarray, shape (2,)
        m/s.
    track : tracks.ObstacleTrack or None
        Instead of a velocity (which is then zero): the vertices move by the track's displacement.
    """

    name: str
    vertices: np.ndarray
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    track: object = None
    kind = "polygon"

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        return polygon_signed_distance(self.vertices, points)


@dataclass(frozen=True, eq=False)
class CircleObstacle(_Motion):
    """A disc translating at constant velocity (centre at t = 0 in m, radius in m, velocity m/s), or
    following a track (``tracks.ObstacleTrack``; its centre at t = 0 is the track's p(0))."""

    name: str
    center: np.ndarray
    radius: float
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    track: object = None
    kind = "circle"

    @property
    def bounding_radius(self) -> float:
        return float(self.radius)

    @property
    def centroid(self) -> np.ndarray:
        return self.center

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        points = np.asarray(points, dtype=float)
        return disc_distance(NUMPY, points[..., 0] - self.center[0], points[..., 1] - self.center[1], self.radius)

    def at(self, t: float) -> np.ndarray:
        """Centre at time t, shape (2,)."""
        return self.center + self.displacement(t)


@dataclass(frozen=True, eq=False)
class RegionObstacle(_MovingVertices):
    """A simple polygon with holes, possibly non-convex, translating at constant velocity (or following a track).

    Build it with ``polygons.polygon_obstacle``, which validates the rings and computes the parts.

    Parameters
    ----------
    name : str
    vertices : ndarray, shape (n, 2)
        Outer ring (shell) at t = 0 in m, counter-clockwise, not closed.
    holes : tuple of ndarray, shape (m_k, 2)
        Inner rings, clockwise.
    parts : tuple of ndarray, shape (n_k, 2)
        Strictly convex counter-clockwise polygons with disjoint interiors whose union is exactly
        the region (the broadphase, fcl and the refinement work on these).
    velocity : ndarray, shape (2,)
        m/s.
    track : tracks.ObstacleTrack or None
        Instead of a velocity: the region (and its parts) move by the track's displacement.
    """

    name: str
    vertices: np.ndarray
    holes: tuple
    parts: tuple
    velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    track: object = None
    kind = "polygon"

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        return region_signed_distance((self.vertices, *self.holes), points)


def convex_pieces(obstacles) -> tuple:
    """The obstacles with every ``RegionObstacle`` replaced by its convex parts (``PolygonObstacle``
    named ``"<name>/<k>"``, same velocity or track): for code that handles discs and convex polygons only."""
    out = []
    for ob in obstacles:
        if isinstance(ob, RegionObstacle):
            out += [PolygonObstacle(f"{ob.name}/{k}", p, ob.velocity, ob.track) for k, p in enumerate(ob.parts)]
        else:
            out.append(ob)
    return tuple(out)


def region_signed_distance(rings, points: np.ndarray, chunk: int = 2_000_000) -> np.ndarray:
    """Exact signed distance from points to a polygon with holes (rings: shell, then holes).

    The magnitude is the distance to the nearest edge of any ring; the sign is negative inside
    (even-odd crossing rule, so the orientation of the rings does not matter).

    Parameters
    ----------
    rings : sequence of ndarray, shape (n_k, 2)
    points : ndarray, shape (..., 2)
    chunk : int
        Points are taken in groups of about ``chunk / n_edges`` (bounds the memory).

    Returns
    -------
    ndarray, shape (...)
    """
    a = np.vstack([np.asarray(r, dtype=float) for r in rings])
    b = np.vstack([np.roll(np.asarray(r, dtype=float), -1, axis=0) for r in rings])
    e = b - a
    length2 = np.maximum(np.einsum("ij,ij->i", e, e), 1e-300)
    pts = np.asarray(points, dtype=float)
    flat = pts.reshape(-1, 2)
    out = np.empty(len(flat))
    step = max(1, chunk // len(a))
    for s in range(0, len(flat), step):
        px, py = flat[s:s + step, 0, None], flat[s:s + step, 1, None]
        rx, ry = px - a[:, 0], py - a[:, 1]
        f = np.clip((rx * e[:, 0] + ry * e[:, 1]) / length2, 0.0, 1.0)
        dist = np.sqrt(np.min((rx - f * e[:, 0]) ** 2 + (ry - f * e[:, 1]) ** 2, axis=1))
        # crossings of the horizontal ray to +x: edges that straddle py, crossed right of px
        straddle = (a[:, 1] > py) != (b[:, 1] > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = a[:, 0] + (py - a[:, 1]) * e[:, 0] / e[:, 1]
        inside = np.count_nonzero(straddle & (px < x_cross), axis=1) % 2 == 1
        out[s:s + step] = np.where(inside, -dist, dist)
    return out.reshape(pts.shape[:-1])


def ring_edges(rings) -> tuple[np.ndarray, np.ndarray]:
    """Start and end points of every edge of the rings, shape (n_edges, 2) each."""
    a = np.vstack([np.asarray(r, dtype=float) for r in rings])
    b = np.vstack([np.roll(np.asarray(r, dtype=float), -1, axis=0) for r in rings])
    return a, b


def edges_signed_distance(a: np.ndarray, b: np.ndarray, indptr: np.ndarray, which: np.ndarray,
                          points: np.ndarray, max_pairs: int = 2_000_000) -> np.ndarray:
    """Exact signed distance from each point to its own polygon with holes, many polygons at once.

    The edges of polygon j are ``a[indptr[j]:indptr[j + 1]]`` -> ``b[...]`` (CSR); point i is measured
    against polygon ``which[i]``, with the formulas of ``region_signed_distance`` (nearest edge,
    even-odd sign), vectorized over all (point, edge) pairs.

    Parameters
    ----------
    a, b : ndarray, shape (n_edges, 2)
    indptr : ndarray of int, shape (n_polygons + 1,)
    which : ndarray of int, shape (K,)
    points : ndarray, shape (K, 2)
    max_pairs : int
        Points are taken in groups of at most about this many (point, edge) pairs.

    Returns
    -------
    ndarray, shape (K,)
    """
    K = len(points)
    out = np.empty(K)
    counts = indptr[which + 1] - indptr[which]
    ends = np.cumsum(counts)
    s = 0
    while s < K:
        stop = max(s + 1, int(np.searchsorted(ends, (ends[s - 1] if s else 0) + max_pairs, side="right")))
        sel = np.arange(s, min(stop, K))
        c = counts[sel]
        pt = np.repeat(np.arange(len(sel)), c)
        edge = np.repeat(indptr[which[sel]] - (np.cumsum(c) - c), c) + np.arange(int(c.sum()))
        pa, pb = a[edge], b[edge]
        ex, ey = pb[:, 0] - pa[:, 0], pb[:, 1] - pa[:, 1]
        px, py = points[sel, 0][pt], points[sel, 1][pt]
        rx, ry = px - pa[:, 0], py - pa[:, 1]
        f = np.clip((rx * ex + ry * ey) / np.maximum(ex * ex + ey * ey, 1e-300), 0.0, 1.0)
        d2 = (rx - f * ex) ** 2 + (ry - f * ey) ** 2
        straddle = (pa[:, 1] > py) != (pb[:, 1] > py)
        with np.errstate(divide="ignore", invalid="ignore"):
            x_cross = pa[:, 0] + (py - pa[:, 1]) * ex / ey
        crossing = (straddle & (px < x_cross)).astype(np.intp)
        starts = np.cumsum(c) - c
        dist = np.sqrt(np.minimum.reduceat(d2, starts))
        inside = np.add.reduceat(crossing, starts) % 2 == 1
        out[sel] = np.where(inside, -dist, dist)
        s = sel[-1] + 1
    return out


def polygon_area(vertices: np.ndarray) -> float:
    """Signed area (positive for counter-clockwise vertices), m^2."""
    x, y = vertices[:, 0], vertices[:, 1]
    return 0.5 * float(np.sum(x * np.roll(y, -1) - np.roll(x, -1) * y))


def is_convex_ccw(vertices: np.ndarray) -> bool:
    """True for a strictly convex counter-clockwise polygon (no collinear triples).

    Every turn is to the left and the turns add up to one revolution (a star such as the pentagram
    turns left at every vertex too, but twice round)."""
    e = np.roll(vertices, -1, axis=0) - vertices
    e1 = np.roll(e, -1, axis=0)
    cross = e[:, 0] * e1[:, 1] - e[:, 1] * e1[:, 0]
    if not np.all(cross > 0):
        return False
    turning = np.sum(np.arctan2(cross, np.sum(e * e1, axis=1)))
    return bool(abs(turning - 2.0 * np.pi) < 1e-6)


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
    return polygon_distance(NUMPY, points[..., 0, None], points[..., 1, None], *polygon_edges(vertices))


def rectangle_frame(vertices: np.ndarray):
    """(width, height, centre, angle) if the counter-clockwise polygon is a rectangle, else None."""
    if len(vertices) != 4:
        return None
    e = vertices[[1, 2, 3, 0]] - vertices  # np.roll, without its overhead (this runs per obstacle)
    lengths = np.sqrt(e[:, 0] * e[:, 0] + e[:, 1] * e[:, 1])
    e1 = e[[1, 2, 3, 0]]
    dots = np.abs(e[:, 0] * e1[:, 0] + e[:, 1] * e1[:, 1])
    if np.any(dots > 1e-9 * lengths * lengths[[1, 2, 3, 0]]):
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
    return box_distance(NUMPY, dx, dy, cos_a, sin_a, half_w, half_h)


def _rectangle_signed_distance(width, height, center, angle, points):
    return box_signed_distance(points[..., 0] - center[0], points[..., 1] - center[1], np.cos(angle),
                               np.sin(angle), 0.5 * width, 0.5 * height)


def rectangle_vertices(center, size, angle_deg: float = 0.0) -> np.ndarray:
    """Counter-clockwise corners of a w x h rectangle rotated by angle_deg about its centre."""
    w, h = size
    corners = np.array([[-w, -h], [w, -h], [w, h], [-w, h]], dtype=float) / 2.0
    c, s = np.cos(np.radians(angle_deg)), np.sin(np.radians(angle_deg))
    return corners @ np.array([[c, s], [-s, c]]) + np.asarray(center, dtype=float)


# ------------------------------------------------------------------ the oriented footprint
def _to_robot_frame(points, q, theta):
    """Points (..., K, V, 2) or (K, 2) in the robot's frame at positions q (K, 2), headings theta (K,)."""
    c, s = np.cos(theta), np.sin(theta)
    if points.ndim == 3:
        c, s, q = c[:, None], s[:, None], q[:, None, :]
    dx, dy = points[..., 0] - q[..., 0], points[..., 1] - q[..., 1]
    return c * dx + s * dy, -s * dx + c * dy


def footprint_disc_distance(footprint: np.ndarray, q: np.ndarray, theta: np.ndarray, centers: np.ndarray,
                            radii) -> np.ndarray:
    """Exact signed distance between the oriented footprint and discs, shape (K,), m.

    The footprint (F, 2), convex counter-clockwise in the robot's frame, placed at q (K, 2) with
    headings theta (K,); discs of centres (K, 2) and radii (K,) or a float: the footprint's signed
    distance from the disc's centre (in the robot's frame) minus the radius, exact apart and on
    overlap (the depth of a disc in a convex polygon is its centre's depth plus its radius)."""
    lx, ly = _to_robot_frame(np.asarray(centers, dtype=float), q, theta)
    return polygon_distance(NUMPY, lx[:, None], ly[:, None], *polygon_edges(footprint)) - radii


def footprint_polygon_distance(footprint: np.ndarray, q: np.ndarray, theta: np.ndarray,
                               vertices: np.ndarray) -> np.ndarray:
    """Exact signed distance between the oriented footprint and one convex polygon, shape (K,), m.

    The footprint (F, 2) in the robot's frame at q (K, 2), headings theta (K,); the polygon's vertices
    (V, 2), counter-clockwise.  Apart, the distance is the least of the vertices' distances to the
    other polygon (the nearest points of two disjoint convex polygons include a vertex of one); the
    separating-axis test over both polygons' edge normals tells apart from overlap, where the largest
    gap along those normals is minus the penetration depth (exact for two convex polygons: the
    minimum translation is along an edge normal of their Minkowski difference)."""
    from wmr_pymoo.model.footprint import place
    O = np.asarray(vertices, dtype=float)
    W = place(footprint, q, theta)  # (K, F, 2) the footprint in the world
    a = polygon_signed_distance(O, W)  # (K, F) its vertices to the polygon
    lx, ly = _to_robot_frame(np.broadcast_to(O, (len(q),) + O.shape), q, theta)  # (K, V)
    fe = polygon_edges(footprint)
    rect = rectangle_frame(footprint)
    if rect is not None:  # a rectangular footprint: the box's closed form, about 4 times cheaper
        w, h, c, ang = rect
        b = box_distance(NUMPY, lx - c[0], ly - c[1], np.cos(ang), np.sin(ang), 0.5 * w, 0.5 * h)
    else:
        b = polygon_distance(NUMPY, lx[..., None], ly[..., None], *fe)  # (K, V) the polygon's vertices to it
    # separating axes: outward unit normals of the polygon's edges (world) and of the footprint's (robot frame)
    oe = np.roll(O, -1, axis=0) - O
    n = np.column_stack([oe[:, 1], -oe[:, 0]]) / np.hypot(oe[:, 0], oe[:, 1])[:, None]
    gap_o = np.min(np.einsum("kfd,ed->kfe", W, n), axis=1) - np.sum(n * O, axis=1)  # (K, V)
    ax, ay, ex, ey, _, inv = fe
    mx, my = ey * inv, -ex * inv
    gap_f = np.min(lx[..., None] * mx + ly[..., None] * my, axis=1) - (mx * ax + my * ay)  # (K, F)
    sep = np.maximum(gap_o.max(axis=1), gap_f.max(axis=1))
    return np.where(sep > 0.0, np.minimum(a.min(axis=1), b.min(axis=1)), sep)
