"""Clearance between the robot's disc footprint and the obstacles through python-fcl.

This is the only module that imports ``fcl``.  The robot is an ``fcl.Sphere`` of the footprint
radius at z = 0 (see ``_fcl_object`` for the obstacles); all shapes are centred on z = 0 and the
prisms are tall, so the 3-D signed distance equals the planar signed distance between the disc and
the footprint (negative: penetration depth).

Moving obstacles translate at constant velocity; instead of moving the obstacle, the robot is
placed at its position relative to the obstacle's frame at t = 0: q = p(t) - v_obs t.

For the population evaluation (``critical_clearance``) an exact NumPy broadphase
(``geometry.py``) finds, for each trajectory and obstacle, the sample that decides the
constraint, and fcl computes the clearance there: one fcl query per (trajectory, obstacle) pair
instead of one per sample.
"""
from __future__ import annotations

import fcl
import numpy as np

from .geometry import CircleObstacle, rectangle_frame
from .meshes import PRISM_HEIGHT, prism


def _fcl_objects(obstacle):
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
    obj = _polygon_object(obstacle)
    return obj, obj


def _polygon_object(obstacle):
    rect = rectangle_frame(obstacle.vertices)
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
    obstacles : sequence of PolygonObstacle or CircleObstacle
    robot_radius : float
        Radius of the robot's disc footprint, m.
    """

    def __init__(self, obstacles, robot_radius: float):
        self.obstacles = tuple(obstacles)
        self.robot_radius = float(robot_radius)
        self._build()

    def _build(self) -> None:
        pairs = [_fcl_objects(ob) for ob in self.obstacles]
        self._objects = [p[0] for p in pairs]
        self._signed_objects = [p[1] for p in pairs]
        self._robot = fcl.CollisionObject(fcl.Sphere(self.robot_radius), fcl.Transform())
        self._unsigned = fcl.DistanceRequest()
        self._signed = fcl.DistanceRequest(enable_signed_distance=True)
        self._velocities = np.array([ob.velocity for ob in self.obstacles], dtype=float).reshape(-1, 2)
        self._translation = np.zeros(3)
        # parameters of the exact planar broadphase, grouped by kind (rectangles and discs vectorized)
        rect, disc, poly, frames = [], [], [], []
        for k, ob in enumerate(self.obstacles):
            if isinstance(ob, CircleObstacle):
                disc.append(k)
                continue
            f = rectangle_frame(ob.vertices)
            if f is None:
                poly.append(k)
            else:
                rect.append(k)
                frames.append(f)
        self._rect = np.array(rect, dtype=np.intp)
        self._rect_half = np.array([[0.5 * f[0], 0.5 * f[1]] for f in frames]).reshape(-1, 2)
        self._rect_center = np.array([f[2] for f in frames], dtype=float).reshape(-1, 2)
        self._rect_cs = np.array([[np.cos(f[3]), np.sin(f[3])] for f in frames]).reshape(-1, 2)
        self._disc = np.array(disc, dtype=np.intp)
        self._disc_center = np.array([self.obstacles[k].center for k in disc], dtype=float).reshape(-1, 2)
        self._disc_radius = np.array([self.obstacles[k].radius for k in disc], dtype=float)
        self._poly = poly

    # fcl objects are not picklable: rebuild them after unpickling (pymoo pickles problems for checkpoints)
    def __getstate__(self):
        return {"obstacles": self.obstacles, "robot_radius": self.robot_radius}

    def __setstate__(self, state):
        self.obstacles, self.robot_radius = state["obstacles"], state["robot_radius"]
        self._build()

    @property
    def n_obstacles(self) -> int:
        return len(self.obstacles)

    @property
    def obstacle_speeds(self) -> np.ndarray:
        """|v| of each obstacle, shape (n_obs,), m/s."""
        return np.linalg.norm(self._velocities, axis=1)

    def _query(self, k: int, q: np.ndarray) -> float:
        """Signed distance robot-obstacle k with the robot centre at q (obstacle frame at t = 0).

        The unsigned query is exact for sphere-sphere and sphere-box; fcl answers -1 on contact,
        and only then the signed (EPA) query gives the penetration depth.
        """
        self._robot.setTranslation(np.array([q[0], q[1], 0.0]))
        d = fcl.distance(self._robot, self._objects[k], self._unsigned, fcl.DistanceResult())
        if d < 0.0:
            d = fcl.distance(self._robot, self._signed_objects[k], self._signed, fcl.DistanceResult())
        return float(d)

    def clearance(self, points: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Signed clearance from every point to every obstacle, one fcl query each.

        Parameters
        ----------
        points : ndarray, shape (n, 2)
            Robot centre, m.
        times : ndarray, shape (n,)
            Times of the points, s (moving obstacles are taken there).

        Returns
        -------
        ndarray, shape (n, n_obs)
            Distance between the footprint and each obstacle, m; negative when they overlap.
        """
        points = np.asarray(points, dtype=float).reshape(-1, 2)
        times = np.asarray(times, dtype=float).reshape(-1)
        out = np.empty((len(points), self.n_obstacles))
        for k in range(self.n_obstacles):
            rel = points - times[:, None] * self._velocities[k]
            for i, q in enumerate(rel):
                out[i, k] = self._query(k, q)
        return out

    def analytic_clearance(self, points: np.ndarray, times: np.ndarray) -> np.ndarray:
        """Same as ``clearance`` from the exact planar formulas (no fcl); shape (..., n_obs)."""
        points = np.asarray(points, dtype=float)
        times = np.asarray(times, dtype=float)
        out = np.empty(points.shape[:-1] + (self.n_obstacles,))
        px, py, t = points[..., 0, None], points[..., 1, None], times[..., None]
        R = self.robot_radius
        chunk = 64  # obstacles per vectorized block: bounds the temporaries to 64 x the samples
        for a in range(0, len(self._rect), chunk):
            idx = self._rect[a:a + chunk]
            v, c = self._velocities[idx], self._rect_center[a:a + chunk]
            cs, half = self._rect_cs[a:a + chunk], self._rect_half[a:a + chunk]
            dx = (px - t * v[:, 0]) - c[:, 0]  # same operations as geometry._rectangle_signed_distance
            dy = (py - t * v[:, 1]) - c[:, 1]
            qx = np.abs(cs[:, 0] * dx + cs[:, 1] * dy) - half[:, 0]
            qy = np.abs(-cs[:, 1] * dx + cs[:, 0] * dy) - half[:, 1]
            outside = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0))
            out[..., idx] = np.where((qx <= 0) & (qy <= 0), np.maximum(qx, qy), outside) - R
        for a in range(0, len(self._disc), chunk):
            idx = self._disc[a:a + chunk]
            v, c = self._velocities[idx], self._disc_center[a:a + chunk]
            dx = (px - t * v[:, 0]) - c[:, 0]
            dy = (py - t * v[:, 1]) - c[:, 1]
            out[..., idx] = np.sqrt(dx * dx + dy * dy) - self._disc_radius[a:a + chunk] - R
        for k in self._poly:
            rel = points - times[..., None] * self._velocities[k]
            out[..., k] = self.obstacles[k].signed_distance(rel) - R
        return out

    def critical_clearance(self, points: np.ndarray, times: np.ndarray, margin: np.ndarray) -> np.ndarray:
        """Worst clearance shortfall of each trajectory against each obstacle.

        Computes ``max_k (margin[k, j] - clearance(points[k], times[k])[j])`` for every trajectory,
        the clearance at the maximizing sample coming from fcl.

        Parameters
        ----------
        points : ndarray, shape (n_pop, n, 2)
        times : ndarray, shape (n_pop, n)
        margin : ndarray, shape (n_pop, n, n_obs)
            Clearance each sample must keep (the inflation that makes the check hold in
            continuous time), m.

        Returns
        -------
        ndarray, shape (n_pop, n_obs)
            Positive where the constraint is violated, m.
        """
        n_pop = points.shape[0]
        out = np.empty((n_pop, self.n_obstacles))
        if self.n_obstacles == 0:
            return out
        n_obs = self.n_obstacles
        shortfall = margin - self.analytic_clearance(points, times)
        idx = np.argmax(shortfall, axis=1)  # (n_pop, n_obs): the deciding sample of each pair
        rows, cols = np.arange(n_pop)[:, None], np.arange(n_obs)[None, :]
        q = (points[rows, idx] - times[rows, idx][..., None] * self._velocities[None]).tolist()
        m = margin[rows, idx, cols]
        d = np.empty((n_pop, n_obs))
        robot, buf, req, distance, result = self._robot, self._translation, self._unsigned, fcl.distance, \
            fcl.DistanceResult
        for k in range(n_obs):
            obj = self._objects[k]
            for i in range(n_pop):
                buf[0], buf[1] = q[i][k]
                robot.setTranslation(buf)
                dist = distance(robot, obj, req, result())
                if dist < 0.0:  # contact: penetration depth from the signed query (see _query)
                    dist = distance(robot, self._signed_objects[k], self._signed, result())
                d[i, k] = dist
        out[:] = m - d
        return out
