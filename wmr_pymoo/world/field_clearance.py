"""Clearance against a scene whose occupancy grids enter as distance fields (``fields.py``).

``FieldClearanceModel`` has ``ClearanceModel``'s interface (``critical_clearance``, ``min_clearance``,
``clearance``, ``obstacles``, ``n_obstacles``, ``obstacle_speeds``): the scene's obstacles that did not
come from a map are ``ClearanceModel``'s as before (fcl, the broadphase), and each map is ONE obstacle
(one clearance column, named by the map) whose distance is

* the field's lower bound field(x) - margin (``DistanceField``: a cubic B-spline of the exact signed
  distances at the cell centres; O(1) per point whatever the map's detail) in the search, or
* the exact distance to the occupied cells (``CellDistance``) with ``exact=True``: the dense check of
  every trajectory written and every refined front member.

A point clear of the field by R clears the cells by R (sd >= field - margin), so a trajectory feasible
for the search's model is feasible for the exact check, up to the between-samples treatment both share.
"""
from __future__ import annotations

from dataclasses import dataclass, field as dc_field

import numpy as np

from wmr_pymoo.validation import plain
from wmr_pymoo.world.clearance import ClearanceModel
from wmr_pymoo.world.fields import map_cells, map_field, split_obstacles

@dataclass(frozen=True, eq=False)
class MapObstacle:
    """A map as one obstacle of the clearance columns (its name, fixed)."""

    name: str
    velocity: np.ndarray = dc_field(default_factory=lambda: np.zeros(2))
    kind = "map"
    moving = False
    turning = False
    track = None
    max_speed = 0.0


class FieldClearanceModel:
    """``ClearanceModel`` for the obstacles not from a map, a field (or the exact cells) for each map.

    Parameters
    ----------
    obstacles : sequence
        The obstacles that did not come from a map (``split_obstacles``).
    maps : sequence of maps.OccupancyGrid
    robot_radius : float
        m.
    exact : bool
        The exact distance to the cells (the dense check) instead of the field's lower bound.
    """

    def __init__(self, obstacles, maps, robot_radius: float, exact: bool = False):
        self.inner = ClearanceModel(obstacles, robot_radius)
        self.maps = tuple(maps)
        self.robot_radius = float(robot_radius)
        self.exact = bool(exact)
        self.obstacles = self.inner.obstacles + tuple(MapObstacle(g.name) for g in self.maps)

    @property
    def fields(self) -> tuple:
        return tuple(map_field(g, self.robot_radius) for g in self.maps)

    @property
    def n_obstacles(self) -> int:
        return len(self.obstacles)

    @property
    def n_pieces(self) -> int:
        return self.inner.n_pieces + len(self.maps)

    @property
    def obstacle_speeds(self) -> np.ndarray:
        return np.concatenate([self.inner.obstacle_speeds, np.zeros(len(self.maps))])

    def _map_distance(self, j: int, points: np.ndarray, limit=None) -> np.ndarray:
        """Signed distance (m) of points (N, 2) to map j: exact (``exact``; exact below ``limit``), or
        the field's lower bound."""
        grid = self.maps[j]
        if self.exact:
            return map_cells(grid).signed_distance(points, limit)
        return map_field(grid, self.robot_radius).lower_bound(points)

    def critical_clearance(self, points, times, base, rate, floor=None, worst: bool = False,
                           planar: bool = False, headings=None) -> np.ndarray:
        """As ``ClearanceModel.critical_clearance`` (shapes, floor, ``worst``), the maps' columns last."""
        n_pop, n = points.shape[:2]
        if floor is not None and not (floor >= 0.0 and np.isfinite(floor)):
            raise ValueError(f"floor must be a finite number >= 0 or None, got {plain(floor)}")
        cols = []
        if self.inner.n_obstacles:
            cols.append(self.inner.critical_clearance(points, times, base, rate, floor, worst, planar, headings))
        P = points.reshape(-1, 2)
        B = base.reshape(-1)
        for j in range(len(self.maps)):
            limit = None if floor is None else float(B.max(initial=0.0)) + self.robot_radius + floor
            d = self._map_distance(j, P, limit) - self.robot_radius
            short = (B - d).reshape(n_pop, n).max(axis=1)
            if floor is not None:
                short = np.maximum(short, -floor)
            cols.append(short[:, None])
        if not cols:
            return np.empty((n_pop, 0))
        out = np.concatenate(cols, axis=1)
        return out.max(axis=1, keepdims=True) if worst else out

    def min_clearance(self, points: np.ndarray, times: np.ndarray, reach: float = 1.0, headings=None) -> np.ndarray:
        """Signed clearance from every point to its nearest obstacle or map, shape (n,): a map's EXACT
        (its cells, whatever ``exact``: what a trajectory's samples report, ``Trajectory.sample``)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        out = self.inner.min_clearance(points, times, reach, headings) if self.inner.n_obstacles else np.full(len(points),
                                                                                                     np.inf)
        for grid in self.maps:
            out = np.minimum(out, map_cells(grid).signed_distance(points) - self.robot_radius)
        return out

    def clearance(self, points: np.ndarray, times: np.ndarray, headings=None) -> np.ndarray:
        """Signed clearance from every point to every obstacle, the maps last (exact), shape (n, n_obs)."""
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        cols = [self.inner.clearance(points, times, headings)] if self.inner.n_obstacles else []
        cols += [(map_cells(g).signed_distance(points) - self.robot_radius)[:, None] for g in self.maps]
        return np.concatenate(cols, axis=1) if cols else np.empty((len(points), 0))


def clearance_model(scene, robot_radius: float, exact: bool = False, use_fields: bool | None = None,
                    footprint=None):
    """The clearance model of a scene: ``FieldClearanceModel`` when it has maps and fields are used
    (``fields.FIELD_DEFAULT``) and the robot is a disc, else ``ClearanceModel`` of all its obstacles
    (unchanged; with the oriented ``footprint``)."""
    others, maps = split_obstacles(scene, False if footprint is not None else use_fields)
    if not maps:
        return ClearanceModel(scene.obstacles, robot_radius, footprint=footprint)
    return FieldClearanceModel(others, maps, robot_radius, exact=exact)
