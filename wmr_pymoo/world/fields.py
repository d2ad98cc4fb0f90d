"""Signed distance fields of occupancy grids: geometry whose cost does not grow with the map's detail.

A map's occupied cells are the union O of closed squares of side ``res``.  ``DistanceField`` keeps

* ``values`` (rows, cols), m: the EXACT signed distance sd(c) from every cell centre c to O (positive
  outside, minus the distance to the free cells' squares inside), computed once by
  ``scipy.ndimage.distance_transform_edt`` on the lattice of half cells: the nearest point of O to a
  cell centre is a corner or an edge midpoint of some occupied square (the foot of the perpendicular
  onto an edge at a half-integer line has an integer coordinate along it), and those points are the
  half-cell lattice's, so the lattice's EDT is exact there;
* the field f(x) = sum_ij B(u - j) B(v - i) sd(c_ij): the cubic B-spline whose coefficients are those
  values (a quasi-interpolant, ``map_coordinates(order=3, prefilter=False)`` in NumPy, CasADi's
  ``Function.bspline`` in the NLP: C2, exact derivatives).

Margin (derived): the cubic B-spline's weights are >= 0, sum to 1 and reproduce linear functions, and
sd is 1-Lipschitz, so f(x) = sum w_k sd(c_k) <= sd(x) + sum w_k |x - c_k| and the last sum, a fixed
function of x's place in its cell, is at most ``MARGIN_CELLS`` = 0.7794 cells (its maximum, at the
cell's centre offset by half a cell in x and y, computed on a 401 x 401 grid of places; the Jensen
bound sqrt(2/3) = 0.8165 holds too).  Hence sd(x) >= f(x) - ``margin``: a footprint of radius R whose
centre keeps f >= R + margin clears every occupied cell.  For clearances of at least R the margin is
tighter, about h^2 / (3 R) (``field_margin``, which derives it).  Near a flat wall f = sd (linear
functions are reproduced); near a convex corner f over-estimates sd (the margin's job), along a ridge
(the middle of a corridor) f under-estimates it by a third to 0.54 of a lattice cell (conservative).

The lattice (``field_subdivision``): each map cell split into k x k, the finest k of ``SUBDIVISIONS``
that ``LATTICE_BUDGET`` allows (the margin and the ridge's loss are proportional to the spacing).

The grid is padded by ``PAD`` occupied cells: outside the map counts as occupied for the field (more
conservative than the cells); the exact check (``CellDistance``) measures to the true cells only.

``CellDistance`` is the exact signed distance to the occupied squares, for the dense check of every
written trajectory: a lower bound sd(g) - |x - g| from the nearest half-cell lattice point g first
(its EDT, exact), and where the caller needs the value below a limit, the exact point-to-square
distance to every occupied cell whose centre lies within the bound's reach (a KD-tree of the
occupied centres).  Inside an occupied cell the value is a negative upper bound of sd (the verdict,
penetration, is exact).

Plain NumPy and SciPy.
"""
from __future__ import annotations

import copy
import itertools
import math
from dataclasses import dataclass

import numpy as np
from scipy import ndimage

#: Cells of occupied padding round the map (the cubic B-spline reaches two cells).
PAD = 4

#: max over a cell of sum_k w_k(x) |x - c_k| / res for the cubic B-spline weights (see the module
#: docstring): the field's over-estimate of the signed distance, in cells, at most.
MARGIN_CELLS = 0.7794

#: Whether a map's cells enter the search and the refinement as its distance field (True) or as the
#: exact rectangles (fcl pieces, the NLP's convex pieces: the cost grows with the map's detail).
FIELD_DEFAULT = True

#: The field's lattice: a map's cells split into k x k (k in ``SUBDIVISIONS``, the largest whose
#: half-spacing lattice, which the exact distances are computed on, has at most ``LATTICE_BUDGET``
#: points: ``field_subdivision``).  The margin and the ridge's under-estimate are proportional to the
#: lattice's spacing, so a small map gets a finer one: the small flat (130 x 170 cells) k = 4
#: (1.5 M points, 0.13 s of CPU to build), the 400 x 400-cell arena and the 2,000 x 2,000-cell
#: warehouse k = 1 (as before).  The budget is set by the search's cost, not by memory: a finer
#: lattice's larger coefficient array costs cache misses in every evaluation (the arena's field at
#: 80,000 scattered points: 7.5 ms at k = 1, 18.9 ms at k = 2), and at k = 2 the arena's runs took
#: about a quarter more CPU on the loaded machine (at k = 4 also 500 MB of peak against 300 MB).
SUBDIVISIONS = (4, 2, 1)
LATTICE_BUDGET = 2_000_000

#: Whether the search and the NLP use the margin for clearances of at least the robot's radius
#: (``field_margin(h, R)``, ``map_field(grid, R)``) rather than the plain ``MARGIN_CELLS`` h.  Derived
#: and tested, but off: on the arena's 5 cm cells (k = 1) it moved the searches and cost CPU (seed 1
#: beside main: arena_1 34.3 s against 29.0, arena_2 47.5 against 36.0; 12 paired arena_1 queries at
#: 1.24 times main's CPU, median ratio), though its fronts were faster (the arena of seed 2: +2.5, +7.2, +2.2 %
#: over the route bounds against main's +9.2, +32.4, +13.4 %); docs/tried.md.
CLEARANCE_MARGIN = False

#: The place in a cell where the margin's two bounds meet is at s = h / (3 MARGIN_CELLS); the largest
#: value of s + min(MARGIN_CELLS h, h^2 / (3 s)) below it, (MARGIN_CELLS + 1 / (3 MARGIN_CELLS)) h =
#: 1.2071 h, rounded up (``field_margin``).
_PEAK_CELLS = 1.21


def _bspline_weights_bound(n: int = 401) -> float:
    """``MARGIN_CELLS`` recomputed (for the tests): max of sum_k B(u - i) B(v - j) |(u - i, v - j)| over
    an n x n grid of places (u, v) in a cell (odd n: the cell's middle, where the maximum is, included)."""
    def B(t):
        t = np.abs(t)
        return np.where(t < 1, 2 / 3 - t ** 2 + t ** 3 / 2, np.where(t < 2, (2 - t) ** 3 / 6, 0.0))
    u = np.linspace(0.0, 1.0, n)
    U, V = np.meshgrid(u, u, indexing="ij")
    s = sum(B(U - i) * B(V - j) * np.hypot(U - i, V - j) for i in range(-2, 4) for j in range(-2, 4))
    return float(s.max())


def field_subdivision(shape, budget: int = LATTICE_BUDGET) -> int:
    """The field's cells per map cell along each axis for a map of ``shape`` (rows, cols) cells: the
    largest k of ``SUBDIVISIONS`` whose half-spacing lattice of the padded grid, (2 (k rows + 2 PAD) +
    1) (2 (k cols + 2 PAD) + 1) points, is at most ``budget`` (1 if none is)."""
    rows, cols = (int(n) for n in shape)
    for k in SUBDIVISIONS:
        if (2 * (k * rows + 2 * PAD) + 1) * (2 * (k * cols + 2 * PAD) + 1) <= budget:
            return k
    return 1


def field_margin(spacing: float, clearance: float | None = None) -> float:
    """How far above the exact signed distance sd the field f may lie, m, where a caller asks
    sd >= c for some c >= ``clearance`` (m; None: any c): f >= c + margin then implies sd >= c.

    Without ``clearance``: ``MARGIN_CELLS`` spacing (f <= sd + sum_k w_k |x - c_k|, the module
    docstring).  With it, a tighter bound where the point is clear: let p be x's nearest point of the
    occupied set O and s = |x - p| = sd(x) > 0.  Each coefficient sd(c_k) <= |c_k - p| (p is in O),
    and with c_k = x + d_k, |c_k - p| = |s n + d_k| <= s + n.d_k + |d_k|^2 / (2 s) (sqrt(s^2 + a) <=
    s + a / (2 s)); the weights reproduce linear functions (sum w_k d_k = 0) and their second moment
    is sum w_k |d_k|^2 = 2 spacing^2 / 3 everywhere (1/3 per axis: the cubic B-spline's variance), so
    f(x) <= s + spacing^2 / (3 s).  With both bounds, g(s) = s + min(MARGIN_CELLS h, h^2 / (3 s)) (h the
    spacing; s + MARGIN_CELLS h where s <= 0) bounds f; g rises but on (h / (3 MARGIN_CELLS), h / sqrt(3)),
    where it stays below its value 1.2071 h at the first end (``_PEAK_CELLS``).  So if sd(x) < c then
    f(x) < c + max(h^2 / (3 c), 1.21 h - c), and always f(x) <= sd(x) + MARGIN_CELLS h: with M(c) =
    min(MARGIN_CELLS h, max(h^2 / (3 c), 1.21 h - c)), f >= c + M(c) implies sd >= c, and M falls
    with c: M(clearance) serves every c >= clearance.  At the TurtleBot's 0.105 m on 5 cm cells 7.9 mm instead
    of 39 mm; on a lattice of 1.25 cm 0.5 mm."""
    h = float(spacing)
    if clearance is None or not clearance > 0.0:
        return MARGIN_CELLS * h
    c = float(clearance)
    return min(MARGIN_CELLS * h, max(h * h / (3.0 * c), _PEAK_CELLS * h - c))


def exact_centre_distances(occupied: np.ndarray, res: float) -> np.ndarray:
    """Exact signed distance (m) from every cell centre to the union of the occupied closed squares.

    Parameters
    ----------
    occupied : ndarray of bool, shape (rows, cols)
        Row 0 is the LOWEST row (smallest y).
    res : float
        Cell side, m.

    Returns
    -------
    ndarray, shape (rows, cols): > 0 at free centres (distance to the occupied squares), < 0 at
    occupied ones (minus the distance to the free squares); +inf / -inf where the other kind is absent.
    """
    rows, cols = occupied.shape
    fine_occ = np.zeros((2 * rows + 1, 2 * cols + 1), dtype=bool)
    fine_free = np.zeros_like(fine_occ)
    free = ~occupied
    for di in range(3):  # the 3 x 3 half-cell lattice points of each closed square
        for dj in range(3):
            fine_occ[di:di + 2 * rows:2, dj:dj + 2 * cols:2] |= occupied
            fine_free[di:di + 2 * rows:2, dj:dj + 2 * cols:2] |= free
    out = np.empty((rows, cols))
    half = 0.5 * res
    if occupied.any():
        d_out = ndimage.distance_transform_edt(~fine_occ)[1::2, 1::2] * half
    else:
        d_out = np.full((rows, cols), np.inf)
    if free.any():
        d_in = ndimage.distance_transform_edt(~fine_free)[1::2, 1::2] * half
    else:
        d_in = np.full((rows, cols), np.inf)
    out[free] = d_out[free]
    out[occupied] = -d_in[occupied]
    return out


class DistanceField:
    """The cubic B-spline signed distance field of an occupancy grid (see the module docstring).

    Parameters
    ----------
    grid : maps.OccupancyGrid
        Its ``occupied`` cells (row 0 the top of the image), ``resolution`` (m), ``origin`` (x, y, yaw).
    subdivision : int
        The field's lattice splits each map cell into k x k (k >= 1): the same occupied set O (each cell's
        square the union of its k^2 sub-squares), its exact distances at the sub-cells' centres, the
        spacing ``resolution`` = the map's / k (``map_field`` picks k by ``field_subdivision``).

    Attributes
    ----------
    coefficients : ndarray, shape (k rows + 2 PAD, k cols + 2 PAD)
        The B-spline's coefficients, row 0 the lowest: the exact signed distances at the padded
        lattice's cell centres, m.
    resolution : float
        The lattice's spacing, m (the map's cell side / ``subdivision``).
    margin : float
        m: sd(x) >= c wherever field(x) - margin >= c, for every c >= ``clearance`` (``field_margin``;
        ``MARGIN_CELLS`` resolution, for any c, without one).
    """

    def __init__(self, grid, subdivision: int = 1, clearance: float | None = None):
        k = int(subdivision)
        if k < 1:
            raise ValueError(f"DistanceField: expected a subdivision >= 1, got {subdivision!r}")
        self.name = grid.name
        self.cell = float(grid.resolution)
        self.subdivision = k
        self.resolution = self.cell / k
        self.origin = tuple(float(v) for v in grid.origin)
        occ = np.asarray(grid.occupied, dtype=bool)[::-1]  # row 0 the lowest (smallest y)
        if k > 1:
            occ = np.repeat(np.repeat(occ, k, axis=0), k, axis=1)
        padded = np.pad(occ, PAD, constant_values=True)
        values = exact_centre_distances(padded, self.resolution)
        self.coefficients = np.ascontiguousarray(np.clip(values, -1e3, 1e3))
        self.shape = occ.shape
        self.clearance = clearance
        self.margin = field_margin(self.resolution, clearance)
        x, y, yaw = self.origin
        self._c, self._s = math.cos(yaw), math.sin(yaw)
        # for ``taylor``: the coefficients with one edge row and column before and two after (their
        # edge's values), and the flat offsets of a 4 x 4 neighbourhood (rows -1..2, columns -1..2)
        self._edge_padded = np.pad(self.coefficients, ((1, 2), (1, 2)), mode="edge").ravel()
        a = np.arange(-1, 3)
        self._offsets = (a[:, None] * (self.coefficients.shape[1] + 3) + a[None, :]).ravel()

    def for_clearance(self, clearance: float | None) -> "DistanceField":
        """The same field (its arrays shared) with the margin for thresholds of at least ``clearance``
        m (``field_margin``)."""
        out = copy.copy(self)
        out.clearance = clearance
        out.margin = field_margin(self.resolution, clearance)
        return out

    def _index_pairs(self, p: np.ndarray) -> np.ndarray:
        """``index_coordinates`` of points (n, 2) as one array (2, n): rows, then columns."""
        dx, dy = p[:, 0] - self.origin[0], p[:, 1] - self.origin[1]
        out = np.empty((2, len(p)))
        out[0] = (-self._s * dx + self._c * dy) / self.resolution - 0.5 + PAD
        out[1] = (self._c * dx + self._s * dy) / self.resolution - 0.5 + PAD
        return out

    def to_map(self, points: np.ndarray) -> np.ndarray:
        """World points (..., 2) in the map's frame (relative to its origin, unrotated), m."""
        p = np.asarray(points, dtype=float)
        dx, dy = p[..., 0] - self.origin[0], p[..., 1] - self.origin[1]
        return np.stack([self._c * dx + self._s * dy, -self._s * dx + self._c * dy], axis=-1)

    def index_coordinates(self, points: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Fractional (row, col) of world points (..., 2) in ``coefficients`` (a coefficient's centre is
        integral)."""
        p = np.asarray(points, dtype=float)
        rc = self._index_pairs(p.reshape(-1, 2))
        return rc[0].reshape(p.shape[:-1]), rc[1].reshape(p.shape[:-1])

    def __call__(self, points: np.ndarray) -> np.ndarray:
        """The field at world points (..., 2), m: within ``margin`` above the exact signed distance."""
        r, c = self.index_coordinates(points)
        out = ndimage.map_coordinates(self.coefficients, [r.ravel(), c.ravel()], order=3, prefilter=False,
                                      mode="nearest")
        return out.reshape(np.shape(r))

    def taylor(self, points: np.ndarray, third: bool = False):
        """The lower bound (field - margin) and its first and second derivatives in world coordinates
        at points (n, 2): shape (n, 6), columns (f, f_x, f_y, f_xx, f_xy, f_yy), m and 1/m.  The cubic
        B-spline's 4 x 4 coefficients round each point and its basis functions' derivatives, vectorized
        (the NLP's map rows, ``refine.nlp``, evaluate it once per IPOPT iterate: 60-80 us for 104
        points, against 200-330 us for the same arithmetic written with per-axis ``column_stack`` and
        2-D fancy indexing, which ``tests/world/test_fields.py`` keeps as the reference).  With
        ``third`` also the third derivatives (n, 4): (f_xxx, f_xxy, f_xyy, f_yyy), for the Jacobian of
        these values."""
        p = np.asarray(points, dtype=float).reshape(-1, 2)
        n = len(p)
        ny, nx = self.coefficients.shape
        rc = self._index_pairs(p)  # (2, n): rows, then columns
        np.clip(rc, 0.0, np.array([[ny - 1.0], [nx - 1.0]]), out=rc)
        f0 = np.floor(rc)
        t = rc - f0
        # the 4 x 4 coefficients round each point: one flat gather from the edge-padded copy (an index
        # clipped to the grid reads the edge's value, as clipping each row and column index would)
        base = (f0[0].astype(np.intp) + 1) * (nx + 3) + (f0[1].astype(np.intp) + 1)
        C = self._edge_padded.take(base[:, None] + self._offsets).reshape(n, 4, 4)
        b, d, h = _basis(t.ravel())
        bv, dv, hv, bu, du, hu = b[:n], d[:n], h[:n], b[n:], d[n:], h[n:]
        res = self.resolution
        # the rows' weights first (value, first, second derivative along v), then the columns'
        Cv = np.matmul(np.stack([bv, dv, hv])[:, :, None, :], C[None])[:, :, 0, :]  # (3, n, 4)
        S = np.sum(Cv[[0, 0, 1, 0, 1, 2]] * np.stack([bu, du, bu, hu, du, bu]), axis=2)  # (6, n)
        S[1:3] /= res  # the gradient along the map's x (columns) and y, then the Hessian's u u, u v, v v
        S[3:] /= res ** 2
        out = np.empty((n, 6))
        out[:, 0] = S[0] - self.margin
        if self._s == 0.0 and self._c == 1.0:  # an unrotated map: the map's frame is the world's
            out[:, 1:] = S[1:].T
            return (out, self._third(p, C, bv, dv, hv, bu, du, hu)) if third else out
        val, gu, gv, huu, huv, hvv = S
        co, si = self._c, self._s  # (u, v) = R (p - o), R = [[co, si], [-si, co]]: grad_p = R^T grad_q
        out[:, 1] = co * gu - si * gv
        out[:, 2] = si * gu + co * gv
        out[:, 3] = co * co * huu - 2 * co * si * huv + si * si * hvv
        out[:, 4] = co * si * (huu - hvv) + (co * co - si * si) * huv
        out[:, 5] = si * si * huu + 2 * co * si * huv + co * co * hvv
        return (out, self._third(p, C, bv, dv, hv, bu, du, hu)) if third else out

    def _third(self, p, C, bv, dv, hv, bu, du, hu) -> np.ndarray:
        """``taylor``'s third derivatives (n, 4) from its coefficients and bases."""
        res, co, si = self.resolution, self._c, self._s
        tv, tu = _basis3(len(p)), _basis3(len(p))
        Fq = np.empty((len(p), 2, 2, 2))  # third derivatives in the map frame, index 0: u, 1: v
        uuu = np.einsum("ni,nij,nj->n", bv, C, tu)
        uuv = np.einsum("ni,nij,nj->n", dv, C, hu)
        uvv = np.einsum("ni,nij,nj->n", hv, C, du)
        vvv = np.einsum("ni,nij,nj->n", tv, C, bu)
        for (a, b, c_), v in {(0, 0, 0): uuu, (0, 0, 1): uuv, (0, 1, 1): uvv, (1, 1, 1): vvv}.items():
            for idx in {(a, b, c_), (a, c_, b), (b, a, c_), (b, c_, a), (c_, a, b), (c_, b, a)}:
                Fq[(slice(None),) + idx] = v / res ** 3
        R = np.array([[co, si], [-si, co]])
        Fp = np.einsum("nijk,ia,jb,kc->nabc", Fq, R, R, R)
        return np.column_stack([Fp[:, 0, 0, 0], Fp[:, 0, 0, 1], Fp[:, 0, 1, 1], Fp[:, 1, 1, 1]])

    def lower_bound(self, points: np.ndarray) -> np.ndarray:
        """A lower bound of the exact signed distance at world points (..., 2): field - margin, m."""
        return self(points) - self.margin

    def knots(self) -> tuple[np.ndarray, np.ndarray]:
        """The B-spline's knots in the map frame (x, then y), m: coefficient k of an axis is the
        basis function on [t_k, t_{k+4}], centred on its cell centre (k - PAD + 1/2) res."""
        res = self.resolution
        ny, nx = self.coefficients.shape
        kx = (np.arange(nx + 4) - PAD - 1.5) * res
        ky = (np.arange(ny + 4) - PAD - 1.5) * res
        return kx, ky


def _basis(t: np.ndarray) -> tuple:
    """The uniform cubic B-spline's four basis functions on a cell at fractional places t (n,), and
    their first and second derivatives: three arrays (n, 4), coefficients at offsets -1, 0, 1, 2."""
    t2, t3, u = t * t, t * t * t, 1.0 - t
    b, d, h = np.empty((len(t), 4)), np.empty((len(t), 4)), np.empty((len(t), 4))
    b[:, 0], b[:, 1], b[:, 2], b[:, 3] = u ** 3, 3 * t3 - 6 * t2 + 4, -3 * t3 + 3 * t2 + 3 * t + 1, t3
    b /= 6.0
    d[:, 0], d[:, 1], d[:, 2], d[:, 3] = -0.5 * u * u, 1.5 * t2 - 2 * t, -1.5 * t2 + t + 0.5, 0.5 * t2
    h[:, 0], h[:, 1], h[:, 2], h[:, 3] = u, 3 * t - 2, 1 - 3 * t, t
    return b, d, h


def _basis3(n: int) -> np.ndarray:
    """The cubic B-spline's basis functions' third derivatives (constant on a cell), shape (n, 4)."""
    return np.tile([-1.0, 3.0, -3.0, 1.0], (n, 1))


@dataclass(frozen=True)
class _Cells:
    centres: np.ndarray  # (n, 2) world
    tree: object


class CellDistance:
    """Exact signed distance from points to a grid's occupied squares (the dense check's truth).

    Parameters
    ----------
    grid : maps.OccupancyGrid
    field : DistanceField, optional
        The grid's field (its exact centre values give the first bound); made if not given.
    """

    def __init__(self, grid, field: DistanceField | None = None):
        from scipy.spatial import cKDTree
        self.field = DistanceField(grid) if field is None else field
        occ = np.asarray(grid.occupied, dtype=bool)[::-1]
        self.occupied = occ
        self.resolution = float(grid.resolution)  # the map's cells (the field's lattice may be finer)
        res = self.resolution
        i, j = np.nonzero(occ)
        local = np.column_stack([(j + 0.5) * res, (i + 0.5) * res])
        x, y, yaw = self.field.origin
        c, s = math.cos(yaw), math.sin(yaw)
        world = local @ np.array([[c, s], [-s, c]]) + np.array([x, y])
        self._local = local
        self._tree = cKDTree(local) if len(local) else None

    def _exact_outside(self, q: np.ndarray, reach: np.ndarray) -> np.ndarray:
        """Exact distance (map frame points q (K, 2)) to the occupied squares whose centres are within
        ``reach`` (K,) of q; inf where none is."""
        out = np.full(len(q), np.inf)
        if self._tree is None or len(q) == 0:
            return out
        h = 0.5 * self.resolution
        lists = self._tree.query_ball_point(q, reach, return_sorted=False)
        counts = np.fromiter(map(len, lists), dtype=np.intp, count=len(lists))
        if counts.sum() == 0:
            return out
        pt = np.repeat(np.arange(len(q)), counts)
        idx = np.fromiter(itertools.chain.from_iterable(lists), dtype=np.intp, count=int(counts.sum()))
        dx = np.maximum(np.abs(q[pt, 0] - self._local[idx, 0]) - h, 0.0)
        dy = np.maximum(np.abs(q[pt, 1] - self._local[idx, 1]) - h, 0.0)
        d = np.hypot(dx, dy)
        np.minimum.at(out, pt, d)
        return out

    def _nearest_lattice(self, points: np.ndarray) -> tuple:
        """Map coordinates q (N, 2) of world points (..., 2), the exact signed distance dg (N,) at the
        nearest half-cell lattice point g (bilinear is exact at lattice points; the centre values are
        the coefficients at integer index coordinates), and |q - g| (N,), m: dg -+ |q - g| bound the
        exact distance at q (distance is 1-Lipschitz)."""
        q = self.field.to_map(np.asarray(points, dtype=float).reshape(-1, 2))
        res = self.resolution
        r = q[:, 1] / res - 0.5 + PAD
        c = q[:, 0] / res - 0.5 + PAD
        rg, cg = np.round(2 * r) / 2, np.round(2 * c) / 2
        return q, self._lattice_values(rg, cg), np.hypot(r - rg, c - cg) * res

    def signed_distance(self, points: np.ndarray, limit: float | None = None) -> np.ndarray:
        """Signed distance (m) from world points (..., 2) to the occupied squares: exact outside them
        where it is below ``limit`` (None: everywhere); where it is not, a lower bound >= ``limit``.
        Inside an occupied square, a negative upper bound (the verdict, overlap, is exact)."""
        shape = np.shape(points)[:-1]
        q, dg, gap = self._nearest_lattice(points)
        res = self.resolution
        lower = dg - gap
        out = lower.copy()
        rows, cols = self.occupied.shape
        ci, cj = np.floor(q[:, 1] / res).astype(np.intp), np.floor(q[:, 0] / res).astype(np.intp)
        inside_map = (ci >= 0) & (ci < rows) & (cj >= 0) & (cj < cols)
        in_cell = np.zeros(len(q), dtype=bool)
        in_cell[inside_map] = self.occupied[ci[inside_map], cj[inside_map]]
        todo = ~in_cell if limit is None else (~in_cell) & (lower < limit)
        k = np.flatnonzero(todo)
        if k.size:
            upper = np.maximum(dg[k] + gap[k], 0.0)
            exact = self._exact_outside(q[k], upper + res)
            out[k] = exact
        inner = np.flatnonzero(in_cell)
        if inner.size:
            out[inner] = np.minimum(dg[inner] + gap[inner], -1e-12)
        return out.reshape(shape)

    def below(self, points: np.ndarray, level: float) -> np.ndarray:
        """Whether the exact signed distance at world points (..., 2) is below ``level`` (m), exactly:
        decided by the lattice bounds sd(g) -+ |x - g| where they do, by the exact distance elsewhere."""
        shape = np.shape(points)[:-1]
        _, dg, gap = self._nearest_lattice(points)
        out = dg + gap < level  # certainly below (the upper bound is)
        unsure = np.flatnonzero(~out & (dg - gap < level))
        if unsure.size:
            pts = np.asarray(points, dtype=float).reshape(-1, 2)[unsure]
            out[unsure] = self.signed_distance(pts, level) < level
        return out.reshape(shape)

    def _lattice_values(self, rg: np.ndarray, cg: np.ndarray) -> np.ndarray:
        """Exact signed distance of the padded grid at half-cell lattice points (index coordinates
        multiple of 1/2): at a centre its value; elsewhere recomputed from the centre values would not be
        exact, so the lattice EDT is kept (``_fine``)."""
        fine = self._fine()
        a = np.clip(np.round(2 * rg + 1).astype(np.intp), 0, fine.shape[0] - 1)
        b = np.clip(np.round(2 * cg + 1).astype(np.intp), 0, fine.shape[1] - 1)
        return fine[a, b]

    def _fine(self) -> np.ndarray:
        """The exact signed distance at every half-cell lattice point of the padded grid, m (padding
        counted free here: the truth is the map's cells), computed once."""
        if getattr(self, "_fine_values", None) is None:
            occ = np.pad(self.occupied, PAD, constant_values=False)
            rows, cols = occ.shape
            fine_occ = np.zeros((2 * rows + 1, 2 * cols + 1), dtype=bool)
            for di in range(3):
                for dj in range(3):
                    fine_occ[di:di + 2 * rows:2, dj:dj + 2 * cols:2] |= occ
            half = 0.5 * self.resolution
            if fine_occ.any():
                d = ndimage.distance_transform_edt(~fine_occ) * half
            else:
                d = np.full(fine_occ.shape, 1e3)
            # lattice points on or inside the occupied squares: 0 (a lower bound of the depth's negative)
            self._fine_values = np.minimum(d, 1e3)
        return self._fine_values


_FIELDS: dict = {}  # id(grid) -> (grid, DistanceField, CellDistance or None): one field per loaded map


def map_field(grid, clearance: float | None = None) -> DistanceField:
    """The ``DistanceField`` of an occupancy grid on the lattice ``field_subdivision`` picks, made once
    per grid object (cached), with the margin for thresholds of at least ``clearance`` m (the robot's
    radius: every clearance the search and the NLP ask of a map is at least that; None: any) where
    ``CLEARANCE_MARGIN`` is on, else the plain margin ``MARGIN_CELLS`` h."""
    entry = _FIELDS.get(id(grid))
    if entry is None or entry[0] is not grid:
        if len(_FIELDS) >= 8:
            _FIELDS.pop(next(iter(_FIELDS)))
        entry = [grid, DistanceField(grid, field_subdivision(np.shape(grid.occupied))), None, {}]
        _FIELDS[id(grid)] = entry
    if clearance is None or not CLEARANCE_MARGIN:
        return entry[1]
    views = entry[3]
    if clearance not in views:
        views[clearance] = entry[1].for_clearance(clearance)
    return views[clearance]


def map_cells(grid) -> CellDistance:
    """The exact ``CellDistance`` of an occupancy grid, made once per grid object (cached)."""
    map_field(grid)
    entry = _FIELDS[id(grid)]
    if entry[2] is None:
        entry[2] = CellDistance(grid, entry[1])
    return entry[2]


def covered(scene, grid) -> list:
    """Indices of the scene's obstacles made from ``grid``'s cells (``maps.map_obstacles`` names them
    ``"<map>[k]"``)."""
    prefix = f"{grid.name}["
    return [k for k, ob in enumerate(scene.obstacles) if ob.name.startswith(prefix) and not np.any(ob.velocity)]


def split_obstacles(scene, use_fields: bool | None = None) -> tuple:
    """(the obstacles not made from a map, the maps that enter as fields) of a scene; with
    ``use_fields`` False (or no maps), (all obstacles, ())."""
    use = FIELD_DEFAULT if use_fields is None else bool(use_fields)
    maps = tuple(getattr(scene, "maps", ()) or ())
    if not use or not maps:
        return tuple(scene.obstacles), ()
    taken = set()
    for grid in maps:
        taken.update(covered(scene, grid))
    return tuple(ob for k, ob in enumerate(scene.obstacles) if k not in taken), maps


class FieldObstacle:
    """A map as one fixed obstacle whose ``signed_distance`` is the exact distance to its occupied cells
    below ``limit`` (m) and a lower bound >= ``limit`` above it (``CellDistance``): for code that asks
    obstacles for distances and compares them with at most ``limit`` (``routes``), without the map's
    outlines (whose exact distance costs one term per edge of thousands).

    ``centroid`` and ``bounding_radius`` cover the whole map (it is near everything)."""

    kind = "map"

    def __init__(self, grid, limit: float):
        self.name = grid.name
        self.cells = map_cells(grid)
        self.limit = float(limit)
        field = self.cells.field
        rows, cols = field.shape
        res = field.resolution
        hx, hy = 0.5 * cols * res, 0.5 * rows * res
        x, y, yaw = field.origin
        c, s = math.cos(yaw), math.sin(yaw)
        self.centroid = np.array([x + c * hx - s * hy, y + s * hx + c * hy])
        self.bounding_radius = float(np.hypot(hx, hy)) + 2 * res
        self.velocity = np.zeros(2)
        self.moving, self.turning, self.track, self.max_speed = False, False, None, 0.0

    def signed_distance(self, points: np.ndarray) -> np.ndarray:
        return self.cells.signed_distance(points, self.limit)

    def below(self, points: np.ndarray, level: float) -> np.ndarray:
        """Whether the exact distance to the cells is below ``level`` (``CellDistance.below``)."""
        return self.cells.below(points, level)


def distance_obstacles(scene, obstacles, limit: float, use_fields: bool | None = None) -> list:
    """``obstacles`` (some of the scene's) for distance queries compared with at most ``limit`` (m):
    those made from a map replaced by one ``FieldObstacle`` per map."""
    others, maps = split_obstacles(scene, use_fields)
    if not maps:
        return list(obstacles)
    keep = {id(ob) for ob in others}
    return [ob for ob in obstacles if id(ob) in keep] + [FieldObstacle(g, limit) for g in maps]
