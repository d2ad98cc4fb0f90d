"""Simple polygons with holes: validation and exact convex decomposition (the only shapely import).

A non-convex obstacle is kept twice: as its exact outline (shell and holes, for the signed distance
inside it and for ``scene.json``) and as convex parts whose union is exactly the polygon (for the
broadphase, fcl and the refinement NLP, which all work on convex pieces).  The parts come from a
constrained Delaunay triangulation of the polygon (GEOS, through shapely; no vertex is added),
whose triangles are merged across their shared diagonals while the union stays convex
(Hertel and Mehlhorn 1983: at most four times the fewest convex parts).

Self-intersecting rings, holes outside the shell and other invalid polygons are refused here with
GEOS's reason and location.
"""
from __future__ import annotations

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.ops import polylabel

from wmr_pymoo.validation import plain
from wmr_pymoo.world.geometry import PolygonObstacle, RegionObstacle, is_convex_ccw, polygon_area


class PolygonError(ValueError):
    """A polygon that is not a valid simple polygon with holes (the message says why and where)."""


def shapely_polygon(shell: np.ndarray, holes=()) -> Polygon:
    """The shapely polygon of a shell and holes (for trimesh's extrusion, which takes one)."""
    return Polygon(np.asarray(shell, dtype=float), [np.asarray(h, dtype=float) for h in holes])


def clean_polygon(shell: np.ndarray, holes=()) -> tuple[np.ndarray, tuple]:
    """Validated, oriented copy: shell counter-clockwise, holes clockwise, no repeated or collinear vertex.

    Parameters
    ----------
    shell : array_like, shape (n, 2)
        Outer ring, either orientation, not closed (the first vertex is not repeated), m.
    holes : sequence of array_like, shape (m_k, 2)

    Raises
    ------
    PolygonError
        If a ring has fewer than 3 vertices, the polygon has no area, a ring crosses itself or another
        ring, or a hole is not inside the shell.
    """
    rings = [np.asarray(shell, dtype=float)] + [np.asarray(h, dtype=float) for h in holes]
    for k, ring in enumerate(rings):
        if ring.ndim != 2 or ring.shape[1] != 2 or len(ring) < 3:
            raise PolygonError(f"{'shell' if k == 0 else f'hole {k}'} needs at least 3 [x, y] vertices")
        if not np.all(np.isfinite(ring)):
            raise PolygonError(f"{'shell' if k == 0 else f'hole {k}'} has a non-finite coordinate")
    centred = rings[0] - rings[0].mean(axis=0)
    if np.linalg.svd(centred, compute_uv=False)[-1] <= 1e-12 * max(1.0, float(np.abs(centred).max())):
        raise PolygonError("polygon has zero area (its vertices are on one line)")
    poly = Polygon(rings[0], rings[1:])
    if not poly.is_valid:
        reason = shapely.is_valid_reason(poly)
        what, _, where = reason.partition("[")
        where = where.rstrip("]").split()
        at = f" at ({float(where[0]):.6g}, {float(where[1]):.6g})" if len(where) == 2 else ""
        hint = (" (self-intersecting: the edges of a simple polygon, holes included, meet only at their"
                " shared vertices)" if what.strip().lower() in ("self-intersection", "ring self-intersection")
                else "")
        raise PolygonError(f"invalid polygon: {what.strip()}{at}{hint}")
    if poly.area <= 0.0:
        raise PolygonError("polygon has zero area")
    poly = shapely.geometry.polygon.orient(poly.simplify(0.0), 1.0)  # drops collinear vertices
    shell = np.asarray(poly.exterior.coords, dtype=float)[:-1]
    holes = tuple(np.asarray(r.coords, dtype=float)[:-1] for r in poly.interiors)
    return shell, holes


def convex_parts(shell: np.ndarray, holes=()) -> tuple:
    """Convex counter-clockwise polygons whose union is exactly the polygon, interiors disjoint.

    ``shell`` and ``holes`` as returned by ``clean_polygon``.  Every part's vertices are vertices of
    the polygon (no point is added), each part strictly convex (collinear vertices removed).

    Returns
    -------
    tuple of ndarray, shape (n_k, 2)
    """
    verts = np.vstack([shell, *holes])
    index = {tuple(p): i for i, p in enumerate(verts.tolist())}
    tris = shapely.constrained_delaunay_triangles(shapely_polygon(shell, holes))
    pieces = {}
    for g in shapely.get_parts(tris):
        ring = [index[tuple(p)] for p in np.asarray(g.exterior.coords, dtype=float)[:-1].tolist()]
        if polygon_area(verts[ring]) < 0:
            ring = ring[::-1]
        if polygon_area(verts[ring]) > 0:
            pieces[len(pieces)] = ring
    _merge_convex(verts, pieces)
    parts = tuple(_drop_collinear(verts[ring]) for ring in pieces.values())
    total, want = sum(polygon_area(p) for p in parts), polygon_area(shell) - sum(-polygon_area(h) for h in holes)
    if not np.isclose(total, want, rtol=1e-9, atol=1e-12):  # the triangulation must tile the polygon
        raise PolygonError(f"cannot decompose the polygon into convex parts (areas {plain(total)} vs {plain(want)})")
    return parts


def _merge_convex(verts: np.ndarray, pieces: dict) -> None:
    """Hertel-Mehlhorn: remove the diagonals whose two sides merge into a convex piece (in place)."""
    scale = float(np.ptp(verts, axis=0).max()) ** 2
    tol = 1e-12 * scale
    owner = {}  # directed edge (a, b) -> piece holding it
    for pid, ring in pieces.items():
        for a, b in zip(ring, ring[1:] + ring[:1]):
            owner[(a, b)] = pid
    diagonals = sorted({(min(a, b), max(a, b)) for (a, b) in owner if (b, a) in owner},
                       key=lambda e: -float(np.hypot(*(verts[e[0]] - verts[e[1]]))))  # longest first
    for a, b in diagonals:
        p, q = owner.get((a, b)), owner.get((b, a))
        if p is None or q is None or p == q:
            continue
        P, Q = pieces[p], pieces[q]
        i, j = P.index(b), Q.index(a)
        merged = P[i:] + P[:i] + (Q[j:] + Q[:j])[1:-1]  # P from b round to a, then Q from a round to b
        if not (_convex_at(verts, merged, merged.index(a), tol) and _convex_at(verts, merged, 0, tol)):
            continue
        pieces[p] = merged
        del pieces[q]
        for u, v in zip(merged, merged[1:] + merged[:1]):
            owner[(u, v)] = p
        owner.pop((a, b), None)
        owner.pop((b, a), None)


def _convex_at(verts, ring, k, tol) -> bool:
    p0, p1, p2 = verts[ring[k - 1]], verts[ring[k]], verts[ring[(k + 1) % len(ring)]]
    e0, e1 = p1 - p0, p2 - p1
    return float(e0[0] * e1[1] - e0[1] * e1[0]) >= -tol


def _drop_collinear(v: np.ndarray) -> np.ndarray:
    scale = float(np.ptp(v, axis=0).max()) ** 2
    while len(v) > 3:
        e = np.roll(v, -1, axis=0) - v
        cross = np.roll(e, 1, axis=0)[:, 0] * e[:, 1] - np.roll(e, 1, axis=0)[:, 1] * e[:, 0]  # at each vertex
        k = int(np.argmin(np.abs(cross)))
        if abs(cross[k]) > 1e-12 * scale:
            break
        v = np.delete(v, k, axis=0)
    return v


def polygon_obstacle(name: str, shell, holes=(), velocity=None, track=None):
    """The obstacle of a simple polygon with holes: a ``PolygonObstacle`` if it is convex without
    holes (the exact closed forms of before), else a ``RegionObstacle`` with its convex parts; it
    moves at ``velocity`` or along ``track`` (``tracks.ObstacleTrack``).

    Raises
    ------
    PolygonError
        As ``clean_polygon``.
    """
    velocity = np.zeros(2) if velocity is None else np.asarray(velocity, dtype=float)
    shell_in = np.asarray(shell, dtype=float)
    if not holes and len(shell_in) >= 3:  # the convex case keeps the vertices as given (bit for bit)
        area = polygon_area(shell_in)
        v = shell_in if area > 0 else shell_in[::-1].copy()
        if abs(area) > 1e-15 and is_convex_ccw(v):
            return PolygonObstacle(name, v, velocity, track)
    shell, holes = clean_polygon(shell_in, holes)
    if not holes and is_convex_ccw(shell):
        return PolygonObstacle(name, shell, velocity, track)
    return RegionObstacle(name, shell, holes, convex_parts(shell, holes), velocity, track)


def footprints_of_triangles(triangles: np.ndarray, min_area: float = 0.0) -> list:
    """Exact union of planar triangles, as (shell, holes) pairs (one per connected polygon).

    Parameters
    ----------
    triangles : ndarray, shape (n, 3, 2)
        Triangles with no area (edge-on faces of a mesh) are left out.
    min_area : float
        Polygons of the union with less area than this are dropped (slivers of round-off), m^2.
    """
    u, v = triangles[:, 1] - triangles[:, 0], triangles[:, 2] - triangles[:, 0]
    area = 0.5 * np.abs(u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0])
    tri = triangles[area > 0.0]
    if len(tri) == 0:
        return []
    union = shapely.union_all(shapely.polygons(np.concatenate([tri, tri[:, :1]], axis=1)))
    return _as_rings(union, min_area)


def union_of_boxes(lo: np.ndarray, hi: np.ndarray) -> list:
    """Exact union of axis-aligned boxes [lo_k, hi_k], as (shell, holes) pairs."""
    boxes = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    return _as_rings(shapely.union_all(boxes), 0.0)


def _as_rings(geom, min_area: float) -> list:
    polys = list(geom.geoms) if isinstance(geom, MultiPolygon) else [g for g in shapely.get_parts(geom)
                                                                     if isinstance(g, Polygon)]
    out = []
    for p in polys:
        if p.is_empty or p.area <= min_area:
            continue
        p = shapely.geometry.polygon.orient(p.simplify(0.0), 1.0)
        out.append((np.asarray(p.exterior.coords, dtype=float)[:-1],
                    tuple(np.asarray(r.coords, dtype=float)[:-1] for r in p.interiors
                          if Polygon(r).area > min_area)))
    return out


def label_point(shell: np.ndarray, holes=(), window=None):
    """Where a polygon's name label goes: its pole of inaccessibility (the interior point farthest
    from its boundary, shapely's ``polylabel``) within ``window`` (x_min, x_max, y_min, y_max) if
    given, in the largest piece the window leaves; None if nothing of it is in the window.  Unlike
    the centroid, it lies inside the polygon: a wall around a room has its centroid in the room."""
    poly = shapely_polygon(shell, holes)
    if window is not None:
        x0, x1, y0, y1 = window
        poly = poly.intersection(shapely.box(x0, y0, x1, y1))
    if poly.is_empty:
        return None
    pieces = [g for g in getattr(poly, "geoms", [poly]) if isinstance(g, Polygon) and g.area > 0]
    if not pieces:
        return None
    piece = max(pieces, key=lambda g: g.area)
    x0, y0, x1, y1 = piece.bounds
    p = polylabel(piece, tolerance=1e-3 * max(x1 - x0, y1 - y0, 1e-9))
    return np.array([p.x, p.y])
