"""Obstacle meshes through trimesh (the only trimesh import).

Obstacles are planar footprints extruded along z: a prism of height ``PRISM_HEIGHT`` centred on
z = 0, so the 3-D distance from a sphere at z = 0 equals the planar distance from a disc.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np
import trimesh
from shapely.geometry import Polygon

PRISM_HEIGHT = 10.0  # m; much larger than any robot radius, so the z-caps never are the closest feature


def prism(vertices: np.ndarray, height: float = PRISM_HEIGHT) -> tuple[np.ndarray, np.ndarray]:
    """Triangle mesh of a convex polygon extruded to a prism centred on z = 0.

    Parameters
    ----------
    vertices : ndarray, shape (n, 2)
        Counter-clockwise polygon in m.

    Returns
    -------
    verts : ndarray, shape (2n, 3)
    faces : ndarray of int, shape (n_faces, 3)
    """
    mesh = trimesh.creation.extrude_polygon(Polygon(vertices), height)
    mesh.apply_translation([0.0, 0.0, -height / 2.0])
    return np.asarray(mesh.vertices, dtype=float), np.asarray(mesh.faces, dtype=np.int64)


def mesh_footprint(path: Path) -> np.ndarray:
    """Convex hull of a mesh's projection on the xy-plane, counter-clockwise, in the mesh's units.

    Raises
    ------
    ValueError
        If the file cannot be read as a mesh or its footprint has no area.
    """
    path = Path(path)
    if not path.exists():
        raise ValueError(f"mesh file {path} does not exist")
    try:
        mesh = trimesh.load(path, force="mesh")
    except ImportError:  # trimesh guesses a text encoding with an optional module: not a mesh it reads
        raise ValueError(f"cannot read mesh {path}: not a mesh file trimesh can read (STL, OBJ, PLY, OFF, GLB, ...)") from None
    except Exception as exc:  # trimesh raises many types for unreadable files
        raise ValueError(f"cannot read mesh {path}: {' '.join(str(exc).split())[:200]}") from None
    pts = np.asarray(mesh.vertices, dtype=float)[:, :2]
    if len(pts) < 3:
        raise ValueError(f"mesh {path} has fewer than 3 vertices")
    xy = _hull_2d(pts)
    if xy is None:
        raise ValueError(f"mesh {path} has a footprint of zero area")
    return xy


def _hull_2d(points: np.ndarray):
    from scipy.spatial import ConvexHull, QhullError
    try:
        hull = ConvexHull(points)
    except (QhullError, ValueError):
        return None
    return points[hull.vertices]  # scipy gives counter-clockwise order in 2-D
