"""Routes through a scene: the shortest collision-free polylines in distinct homotopy classes.

``find_routes(scene, k)`` builds a visibility graph of the map inflated by the footprint and returns
up to k routes from the start to the goal (at t = 0) that pass the fixed obstacles in different ways
(left or right of a block, through an aisle or around it), shortest first.  The search seeds its
initial population from them (``operators/routes.py``) and the refinement may start from them.

* **Inflated map.** A point is free when its footprint keeps ``R (1 + INFLATION)`` from every fixed
  obstacle (R the robot radius); moving obstacles are ignored (they are not where they are at t = 0).
* **Nodes.** Every convex corner of an obstacle outline (polygons, region outlines and holes; discs
  as circumscribed 16-gons) is offset into free space along its bisector, by the mitre length of the
  inflated distance (capped at 3 times it), so that both edges' offset lines meet there; nodes that
  are not free or lie outside the workspace are dropped.  Start and goal are nodes too.
* **Edges.** Two nodes (each with its ``NEIGHBOURS`` nearest, start and goal with all) are joined when the straight segment between them is free: its clearance,
  sampled every ``INFLATION R``, stays above ``R (1 + INFLATION / 2)``, so the footprint clears
  every obstacle everywhere on the segment (the signed distance is 1-Lipschitz).  Only obstacles
  whose bounding circle comes near the segment are sampled, every ``COARSE_STRIDE``-th sample
  first, then all samples of the segments still free: the same verdicts.
* **Routes.** Dijkstra on the graph augmented with the homotopy class: a state is a node and the
  winding angles of the path so far around one interior point of each fixed obstacle (its
  h-signature).  Two paths with the same ends are homotopic exactly when those angles agree (they
  differ by whole turns otherwise), so each (node, class) is settled once, each node in at most k
  classes, and the first k arrivals at the goal are the k shortest routes in distinct classes.

Plain NumPy (and scipy's graph search for the guide).  Scenes with more than ``MAX_NODES`` nodes
are reduced to the nodes nearest the start-goal segment; where those hold no route (on a large map
they may not join up: the 100 m warehouse of examples/maps/make_arena.py, pair 1: 6,389 nodes, no
route among the 400 nearest its diagonal), to the nodes nearest a *guide* -- the shortest
8-connected way from the start to the goal over a grid of the workspace (``_guide_path``: cells of
about R, at most ``GUIDE_CELLS``, a cell free when its centre keeps ``R (1 + INFLATION / 2)``) --
and ``GUIDE_NODES`` points of the guide itself.
See docs/formulation.md ("Routes").
"""
from __future__ import annotations

from dataclasses import dataclass
import heapq

import numpy as np

from wmr_pymoo.validation import plain
from wmr_pymoo.world.fields import distance_obstacles

__all__ = ["INFLATION", "MAX_NODES", "Route", "auto_segments", "find_routes", "homotopy_refs", "route_graph",
           "route_time_bound", "turn_angles",
           "winding_angles"]

#: The map is inflated by R (1 + INFLATION); edges keep at least R (1 + INFLATION / 2).
INFLATION = 0.1
#: Largest visibility graph built (nodes); obstacles far from the start-goal segment go first.
MAX_NODES = 400
#: Beyond this many nodes an edge is tried only to each node's NEIGHBOURS nearest nodes (start and
#: goal are tried to every node): with 100 generated obstacles (~540 corners) the full graph took 49 s.
NEIGHBOURS = 24
_DISC_SIDES = 16
#: Largest grid of the guide (``_guide_path``), cells; its cell is R or larger.
GUIDE_CELLS = 400_000
#: Points of the guide that become nodes of the graph, at most.
GUIDE_NODES = 100
#: A route's turn counts as a bend for ``auto_segments`` above this angle (rad, 20 degrees).
BEND_ANGLE = np.radians(20.0)


def turn_angles(points) -> np.ndarray:
    """How far a polyline ``points`` (m, 2) turns at each inner point, rad in [0, pi]: shape (m - 2,)."""
    d = np.diff(np.asarray(points, dtype=float), axis=0)
    return np.abs(np.arctan2(d[:-1, 0] * d[1:, 1] - d[:-1, 1] * d[1:, 0], np.sum(d[:-1] * d[1:], axis=1)))


@dataclass(frozen=True, eq=False)
class Route:
    """One route: its polyline from start to goal (n, 2) in m, its length (m) and its winding angle
    around each fixed obstacle (rad, the homotopy signature)."""

    points: np.ndarray
    length: float
    winding: np.ndarray

    @property
    def corners(self) -> int:
        """Number of bends (inner points of the polyline)."""
        return len(self.points) - 2

    @property
    def bends(self) -> int:
        """Number of inner points where the route turns by more than ``BEND_ANGLE``."""
        return int(np.sum(turn_angles(self.points) > BEND_ANGLE))


def _rings(ob):
    """Outline rings (each (n, 2)) of an obstacle: polygon vertices, region outline and holes, or a
    disc's circumscribed polygon (at the radius that keeps the inflation exact at the corners)."""
    if getattr(ob, "kind", None) == "circle" or hasattr(ob, "radius"):
        a = 2 * np.pi * np.arange(_DISC_SIDES) / _DISC_SIDES
        rho = float(ob.radius) / np.cos(np.pi / _DISC_SIDES)
        return [np.asarray(ob.center, float) + rho * np.column_stack([np.cos(a), np.sin(a)])]
    rings = [np.asarray(ob.vertices, float)]
    rings += [np.asarray(h, float) for h in getattr(ob, "holes", ())]
    return rings


def _interior_point(ob) -> np.ndarray:
    """A point inside the obstacle (for the winding angles)."""
    c = np.asarray(ob.centroid, float)
    if float(ob.signed_distance(c[None])[0]) < 0:
        return c
    for part in getattr(ob, "parts", ()):  # convex parts of a region
        p = np.asarray(part, float).mean(axis=0)
        if float(ob.signed_distance(p[None])[0]) < 0:
            return p
    V = np.asarray(ob.vertices, float)
    for i in range(len(V)):  # a point just inside a corner
        p = (V[i - 1] + V[i] + V[(i + 1) % len(V)]) / 3.0
        if float(ob.signed_distance(p[None])[0]) < 0:
            return p
    return c


def _clearance(obstacles, points: np.ndarray) -> np.ndarray:
    """Smallest signed distance (m) from each point (n, 2) to the obstacles' outlines."""
    out = np.full(len(points), np.inf)
    for ob in obstacles:
        out = np.minimum(out, ob.signed_distance(points))
    return out


def _corner_nodes(obstacles, delta: float) -> np.ndarray:
    """Convex corners of every outline offset into free space by their mitre length (see module)."""
    nodes = []
    for ob in obstacles:
        for ring in _rings(ob):
            if len(ring) < 3:
                continue
            prev, nxt = np.roll(ring, 1, axis=0), np.roll(ring, -1, axis=0)
            e1 = ring - prev
            e2 = nxt - ring
            e1 /= np.maximum(np.linalg.norm(e1, axis=1, keepdims=True), 1e-15)
            e2 /= np.maximum(np.linalg.norm(e2, axis=1, keepdims=True), 1e-15)
            bis = e1 - e2  # points away from the turn: out of a convex corner of a ccw ring
            norm = np.linalg.norm(bis, axis=1, keepdims=True)
            ok = norm[:, 0] > 1e-9
            bis = bis[ok] / norm[ok]
            half = 0.5 * np.arccos(np.clip(-np.sum(e1[ok] * e2[ok], axis=1), -1.0, 1.0))  # half the inner angle
            mitre = np.minimum(delta / np.maximum(np.sin(half), 1e-9), 3.0 * delta)[:, None]
            for sign in (1.0, -1.0):  # the free side depends on the ring's orientation: try both
                nodes.append(ring[ok] + sign * mitre * bis)
    return np.vstack(nodes) if nodes else np.empty((0, 2))


def _too_near(ob, points: np.ndarray, need: float) -> np.ndarray:
    """Which points lie less than ``need`` (m) from obstacle ``ob``: a distance field's own test
    (``below``, which needs no exact distance) where it has one, else its signed distance."""
    return ob.below(points, need) if hasattr(ob, "below") else ob.signed_distance(points) < need


def _segment_free(obstacles, a: np.ndarray, b: np.ndarray, need: float, step: float) -> np.ndarray:
    """For segments a[i] -> b[i] (each (E, 2)): does the clearance stay >= need at samples ``step``
    apart (so >= need - step / 2 everywhere)?  Only obstacles near a segment are sampled."""
    E = len(a)
    free = np.ones(E, dtype=bool)
    if E == 0:
        return free
    d = b - a
    L = np.linalg.norm(d, axis=1)
    lo, hi = np.minimum(a, b), np.maximum(a, b)
    for ob in obstacles:
        c = np.asarray(ob.centroid, float)
        reach = float(ob.bounding_radius) + need + step
        box = np.all((lo - reach <= c) & (c <= hi + reach), axis=1) & free  # cheap test first
        idx = np.flatnonzero(box)
        if idx.size == 0:
            continue
        f = np.clip(np.sum((c - a[idx]) * d[idx], axis=1) / np.maximum(L[idx] ** 2, 1e-30), 0.0, 1.0)
        idx = idx[np.linalg.norm(a[idx] + f[:, None] * d[idx] - c, axis=1) < reach]
        if idx.size == 0:
            continue
        n = np.maximum(2, np.ceil(L[idx] / step).astype(int) + 1)
        for stride in (COARSE_STRIDE, 1):  # every COARSE_STRIDE-th sample first: most blocked segments
            hit = _near_samples(ob, a[idx], d[idx], n, need, stride)  # end there, at a few of their samples
            free[idx[hit]] = False
            idx, n = idx[~hit], n[~hit]
            if idx.size == 0:
                break
    return free


#: ``_segment_free`` tests every this-many-th sample of the segments first, then all samples of the
#: segments still free: the same samples, so the same answers.  On the 100 m warehouse's pair 1 the
#: start's and the goal's edges to all 400 nodes run up to 150 m, 14,000 samples each, and most
#: are blocked within a few metres of their ends.
COARSE_STRIDE = 16


def _near_samples(ob, a: np.ndarray, d: np.ndarray, n: np.ndarray, need: float, stride: int) -> np.ndarray:
    """For segments a[i] + s d[i] (each (E, 2)) sampled at s = k / (n[i] - 1), k = 0 ... n[i] - 1:
    whether any of the samples k = 0, stride, 2 stride, ... and the last lies less than ``need`` from
    obstacle ``ob`` (stride 1: every sample)."""
    m = (n - 2) // stride + 2  # samples per segment: 0, stride, ... below n - 1, and n - 1
    rows = np.repeat(np.arange(len(n)), m)
    j = np.arange(rows.size) - np.repeat(np.cumsum(m) - m, m)
    k = np.where(j == m[rows] - 1, n[rows] - 1, j * stride)
    pts = a[rows] + (k / (n[rows] - 1))[:, None] * d[rows]
    hit = np.zeros(len(n), dtype=bool)
    np.logical_or.at(hit, rows, _too_near(ob, pts, need))
    return hit


def route_graph(scene, guide: bool = False):
    """The visibility graph of the inflated map: nodes (n, 2) (start first, goal second) and the
    symmetric matrix (n, n) of edge lengths (m, inf where there is no edge).

    The map's part -- its corner nodes and whether an edge between two of them is free -- depends on
    the fixed obstacles, the workspace and the footprint only, and is kept (``_map_graph``) for the
    next graph of the same scene's obstacles with other endpoints (``queries.MapPlanner``): a new
    start and goal cost their own edges only.  Beyond ``MAX_NODES`` the nodes nearest the start-goal
    segment are kept, or with ``guide`` those nearest the grid guide (``_guide_path``) and points of
    the guide itself."""
    R = scene.robot.radius
    need, step = R * (1 + 0.5 * INFLATION), INFLATION * R
    fixed = [ob for ob in scene.obstacles if not ob.moving]
    # distances to a map from its cells (``world.fields.CellDistance``: exact, without its outlines'
    # thousands of edges); the corners (the nodes) from its cells' outlines
    measured = distance_obstacles(scene, fixed, 1.01 * R * (1 + INFLATION))
    base, known = _map_graph(scene, fixed, measured)
    ids = np.arange(len(base))
    extra = np.empty((0, 2))
    if len(base) > MAX_NODES - 2:  # keep the nodes nearest the start-goal segment, or the guide
        way = _guide_path(scene, measured, need) if guide else None
        if way is not None:
            from scipy.spatial import cKDTree
            extra = way[np.unique(np.linspace(0, len(way) - 1, min(GUIDE_NODES, len(way))).round().astype(int))]
            ids = np.argsort(cKDTree(way).query(base)[0], kind="stable")[:MAX_NODES - 2 - len(extra)]
        else:
            a, d = scene.start, scene.goal - scene.start
            f = np.clip((base - a) @ d / max(float(d @ d), 1e-30), 0.0, 1.0)
            ids = np.argsort(np.linalg.norm(a + f[:, None] * d - base, axis=1))[:MAX_NODES - 2]
    nodes = np.vstack([scene.start, scene.goal, extra, base[ids]])
    # each node's index among the map's nodes; -1: start, goal and the guide's points
    ids = np.concatenate([np.full(2 + len(extra), -1), ids])
    n = len(nodes)
    i, j = np.triu_indices(n, 1)
    if n > NEIGHBOURS + 2:  # candidate edges: to each node's nearest nodes, and start and goal to all
        D = np.linalg.norm(nodes[:, None] - nodes[None], axis=-1)
        near = np.zeros((n, n), dtype=bool)
        rank = np.argsort(D, axis=1)[:, 1:NEIGHBOURS + 1]
        near[np.repeat(np.arange(n), NEIGHBOURS), rank.ravel()] = True
        near |= near.T
        near[:2, :] = near[:, :2] = True
        keep = near[i, j]
        i, j = i[keep], j[keep]
    ok = np.zeros(len(i), dtype=bool)
    pairs = [(min(a, b), max(a, b)) if a >= 0 and b >= 0 else None for a, b in zip(ids[i].tolist(), ids[j].tolist())]
    todo = np.array([k for k, pair in enumerate(pairs) if pair is None or pair not in known], dtype=int)
    if todo.size:
        ok[todo] = _segment_free(measured, nodes[i[todo]], nodes[j[todo]], need, step)
    for k, pair in enumerate(pairs):
        if pair is not None:
            if pair in known:
                ok[k] = known[pair]
            else:
                known[pair] = bool(ok[k])
    W = np.full((n, n), np.inf)
    L = np.linalg.norm(nodes[i] - nodes[j], axis=1)
    W[i[ok], j[ok]] = W[j[ok], i[ok]] = L[ok]
    return nodes, W


def _guide_path(scene, measured, need: float):
    """The shortest 8-connected way (points (n, 2), start and goal excluded) from the start's cell to
    the goal's over a grid of the workspace whose cells (square, of side max(R, sqrt(area /
    GUIDE_CELLS))) are free when their centre keeps ``need`` from ``measured`` and R from the
    workspace's edge; None where the grid holds no such way (or the start or goal has no free cell
    within two cells).  A guide for the visibility graph's nodes only: its own steps are not checked
    (the graph's edges are)."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import dijkstra

    R = scene.robot.radius
    x0, x1, y0, y1 = scene.workspace
    h = max(R, float(np.sqrt((x1 - x0) * (y1 - y0) / GUIDE_CELLS)))
    xs = np.arange(x0 + R, x1 - R + 1e-12, h)
    ys = np.arange(y0 + R, y1 - R + 1e-12, h)
    if len(xs) < 2 or len(ys) < 2:
        return None
    X, Y = np.meshgrid(xs, ys)  # (ny, nx), cell id = row * nx + col
    P = np.column_stack([X.ravel(), Y.ravel()])
    free = np.ones(len(P), dtype=bool)
    for ob in measured:
        free &= ~_too_near(ob, P, need)
    ny, nx = X.shape
    grid = free.reshape(ny, nx)
    idx = np.arange(ny * nx).reshape(ny, nx)
    rows, cols, w = [], [], []
    for di, dj, step in ((0, 1, h), (1, 0, h), (1, 1, h * np.sqrt(2)), (1, -1, h * np.sqrt(2))):
        j0, j1 = max(0, -dj), nx - max(0, dj)  # cell (i, j) and its neighbour (i + di, j + dj)
        a, b = grid[:ny - di, j0:j1], grid[di:, j0 + dj:j1 + dj]
        ia, ib = idx[:ny - di, j0:j1], idx[di:, j0 + dj:j1 + dj]
        both = a & b
        rows.append(ia[both])
        cols.append(ib[both])
        w.append(np.full(int(both.sum()), step))
    G = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))), shape=(ny * nx, ny * nx)).tocsr()

    def cell(p):  # the free cell nearest p, within two cells
        d = np.hypot(P[:, 0] - p[0], P[:, 1] - p[1])
        d[~free] = np.inf
        k = int(np.argmin(d))
        return k if d[k] <= 2 * h else None
    s, g = cell(scene.start), cell(scene.goal)
    if s is None or g is None:
        return None
    dist, pred = dijkstra(G, directed=False, indices=s, return_predecessors=True)
    if not np.isfinite(dist[g]):
        return None
    path = [g]
    while path[-1] != s:
        path.append(int(pred[path[-1]]))
    return P[np.array(path[::-1])]


def _map_graph(scene, fixed, measured=None) -> tuple:
    """The map's nodes (m, 2) -- the inflated corners inside the workspace and clear of the fixed
    obstacles -- and the edges between them found free so far ({(a, b): bool}, a < b), kept for the
    scene's obstacles (by identity, the last ``_GRAPHS_KEPT`` of them)."""
    R = scene.robot.radius
    key = (id(scene.obstacles), tuple(map(float, scene.workspace)), float(R))
    hit = _GRAPHS.get(key)
    if hit is not None and hit[0] is scene.obstacles:
        return hit[1], hit[2]
    delta = R * (1 + INFLATION)
    x0, x1, y0, y1 = scene.workspace
    nodes = _corner_nodes(fixed, delta)
    if len(nodes):
        inside = (nodes[:, 0] >= x0 + R) & (nodes[:, 0] <= x1 - R) & (nodes[:, 1] >= y0 + R) & (nodes[:, 1] <= y1 - R)
        nodes = nodes[inside]
        nodes = nodes[_clearance(fixed if measured is None else measured, nodes) >= delta * (1 - 1e-9)] if fixed else nodes
    nodes = nodes.reshape(-1, 2)
    if len(_GRAPHS) >= _GRAPHS_KEPT:
        _GRAPHS.pop(next(iter(_GRAPHS)))
    _GRAPHS[key] = (scene.obstacles, nodes, {})
    return nodes, _GRAPHS[key][2]


#: The map graphs kept (``_map_graph``): a scene's obstacles, its nodes and its known edges.
_GRAPHS: dict = {}
_GRAPHS_KEPT = 4


def _class_search(nodes: np.ndarray, W: np.ndarray, refs: np.ndarray, k: int):
    """The k shortest paths from node 0 to node 1 in distinct homotopy classes: Dijkstra on the states
    (node, winding angles around ``refs``), a state per node and class, each node settled in at most
    k classes.  Two paths with the same ends are homotopic exactly when their winding angles around
    every obstacle agree (they differ by whole turns otherwise), so the rounded angles name the class.
    A path whose angle around some obstacle exceeds a full turn loops around it and is not followed.
    Returns [(length, node list)], shortest first."""
    ang = np.arctan2(nodes[:, None, 1] - refs[None, :, 1], nodes[:, None, 0] - refs[None, :, 0])  # (V, m)
    nbrs = [np.flatnonzero(np.isfinite(W[u])) for u in range(len(nodes))]
    # Per node, once (a node is expanded in up to k classes): its edges' lengths and the angles they
    # turn around each obstacle; the simple-path filter one mask of the path's nodes.  A class is its
    # winding angles rounded to 1e-6 rad (m of them: arena_1 has 68 obstacles), keyed by their bytes
    # (with -0.0 made 0.0, bytes are equal exactly when the floats are) and named by a small integer
    # once, so that a state's key hashes two integers.  The same arithmetic on the same values and
    # the same classes as before, so the same paths, lengths and order (``tests/world/test_routes.py``
    # against the code this replaced).
    edges = {}
    on_path = np.zeros(len(nodes), dtype=bool)
    row = 8 * len(refs)  # bytes of a class's key
    classes = {np.zeros(len(refs)).tobytes(): 0}  # a class's key -> its number
    heap = [(0.0, 0, 0, 0, np.zeros(len(refs)), (0,))]  # cost, tie-break, node, class number, angles, path
    pushed = 1
    settled = {}  # node -> {class number: cost}
    found = []
    two_pi = 2 * np.pi
    while heap and len(found) < k:
        cost, _, u, key, wind, path = heapq.heappop(heap)
        done = settled.setdefault(u, {})
        if key in done or len(done) >= k:
            continue
        done[key] = cost
        if u == 1:
            found.append((cost, list(path)))
            continue
        if u not in edges:
            v = nbrs[u]
            edges[u] = (v, W[u, v], (ang[v] - ang[u] + np.pi) % two_pi - np.pi)  # (deg,), (deg,), (deg, m)
        v, w_u, inc = edges[u]
        on = list(path)
        on_path[on] = True
        keep = ~on_path[v]  # simple paths
        on_path[on] = False
        if not keep.all():
            v, w_u, inc = v[keep], w_u[keep], inc[keep]
        if v.size == 0:
            continue
        w_all = wind + inc
        loose = (np.abs(w_all) <= two_pi).all(axis=1)  # a path that loops around an obstacle is no route
        if not loose.all():
            v, w_u, w_all = v[loose], w_u[loose], w_all[loose]
        # the classes' keys: the rounded angles of all neighbours at once (+ 0.0: -0.0 becomes 0.0)
        keys = (w_all.round(6) + 0.0).tobytes()
        for i, (vi, w_new, c) in enumerate(zip(v.tolist(), w_all, (cost + w_u).tolist())):
            key_new = keys[i * row:(i + 1) * row]
            number = classes.get(key_new)
            if number is None:
                number = classes[key_new] = len(classes)
            elif number in settled.get(vi, ()):
                continue
            heapq.heappush(heap, (c, pushed, vi, number, w_new, path + (vi,)))
            pushed += 1
    return found


def winding_angles(points: np.ndarray, refs: np.ndarray, times=None, velocities=None) -> np.ndarray:
    """Total signed angle (rad) the polyline ``points`` (n, 2) turns around each point of ``refs`` (m, 2).

    With ``times`` (n,) and ``velocities`` (m, 2), the points are where a trajectory is at those
    times and each ref moves at its velocity from where it is at t = 0: the angle is then the one
    the trajectory turns around the moving point (its class in space-time: a trajectory that
    passes ahead of a moving obstacle and one that passes behind it turn opposite ways).
    ``velocities`` may instead be a function of the times (n,) giving the refs' displacements
    (n, m, 2) (``space_time_refs``: obstacles that follow tracks).
    """
    if times is None:
        centres = refs[None]
    elif callable(velocities):
        centres = refs[None] + velocities(np.asarray(times, float))
    else:
        centres = refs[None] + np.asarray(times, float)[:, None, None] * velocities[None]
    rel = points[:, None, :] - centres
    ang = np.arctan2(rel[..., 1], rel[..., 0])
    step = np.diff(ang, axis=0)
    return np.sum((step + np.pi) % (2 * np.pi) - np.pi, axis=0)


def homotopy_refs(scene) -> np.ndarray:
    """One interior point (m, 2) per fixed obstacle of a scene: ``winding_angles`` around them tell
    two paths with the same ends apart (the same class exactly when every angle agrees)."""
    refs = np.array([_interior_point(ob) for ob in scene.obstacles if not ob.moving]).reshape(-1, 2)
    return refs


def space_time_refs(scene) -> tuple:
    """One interior point (m, 2) per obstacle of a scene, fixed or moving, where it is at t = 0, and
    how the points move: the obstacles' velocities (m, 2), or, where an obstacle follows a track, a
    function of times (n,) giving the displacements (n, m, 2).  ``winding_angles`` with times around
    them tell two trajectories with the same ends and the same travel time apart (the same class
    exactly when every angle agrees)."""
    refs = np.array([_interior_point(ob) for ob in scene.obstacles]).reshape(-1, 2)
    velocities = np.array([np.asarray(ob.velocity, float) for ob in scene.obstacles]).reshape(-1, 2)
    if not any(ob.track is not None for ob in scene.obstacles):
        return refs, velocities
    obstacles = tuple(scene.obstacles)

    def displacements(times):  # where each ref is at the times, less where it was (a turning one turns)
        return np.stack([ob.place(r, times) - r for ob, r in zip(obstacles, refs)], axis=1).reshape(len(times), -1, 2)
    return refs, displacements


def find_routes(scene, k: int = 4) -> tuple:
    """Up to k shortest routes start -> goal in distinct homotopy classes (``Route``), shortest first.

    Empty when the inflated map leaves no way from the start to the goal.  Moving obstacles are not
    part of the map; the goal is taken at t = 0.
    """
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise ValueError(f"find_routes: k must be a positive integer, got {plain(k)}")
    key = (id(scene.obstacles), tuple(scene.start), tuple(scene.goal), tuple(scene.workspace),
           float(scene.robot.radius))
    hit = _CACHE.get(key)
    # the scenario reader (``auto_segments``), the sampling and the refinement's route starts ask in
    # turn, with k = 4, 4 and (routes + starts) 3 or 4: a search for more routes answers one for fewer
    # (``_class_search``: its first k are the k-search's), so the map's graphs are built once (the
    # 100 m warehouse's pair 1: 6.0 s of CPU for the second search, pair 2: 2.6 s)
    if hit is not None and hit[0] is scene.obstacles and hit[1] >= k:
        return hit[2][:int(k)]
    routes = _find_routes(scene, int(k))
    _CACHE.pop(key, None)
    if len(_CACHE) >= 8:
        _CACHE.pop(next(iter(_CACHE)))
    _CACHE[key] = (scene.obstacles, int(k), routes)
    return routes


#: ``find_routes``' answers: (the scene's obstacles, the k searched for, the routes) by the scene's ends.
_CACHE: dict = {}


def _find_routes(scene, k: int) -> tuple:
    routes = _routes_of_graph(scene, k, route_graph(scene))
    if not routes and len(_map_graph(scene, [ob for ob in scene.obstacles if not ob.moving])[0]) > MAX_NODES - 2:
        routes = _routes_of_graph(scene, k, route_graph(scene, guide=True))  # the nodes along the grid guide
    return routes


def _routes_of_graph(scene, k: int, graph) -> tuple:
    nodes, W = graph
    fixed = [ob for ob in scene.obstacles if not ob.moving]
    refs = np.array([_interior_point(ob) for ob in fixed]).reshape(-1, 2)
    routes = []
    for length, path in _class_search(nodes, W, refs, int(k)):
        pts = nodes[path]
        routes.append(Route(points=pts, length=length, winding=winding_angles(pts, refs)))
    return tuple(routes)


#: ``auto_segments`` bounds: the paper's four segments at least, at most this many.
MAX_AUTO_SEGMENTS = 10


def auto_segments(scene, k: int = 4) -> int:
    """Segments a scene's path needs (``path.segments = "auto"``): two more than the bends (turns of
    more than ``BEND_ANGLE``) of its shortest route (so that each bend has a control point of its
    own and the path a free point after the start and before the goal), between 4 and
    ``MAX_AUTO_SEGMENTS``."""
    routes = find_routes(scene, k) if scene.obstacles else ()
    bends = routes[0].bends if routes else 0
    return int(min(max(4, bends + 2), MAX_AUTO_SEGMENTS))


def route_time_bound(scene) -> dict | None:
    """The time a trajectory needs at least along the scene's shortest route, for the run's own
    optimality gap on its fastest trajectory (``summary.json["route_bound"]``); None where the goal
    moves or no route reaches it.

    The route is ``find_routes``' shortest (the straight line when no fixed obstacle is in the
    scene); the time is its rest-to-rest time at the straight-line limits (``straight_line_limits``:
    v_max and a_max, or the wheels' if less), bang-coast-bang, ignoring the jerk limit, the turns and
    the moving obstacles -- each of which can only make a trajectory slower.  The route keeps
    R (1 + INFLATION / 2) from the obstacles and bends at corners offset by R (1 + INFLATION), so it
    is a little longer than the shortest way with clearance R (by at most about INFLATION R per bend):
    the bound is a lower bound up to that.  Returns {"route_length" (m), "bends", "time" (s),
    "v_top", "a_top"}.
    """
    from wmr_pymoo.world.scene import rest_to_rest_time, straight_line_limits

    if np.any(scene.goal_velocity):
        return None
    fixed = [ob for ob in scene.obstacles if not ob.moving]
    if fixed:
        found = find_routes(scene)
        if not found:
            return None
        length, bends = float(found[0].length), int(found[0].bends)
    else:
        length, bends = float(np.linalg.norm(scene.goal - scene.start)), 0
    v_top, a_top = straight_line_limits(scene)
    return {"route_length": length, "bends": bends, "time": float(rest_to_rest_time(length, v_top, a_top)),
            "v_top": float(v_top), "a_top": float(a_top)}
