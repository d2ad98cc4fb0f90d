"""Clearance between the robot's footprint (a disc, or an oriented polygon) and the obstacles through python-fcl.

This is the only module that imports ``fcl``.  The robot is an ``fcl.Sphere`` of the footprint
radius at z = 0 (see ``_fcl_object`` for the obstacles); all shapes are centred on z = 0 and the
prisms are tall, so the 3-D signed distance equals the planar signed distance between the disc and
the footprint (negative: penetration depth).

With an oriented footprint (``robot.footprint``, a convex polygon in the robot's frame) the robot is
that polygon's prism as an ``fcl.Convex``, turned by the heading theta and placed at the centre (its
rotation is part of every query, so the queries take the headings); the exact planar distance that
picks the deciding sample is ``geometry.footprint_polygon_distance`` / ``footprint_disc_distance``
(the separating-axis test and the vertices' distances: exact for two convex shapes, apart and on
overlap).  On overlap with a non-convex obstacle the depth reported is its deepest part's (not the
region's exact depth, as for the disc): the sign, which decides, is exact.

Moving obstacles translate at constant velocity or follow a track (``tracks.ObstacleTrack``);
instead of moving the obstacle, the robot is placed at its position relative to the obstacle's
frame at t = 0: q = p(t) - d(t), with the displacement d(t) = v_obs t or the track's (piecewise
linear in t), turned back by the track's rotation about its pivot where a polygon's track turns
(``geometry._Motion.to_frame``).  Between samples no point of an obstacle moves faster than its
``max_speed`` (|v_obs|, or the track's fastest segment plus its turn rate times the farthest vertex
from the pivot), which is the speed the margins use.

A non-convex obstacle (``geometry.RegionObstacle``) enters as its convex parts: one broadphase
entry and one fcl object per part, their results reduced to one value per obstacle (the smallest
distance over the parts, exact outside since the parts' union is the obstacle).  Where the robot
centre is inside a part the depth is the region's exact signed distance (nearest edge of the
outline), not the part's, so the overlap depth of a non-convex obstacle is exact too.

For the population evaluation (``critical_clearance``) a broadphase on bounding circles (a dense
test for few obstacles, ``broadphase.GridIndex`` for many) and the exact planar distances of
``geometry.py`` find, for each trajectory and obstacle within reach, the sample that decides the
constraint; fcl computes the clearance there when the two are apart, and the exact planar depth is
kept where they overlap (fcl's EPA is slow, approximate and may not terminate; see
docs/formulation.md).  Pairs farther than the floor are never queried.
"""
from __future__ import annotations

import fcl
import numpy as np

from wmr_pymoo.model.ops import NUMPY
from wmr_pymoo.model.physics import disc_distance
from wmr_pymoo.validation import plain
from wmr_pymoo.world.broadphase import GridIndex
from wmr_pymoo.world.geometry import (CircleObstacle, PolygonObstacle, RegionObstacle, box_signed_distance,
                                      edges_signed_distance, footprint_disc_distance, footprint_polygon_distance,
                                      rectangle_frame, ring_edges)
from wmr_pymoo.world.meshes import PRISM_HEIGHT, prism

_RECT, _DISC, _POLY = 0, 1, 2

#: From this many fixed obstacles on, the broadphase looks pairs up in a grid index instead of
#: testing every (sample, obstacle) pair.
GRID_MIN_OBSTACLES = 32

#: Without a floor every (sample, obstacle) pair is examined; populations whose pairs exceed this
#: are evaluated in chunks of trajectories (about 40 bytes per pair and array in flight).
MAX_PAIRS = 2_000_000


def _fcl_objects(obstacle, frame=None):
    """fcl collision objects of an obstacle at t = 0: (for the unsigned query, for the signed one).

    Discs are fcl spheres centred on z = 0 for the unsigned query (sphere-sphere distance is exact
    and equals the planar disc-disc distance) and tall cylinders for the penetration depth (fcl's
    EPA does not terminate for nearly concentric spheres); rectangles are fcl boxes (exact
    sphere-box distance), other convex polygons trimesh prisms as ``fcl.Convex`` (GJK, accurate
    to a few 1e-4 m).
    """
    if isinstance(obstacle, CircleObstacle):
        tf = fcl.Transform(np.array([*obstacle.center, 0.0]))
        return (fcl.CollisionObject(fcl.Sphere(float(obstacle.radius)), tf),
                fcl.CollisionObject(fcl.Cylinder(float(obstacle.radius), PRISM_HEIGHT), tf))
    obj = _polygon_object(obstacle, frame)
    return obj, obj


def _polygon_object(obstacle, rect=None):
    """fcl object of a convex polygon; ``rect``: its ``rectangle_frame`` if it is a rectangle."""
    if rect is not None:
        w, h, c, a = rect
        rot = np.array([[np.cos(a), -np.sin(a), 0.0], [np.sin(a), np.cos(a), 0.0], [0.0, 0.0, 1.0]])
        return fcl.CollisionObject(fcl.Box(float(w), float(h), PRISM_HEIGHT), fcl.Transform(rot, np.array([*c, 0.0])))
    verts, faces = prism(obstacle.vertices)
    flat = np.hstack([np.full((len(faces), 1), 3), faces]).ravel()
    return fcl.CollisionObject(fcl.Convex(verts, len(faces), flat), fcl.Transform())


class ClearanceModel:
    """fcl objects of a scene's obstacles and the robot, with batched clearance queries.

    Parameters
    ----------
    obstacles : sequence of PolygonObstacle, RegionObstacle or CircleObstacle
    robot_radius : float
        Radius of the robot's disc footprint, m; with ``footprint``, a disc that contains it in every
        heading (at least its circumscribed radius: the broadphase's reach).
    footprint : array_like, shape (F, 2), optional
        The oriented footprint, a convex counter-clockwise polygon in the robot's frame, m
        (``RobotParams.footprint``); None: the disc.  With it every query takes the headings.
    """

    def __init__(self, obstacles, robot_radius: float, footprint=None):
        self.obstacles = tuple(obstacles)
        self.robot_radius = float(robot_radius)
        self.footprint = None if footprint is None else np.asarray(footprint, dtype=float).reshape(-1, 2)
        self._build()

    def _build(self) -> None:
        # the convex pieces (fcl objects and broadphase entries) and the obstacle each belongs to
        pieces, owner = [], []
        for k, ob in enumerate(self.obstacles):
            if isinstance(ob, RegionObstacle):
                pieces += [PolygonObstacle(f"{ob.name}/{j}", p, ob.velocity, ob.track) for j, p in enumerate(ob.parts)]
                owner += [k] * len(ob.parts)
            else:
                pieces.append(ob)
                owner.append(k)
        self._pieces, self._owner = tuple(pieces), np.array(owner, dtype=np.intp)
        self._region = np.array([isinstance(ob, RegionObstacle) for ob in self.obstacles], dtype=bool)
        self._has_regions = bool(self._region.any())
        # the rings' edges of the regions, in CSR by obstacle, for their exact depth (all at once)
        rings = [(ob.vertices, *ob.holes) if isinstance(ob, RegionObstacle) else () for ob in self.obstacles]
        n_edges = [sum(len(r) for r in rs) for rs in rings]
        self._edge_ptr = np.concatenate([[0], np.cumsum(n_edges)]).astype(np.intp)
        flat = [r for rs in rings for r in rs]
        self._edge_a, self._edge_b = ring_edges(flat) if flat else (np.empty((0, 2)), np.empty((0, 2)))
        frames = [None if isinstance(ob, CircleObstacle) else rectangle_frame(ob.vertices) for ob in self._pieces]
        pairs = [_fcl_objects(ob, f) for ob, f in zip(self._pieces, frames)]
        self._objects = [p[0] for p in pairs]
        self._signed_objects = [p[1] for p in pairs]
        if self.footprint is None:
            self._robot = fcl.CollisionObject(fcl.Sphere(self.robot_radius), fcl.Transform())
        else:
            verts, faces = prism(self.footprint)
            flat = np.hstack([np.full((len(faces), 1), 3), faces]).ravel()
            self._robot = fcl.CollisionObject(fcl.Convex(verts, len(faces), flat), fcl.Transform())
            F = self.footprint
            e = np.roll(F, -1, axis=0) - F
            self._fp_rho = float(np.max(np.hypot(F[:, 0], F[:, 1])))
            # the largest disc about the origin inside: the least distance from it to an edge's line
            self._fp_rin = float(max(0.0, np.min((e[:, 0] * (-F[:, 1]) - e[:, 1] * (-F[:, 0])) / np.hypot(e[:, 0], e[:, 1]))))
        self._unsigned = fcl.DistanceRequest()
        self._signed = fcl.DistanceRequest(enable_signed_distance=True)
        self._velocities = np.array([ob.velocity for ob in self._pieces], dtype=float).reshape(-1, 2)
        # the pieces that follow tracks (their velocity is zero), with their tracks
        self._tracked = [(k, ob.track) for k, ob in enumerate(self._pieces) if ob.track is not None]
        # fcl.distance returns the distance and also lowers result.min_distance, converting the
        # nearest points and geometries to Python objects when it does; a result already at -inf is
        # never lowered, which skips that work (0.70 instead of 1.79 us per sphere-box query)
        self._sink = fcl.DistanceResult(-np.inf)
        # parameters of the exact planar distances and of the broadphase, per piece
        n = len(self._pieces)
        self._kind = np.full(n, _POLY, dtype=np.intp)
        self._center = np.array([ob.centroid for ob in self._pieces], dtype=float).reshape(n, 2)
        self._rho = np.array([ob.bounding_radius for ob in self._pieces], dtype=float)
        self._cs = np.zeros((n, 2))
        self._half = np.zeros((n, 2))
        for k, (ob, f) in enumerate(zip(self._pieces, frames)):
            if isinstance(ob, CircleObstacle):
                self._kind[k] = _DISC
                continue
            if f is not None:
                self._kind[k] = _RECT
                self._half[k] = 0.5 * f[0], 0.5 * f[1]
                self._center[k] = f[2]
                self._cs[k] = np.cos(f[3]), np.sin(f[3])
                self._rho[k] = 0.5 * float(np.hypot(f[0], f[1]))
        self._speed = np.linalg.norm(self._velocities, axis=1)  # per piece, a bound at all t
        for k, _ in self._tracked:  # the track's fastest segment, plus its turn rate times the reach
            self._speed[k] = self._pieces[k].max_speed
        self._obstacle_speed = np.array([ob.max_speed for ob in self.obstacles], dtype=float)
        moving = np.array([ob.moving for ob in self._pieces], dtype=bool)
        self._static = np.flatnonzero(~moving)
        self._moving = np.flatnonzero(moving)
        self._moving_column = np.full(len(self._pieces), -1, dtype=np.intp)  # piece -> its index in _moving
        self._moving_column[self._moving] = np.arange(self._moving.size)
        self._grid = None
        if self._static.size >= GRID_MIN_OBSTACLES:
            self._grid = GridIndex(self._center[self._static], self._rho[self._static], 2.0 * self.robot_radius)

    # fcl objects are not picklable: rebuild them after unpickling (pymoo pickles problems for checkpoints)
    def __getstate__(self):
        return {"obstacles": self.obstacles, "robot_radius": self.robot_radius, "footprint": self.footprint}

    def __setstate__(self, state):
        self.obstacles, self.robot_radius = state["obstacles"], state["robot_radius"]
        self.footprint = state.get("footprint")
        self._build()

    def _headings(self, headings, shape):
        """The headings (rad) of the queries, as an array of ``shape``; required with a footprint."""
        if self.footprint is None:
            return None
        if headings is None:
            raise ValueError("an oriented footprint's clearance needs the headings (rad) of the points")
        return np.broadcast_to(np.asarray(headings, dtype=float), shape).reshape(shape)

    def _place_robot(self, q, theta=None) -> None:
        """The fcl robot at centre q (3,) and, with a footprint, turned by heading theta (rad)."""
        self._robot.setTranslation(q)
        if theta is not None:
            c, s = np.cos(theta), np.sin(theta)
            self._robot.setRotation(np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]))

    @property
    def n_obstacles(self) -> int:
        return len(self.obstacles)

    @property
    def n_pieces(self) -> int:
        """Number of convex pieces (obstacles, with each non-convex one counted by its parts)."""
        return len(self._pieces)

    @property
    def obstacle_speeds(self) -> np.ndarray:
        """|v| of each obstacle (a track's fastest segment speed), shape (n_obs,), m/s."""
        return self._obstacle_speed

    def _relative(self, P: np.ndarray, T: np.ndarray, ob: np.ndarray) -> np.ndarray:
        """The points P (K, 2) at times T (K,) in the frame at t = 0 of piece ``ob[i]`` each, shape
        (K, 2), m: P - T v, or the track's ``to_frame`` (displaced back, turned back)."""
        rel = P - T[:, None] * self._velocities[ob]
        for k, _ in self._tracked:
            sel = np.flatnonzero(ob == k)
            if sel.size:
                rel[sel] = self._pieces[k].to_frame(P[sel], T[sel])
        return rel

    def _grid_frames(self, P: np.ndarray, T: np.ndarray, idx: np.ndarray) -> np.ndarray:
        """Every point P (N, 2) at its time T (N,) in the frame at t = 0 of every piece of ``idx``
        (m,), shape (N, m, 2), m; once per track and kind of motion (the parts of a region share it)."""
        Q = P[:, None, :] - T[:, None, None] * self._velocities[idx][None]
        done = {}
        for k, track in self._tracked:
            piece = self._pieces[k]
            for j in np.flatnonzero(idx == k):
                key = (id(track), piece.turning)
                if key not in done:
                    done[key] = piece.to_frame(P, T)
                Q[:, j] = done[key]
        return Q

    def _query(self, k: int, q: np.ndarray, theta=None) -> float:
        """Signed distance robot-piece k with the robot centre at q (obstacle frame at t = 0), heading
        theta (rad; the oriented footprint's).

        The unsigned query is exact for sphere-sphere and sphere-box; fcl answers -1 on contact,
        and only then the signed (EPA) query gives the penetration depth (for the oriented footprint
        the exact planar depth, ``geometry.footprint_*_distance``, as EPA's is approximate).
        """
        self._place_robot(np.array([q[0], q[1], 0.0]), theta)
        d = fcl.distance(self._robot, self._objects[k], self._unsigned, self._sink)
        if d < 0.0:
            if self.footprint is not None:
                return float(self._pair_distance(np.asarray(q, float)[None], np.array([k]), np.array([theta]))[0])
            d = fcl.distance(self._robot, self._signed_objects[k], self._signed, self._sink)
        return float(d)

    def clearance(self, points: np.ndarray, times: np.ndarray, headings=None) -> np.ndarray:
        """Signed clearance from every point to every obstacle, one fcl query each.

        Parameters
        ----------
        points : ndarray, shape (n, 2)
            Robot centre, m.
        times : ndarray, shape (n,)
            Times of the points, s (moving obstacles are taken there).
        headings : ndarray, shape (n,), optional
            Headings of the oriented footprint, rad (required with one).

        Returns
        -------
        ndarray, shape (n, n_obs)
            Distance between the footprint and each obstacle, m; negative when they overlap.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        times = np.asarray(times, dtype=float).reshape(-1)
        theta = self._headings(headings, times.shape)
        out = np.full((len(points), self.n_obstacles), np.inf)
        for k in range(self.n_pieces):
            rel = self._relative(points, times, np.full(len(times), k, dtype=np.intp))
            col = self._owner[k]
            for i, q in enumerate(rel):
                out[i, col] = min(out[i, col], self._query(k, q, None if theta is None else float(theta[i])))
        for col in np.flatnonzero(self._region) if self.footprint is None else ():  # inside a part: the region's exact depth
            inside = np.flatnonzero(out[:, col] < 0.0)
            if inside.size:
                rel = self.obstacles[col].to_frame(points[inside], times[inside])
                out[inside, col] = self.obstacles[col].signed_distance(rel) - self.robot_radius
        return out

    def min_clearance(self, points: np.ndarray, times: np.ndarray, reach: float = 1.0, headings=None) -> np.ndarray:
        """Signed clearance from every point to its nearest obstacle, shape (n,); inf without obstacles.

        ``critical_clearance`` with each point as a one-sample trajectory, nothing to keep and the
        worst obstacle: fcl's distance where the nearest obstacle is apart, the planar depth on
        overlap.  Points with nothing within ``reach`` (m) are asked again with a reach four times
        larger, until every point has its nearest obstacle; the work per point does not grow with
        the far obstacles.  ``headings`` (n,), rad: the oriented footprint's (required with one).
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        times = np.asarray(times, dtype=float).reshape(-1)
        theta = self._headings(headings, times.shape)
        out = np.full(len(points), np.inf)
        if self.n_obstacles == 0 or len(points) == 0:
            return out
        todo, f = np.arange(len(points)), float(reach)
        while todo.size:
            zero = np.zeros((todo.size, 1))
            last = f > 1e7  # no floor at all (every pair) for whatever is still left
            short = self.critical_clearance(points[todo, None], times[todo, None], zero, zero, None if last else f,
                                            worst=True, headings=None if theta is None else theta[todo, None])[:, 0]
            if last:
                out[todo] = -short
                break
            done = short > -f  # strictly above the floor: the nearest obstacle was within reach
            out[todo[done]] = -short[done]
            todo, f = todo[~done], 4.0 * f
        return out

    def _pair_distance(self, q: np.ndarray, obs: np.ndarray, theta=None) -> np.ndarray:
        """Exact planar signed distance from the robot centres q (K, 2) to pieces ``obs`` (K,)
        (positions relative to each obstacle's frame at t = 0), minus the robot radius; shape (K,).
        With the oriented footprint, the footprint at headings theta (K,) to the pieces.

        Inside a piece of a non-convex obstacle the value is the obstacle's exact signed distance."""
        if self.footprint is not None:
            return self._footprint_distance(q, obs, theta)
        d = self._centre_distance(q, obs)
        if self._has_regions:
            inner = np.flatnonzero((d < 0.0) & self._region[self._owner[obs]])
            if inner.size:
                d[inner] = edges_signed_distance(self._edge_a, self._edge_b, self._edge_ptr,
                                                 self._owner[obs[inner]], q[inner])
        return d - self.robot_radius

    def _centre_distance(self, q: np.ndarray, obs: np.ndarray) -> np.ndarray:
        """Exact planar signed distance from the points q (K, 2) to pieces ``obs`` (K,), each piece's own."""
        d = np.empty(len(obs))
        kind = self._kind[obs]
        r = np.flatnonzero(kind == _RECT)
        if r.size:
            o = obs[r]
            d[r] = box_signed_distance(q[r, 0] - self._center[o, 0], q[r, 1] - self._center[o, 1],
                                       self._cs[o, 0], self._cs[o, 1], self._half[o, 0], self._half[o, 1])
        c = np.flatnonzero(kind == _DISC)
        if c.size:
            o = obs[c]
            d[c] = disc_distance(NUMPY, q[c, 0] - self._center[o, 0], q[c, 1] - self._center[o, 1], self._rho[o])
        p = np.flatnonzero(kind == _POLY)
        if p.size:
            for k in np.unique(obs[p]):
                sel = p[obs[p] == k]
                d[sel] = self._pieces[k].signed_distance(q[sel])
        return d

    def _footprint_distance(self, q: np.ndarray, obs: np.ndarray, theta: np.ndarray) -> np.ndarray:
        """Exact planar signed distance between the oriented footprint (centres q (K, 2), headings
        theta (K,)) and pieces ``obs`` (K,): discs at once, each polygon piece's pairs together."""
        d = np.empty(len(obs))
        c = np.flatnonzero(self._kind[obs] == _DISC)
        if c.size:
            o = obs[c]
            d[c] = footprint_disc_distance(self.footprint, q[c], theta[c], self._center[o], self._rho[o])
        p = np.flatnonzero(self._kind[obs] != _DISC)
        if p.size:
            for k in np.unique(obs[p]):
                sel = p[obs[p] == k]
                d[sel] = footprint_polygon_distance(self.footprint, q[sel], theta[sel], self._pieces[k].vertices)
        return d

    def _footprint_shortfall(self, q, obs, theta, need, key, n_key) -> np.ndarray:
        """need - (exact footprint distance) of the pairs (q, obs, theta) that can decide their key's
        maximum, -inf for the others (which cannot: the result is the same).

        The footprint lies between the discs of radii r_in (the largest about the origin inside it)
        and rho (the circumscribed), so its distance lies in [d_c - rho, d_c - r_in], d_c the centre's
        (signed distances shrink as the set grows, apart and on overlap); a pair whose shortfall's
        upper bound is below the largest lower bound of its key is never the maximum."""
        dc = self._centre_distance(q, obs)
        upper, lower = need - (dc - self._fp_rho), need - (dc - self._fp_rin)
        best = np.full(n_key, -np.inf)
        np.maximum.at(best, key, lower)
        cand = np.flatnonzero(upper >= best[key])
        short = np.full(len(obs), -np.inf)
        short[cand] = need[cand] - self._footprint_distance(q[cand], obs[cand], theta[cand])
        return short

    def _candidates(self, idx, P, T, B, rate, extra, grid=None, frames=None):
        """Pairs (point, obstacle of ``idx``) whose bounding circles come within B + rate |v| + extra
        of each other, the obstacles taken at the points' times.

        Any other pair keeps a clearance of at least its requirement + floor (extra = R + floor), so
        it cannot fall short by more than -floor and is skipped.  With ``grid`` (the
        ``broadphase.GridIndex`` of the fixed obstacles ``idx``, built from ``GRID_MIN_OBSTACLES`` of
        them on) the pairs are looked up there, one cell per point; otherwise every pair is tested.
        """
        if idx.size == 0:
            return np.empty(0, np.intp), np.empty(0, np.intp)
        if grid is not None:
            pt, j = grid.query(P, B + extra)
            return pt, idx[j]
        if frames is not None:  # the points in the pieces' frames at t = 0, (N, len(idx), 2)
            qx = frames[..., 0] - self._center[idx, 0]
            qy = frames[..., 1] - self._center[idx, 1]
        else:  # constant velocities: as before the tracks, operation for operation
            qx = P[:, None, 0] - T[:, None] * self._velocities[idx, 0] - self._center[idx, 0]
            qy = P[:, None, 1] - T[:, None] * self._velocities[idx, 1] - self._center[idx, 1]
        reach = B[:, None] + rate[:, None] * self._speed[idx] + (extra + self._rho[idx])
        pt, j = np.nonzero(qx * qx + qy * qy < reach * reach)
        return pt, idx[j]

    def critical_clearance(self, points: np.ndarray, times: np.ndarray, base: np.ndarray,
                           rate: np.ndarray, floor: float | None = None, worst: bool = False,
                           planar: bool = False, headings=None) -> np.ndarray:
        """Worst clearance shortfall of each trajectory against each obstacle.

        Computes ``max(max_k (delta_kj - d_kj), -floor)`` for every trajectory and obstacle j (or,
        with ``worst``, its maximum over the obstacles), where d_kj is the clearance at sample k and
        delta_kj = base_k + rate_k |v_j| the clearance the sample must keep.

        Only the pairs that can exceed ``-floor`` are examined: a broadphase on bounding circles
        (a dense test below ``GRID_MIN_OBSTACLES`` fixed obstacles, ``GridIndex`` from there on)
        keeps the (sample, obstacle) pairs that come close enough, the exact planar distance
        (``geometry.py``) picks the deciding sample among them, and fcl's unsigned distance is
        queried there if the robot and the obstacle are apart (on overlap the planar depth is
        kept): at most one query per (trajectory, obstacle) within reach, none for the others.  The
        result equals ``max(brute-force fcl maximum, -floor)`` (tested; to EPA's ~1e-6 m on overlaps).

        Parameters
        ----------
        points : ndarray, shape (n_pop, n, 2)
        times : ndarray, shape (n_pop, n)
        base, rate : ndarray, shape (n_pop, n)
            Clearance each sample must keep from a fixed obstacle (m), and its growth with the
            obstacle's speed (s): the inflation that makes the check hold in continuous time.
        floor : float or None
            Shortfalls below ``-floor`` (m) are reported as ``-floor``; None: no floor (every pair
            examined and queried).
        worst : bool
            One column, the worst obstacle, instead of one per obstacle.
        planar : bool
            Keep the exact planar shortfall at the deciding sample, without the fcl query (the
            many point queries of the search's interval subdivision, ``TrajectoryModel``).
        headings : ndarray, shape (n_pop, n), optional
            Headings of the oriented footprint at the samples, rad (required with one; ignored
            without).

        Returns
        -------
        ndarray, shape (n_pop, n_obs), or (n_pop, 1) with ``worst``
            Positive where the constraint is violated, m.
        """
        n_pop, n = points.shape[:2]
        n_obs = self.n_obstacles
        if n_obs == 0:
            return np.empty((n_pop, 0))
        theta = self._headings(headings, (n_pop, n))
        if floor is not None and not (floor >= 0.0 and np.isfinite(floor)):
            raise ValueError(f"floor must be a finite number >= 0 or None, got {plain(floor)}")
        if floor is None and n_pop > 1 and n_pop * n * n_obs > MAX_PAIRS:  # bound the pair arrays' memory
            step = max(1, MAX_PAIRS // (n * n_obs))
            return np.concatenate([self.critical_clearance(points[a:a + step], times[a:a + step], base[a:a + step],
                                                           rate[a:a + step], None, worst, planar,
                                                           None if theta is None else theta[a:a + step])
                                   for a in range(0, n_pop, step)])
        N = n_pop * n
        P, T = points.reshape(N, 2), times.reshape(N)
        B, Rt = base.reshape(N), rate.reshape(N)
        if floor is None:  # every pair
            pt, ob = np.repeat(np.arange(N), self.n_pieces), np.tile(np.arange(self.n_pieces), N)
        else:
            extra = self.robot_radius + floor
            ps, os_ = self._candidates(self._static, P, T, B, Rt, extra, grid=self._grid)
            # with tracks: the points in the moving pieces' frames once, for the broadphase and the pairs
            moved = self._grid_frames(P, T, self._moving) if self._tracked else None
            pm, om = self._candidates(self._moving, P, T, B, Rt, extra, frames=moved)
            pt, ob = np.concatenate([ps, pm]), np.concatenate([os_, om])
        if not self._tracked:  # constant velocities: as before the tracks, operation for operation
            rel = P[pt] - T[pt, None] * self._velocities[ob]
        elif floor is None:
            rel = self._relative(P[pt], T[pt], ob)
        else:  # a fixed piece's pairs do not move; a moving one's frame is in ``moved``
            rel = P[pt].copy()
            col = self._moving_column[ob]
            m = np.flatnonzero(col >= 0)
            rel[m] = moved[pt[m], col[m]]
        need = B[pt] + Rt[pt] * self._speed[ob]
        th = None if theta is None else theta.reshape(N)[pt]
        n_key = n_pop if worst else n_pop * n_obs
        owner = self._owner[ob] if self._has_regions else ob  # pieces of one obstacle share a key
        key = pt // n if worst else (pt // n) * n_obs + owner
        if th is None:
            short = need - self._pair_distance(rel, ob)
        else:
            short = self._footprint_shortfall(rel, ob, th, need, key, n_key)
        if floor is not None:
            keep = short > -floor
            pt, ob, rel, need, short = pt[keep], ob[keep], rel[keep], need[keep], short[keep]
            th = None if th is None else th[keep]
            key = key[keep]
        best = np.full(n_key, -np.inf)
        np.maximum.at(best, key, short)
        pair = np.full(n_key, -1, dtype=np.intp)
        hit = np.flatnonzero(short == best[key])
        pair[key[hit]] = hit  # the deciding (sample, obstacle) pair of each key within reach
        out = np.full(n_key, -np.inf if floor is None else -floor)
        keys = np.flatnonzero(pair >= 0)
        sel = pair[keys]
        vals = short[sel]  # exact planar shortfall at the deciding sample
        sep = np.flatnonzero(vals < need[sel]) if not planar else np.empty(0, np.intp)  # apart: fcl's clearance
        q = np.zeros((len(sep), 3))
        q[:, :2] = rel[sel[sep]]
        robot, req, distance, sink, objects = self._robot, self._unsigned, fcl.distance, self._sink, self._objects
        d = np.empty(len(sep))
        if th is None:
            for i, (qi, k) in enumerate(zip(q, ob[sel[sep]].tolist())):
                robot.setTranslation(qi)
                d[i] = distance(robot, objects[k], req, sink)
        else:  # the oriented footprint: turned by each pair's heading
            for i, (qi, k, a) in enumerate(zip(q, ob[sel[sep]].tolist(), th[sel[sep]].tolist())):
                self._place_robot(qi, a)
                d[i] = distance(robot, objects[k], req, sink)
        # fcl answers -1 on contact, which the planar distance did not see (a GJK tolerance on a
        # touching pair): keep the planar value there
        vals[sep] = np.where(d >= 0.0, need[sel[sep]] - d, vals[sep])
        out[keys] = vals if floor is None else np.maximum(vals, -floor)
        return out.reshape(n_pop, -1)
