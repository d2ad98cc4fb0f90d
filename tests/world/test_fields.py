"""The distance field of an occupancy grid against the exact distance to its cells (world/fields.py)."""
import numpy as np
import pytest

from wmr_pymoo.world.fields import (LATTICE_BUDGET, MARGIN_CELLS, PAD, CellDistance, DistanceField,
                                    _bspline_weights_bound, exact_centre_distances, field_margin,
                                    field_subdivision)
from wmr_pymoo.world.maps import OccupancyGrid


def random_grid(seed=0, shape=(40, 50), res=0.05, origin=(0.3, -0.2, 0.0), density=0.04):
    rng = np.random.default_rng(seed)
    occ = rng.random(shape) < density
    occ[10:12, 5:40] = True  # a wall
    occ[25:35, 30:33] = True
    return OccupancyGrid(occupied=occ, unknown=np.zeros_like(occ), resolution=res, origin=origin, name="m")


def brute_signed_distance(grid, points):
    """Independent reference: the exact signed distance from points to the union of the occupied
    squares, by brute force over every occupied square (outside: the least point-to-square distance;
    inside: minus the least distance to a free square)."""
    occ = grid.occupied[::-1]
    res = grid.resolution
    x0, y0, yaw = grid.origin
    c, s = np.cos(yaw), np.sin(yaw)
    d = points - np.array([x0, y0])
    q = np.column_stack([c * d[:, 0] + s * d[:, 1], -s * d[:, 0] + c * d[:, 1]])

    def to_squares(cells):
        i, j = np.nonzero(cells)
        cx, cy = (j + 0.5) * res, (i + 0.5) * res
        dx = np.maximum(np.abs(q[:, None, 0] - cx) - res / 2, 0.0)
        dy = np.maximum(np.abs(q[:, None, 1] - cy) - res / 2, 0.0)
        return np.hypot(dx, dy).min(axis=1)
    out = to_squares(occ)
    inside = out == 0.0
    if inside.any():
        # the free squares, and beyond the map (outside it nothing is occupied for the exact truth)
        rows, cols = occ.shape
        pad = np.pad(~occ, 3, constant_values=True)
        i, j = np.nonzero(pad)
        cx, cy = (j - 3 + 0.5) * res, (i - 3 + 0.5) * res
        qq = q[inside]
        dx = np.maximum(np.abs(qq[:, None, 0] - cx) - res / 2, 0.0)
        dy = np.maximum(np.abs(qq[:, None, 1] - cy) - res / 2, 0.0)
        out[inside] = -np.hypot(dx, dy).min(axis=1)
    return out


def test_the_margin_constant_is_the_b_spline_weights_bound_and_below_the_jensen_bound():
    # sum_k w_k |x - c_k| <= sqrt(sum_k w_k |x - c_k|^2) = sqrt(2/3) (the cubic B-spline's variance 1/3
    # per axis, linear functions reproduced); the maximum over a cell is 0.7794 (computed)
    b = _bspline_weights_bound(101)  # the module's figure is of 401 x 401 places; the maximum is at the middle
    assert b == pytest.approx(MARGIN_CELLS, abs=1e-4)
    assert b < np.sqrt(2.0 / 3.0)


def test_centre_values_are_the_exact_signed_distances():
    grid = random_grid(1, shape=(20, 24))
    occ = grid.occupied[::-1]
    values = exact_centre_distances(occ, grid.resolution)
    i, j = np.meshgrid(np.arange(20), np.arange(24), indexing="ij")
    centres = np.column_stack([(j.ravel() + 0.5) * 0.05, (i.ravel() + 0.5) * 0.05])
    g0 = OccupancyGrid(occupied=grid.occupied, unknown=grid.unknown, resolution=0.05, origin=(0.0, 0.0, 0.0))
    ref = brute_signed_distance(g0, centres)
    free = ~occ.ravel()
    np.testing.assert_allclose(values.ravel()[free], ref[free], atol=1e-12)
    assert np.all(values.ravel()[~free] < 0)


@pytest.mark.parametrize("yaw", [0.0, 0.4])
def test_field_minus_margin_is_below_the_exact_distance_and_close_to_it(yaw):
    grid = random_grid(2, origin=(0.3, -0.2, yaw))
    f = DistanceField(grid)
    rng = np.random.default_rng(5)
    local = rng.uniform([0.0, 0.0], [50 * 0.05, 40 * 0.05], (3000, 2))
    c, s = np.cos(yaw), np.sin(yaw)
    pts = local @ np.array([[c, s], [-s, c]]) + np.array([0.3, -0.2])
    exact = brute_signed_distance(grid, pts)
    lower = f.lower_bound(pts)
    outside = exact > 0
    # conservative everywhere outside the cells (the margin's derivation), and within 2 margins + a
    # third of a cell of the truth (the under-estimate along ridges) where the map's own cells are
    # nearer than its edge (beyond the edge the field counts occupied padding, the truth nothing)
    assert np.all(lower[outside] <= exact[outside] + 1e-12)
    edge = np.minimum.reduce([local[:, 0], 2.5 - local[:, 0], local[:, 1], 2.0 - local[:, 1]])
    inner = outside & (exact < edge - 0.15)
    assert inner.sum() > 1000
    assert np.max(exact[inner] - lower[inner]) < 2 * f.margin + 0.34 * 0.05
    assert np.all(lower[~outside] <= 1e-12)  # inside a cell the field never says free


@pytest.mark.parametrize("k", [2, 4])
def test_a_subdivided_fields_centres_are_the_exact_distances_to_the_same_cells(k):
    # k x k sub-cells per map cell: the coefficients at the sub-cells' centres are the exact signed
    # distances to the map's own occupied squares (brute force), outside them; the spacing is res / k
    grid = random_grid(4, shape=(12, 15))
    f = DistanceField(grid, k)
    assert f.resolution == pytest.approx(0.05 / k, rel=1e-15) and f.shape == (12 * k, 15 * k)
    h = f.resolution
    i, j = np.meshgrid(np.arange(12 * k), np.arange(15 * k), indexing="ij")
    local = np.column_stack([(j.ravel() + 0.5) * h, (i.ravel() + 0.5) * h])
    pts = local + np.array(grid.origin[:2])  # (yaw 0)
    # the field's set: the map's cells and PAD sub-cells (PAD / k cells) of occupied padding round it
    p = PAD // k
    padded = OccupancyGrid(occupied=np.pad(grid.occupied, p, constant_values=True),
                           unknown=np.pad(grid.unknown, p), resolution=0.05,
                           origin=(grid.origin[0] - p * 0.05, grid.origin[1] - p * 0.05, 0.0))
    ref = brute_signed_distance(padded, pts)
    values = f.coefficients[PAD:-PAD, PAD:-PAD].ravel()
    free = ref > 0
    np.testing.assert_allclose(values[free], ref[free], atol=1e-12)
    assert np.all(values[~free] < 0)


@pytest.mark.parametrize("k", [1, 2, 4])
def test_the_clearance_margin_is_conservative_for_every_threshold_above_it(k):
    # field_margin's derived bound, checked on random points of a random map against the exact
    # distance (brute force): (1) f <= sd + h^2 / (3 sd) where sd > 0, the inequality it rests on;
    # (2) wherever f - M(R) >= c for a threshold c >= R, the exact distance is >= c
    grid = random_grid(2, shape=(30, 36))
    f = DistanceField(grid, k)
    h = f.resolution
    rng = np.random.default_rng(7)
    pts = rng.uniform([0.3, -0.2], [0.3 + 36 * 0.05, -0.2 + 30 * 0.05], (4000, 2))
    exact = brute_signed_distance(grid, pts)
    edge = np.minimum.reduce([pts[:, 0] - 0.3, 0.3 + 1.8 - pts[:, 0], pts[:, 1] + 0.2, 1.3 - pts[:, 1]])
    inner = (exact > 1e-3) & (exact < edge)  # (beyond the map's edge the field counts occupied padding)
    value = f(pts)
    assert inner.sum() > 1000
    assert np.all(value[inner] <= exact[inner] + h * h / (3 * exact[inner]) + 1e-12)
    assert np.all(value[inner] <= exact[inner] + MARGIN_CELLS * h + 1e-12)
    for R in (0.02, 0.06, 0.105, 0.2):
        M = field_margin(h, R)
        assert M <= MARGIN_CELLS * h + 1e-15
        for c in (R, R + 0.01, R + 0.05):
            passed = value - M >= c
            assert np.all(exact[passed] >= c - 1e-12), (k, R, c)
    # at 5 cm cells and the TurtleBot's radius: 7.9 mm (not 39 mm); h^2 / (3 R) where R >= 1.21 h
    assert field_margin(0.05, 0.105) == pytest.approx(0.05 ** 2 / (3 * 0.105), rel=1e-12)
    assert field_margin(0.05, None) == pytest.approx(MARGIN_CELLS * 0.05, rel=1e-12)
    assert field_margin(0.05, 0.01) == pytest.approx(MARGIN_CELLS * 0.05, rel=1e-12)  # a tiny clearance
    assert field_margin(0.05, 0.03) == pytest.approx(1.21 * 0.05 - 0.03, rel=1e-12)  # (between them)


def test_the_lattice_is_the_finest_that_the_budget_allows():
    # (2 (k rows + 2 PAD) + 1) (2 (k cols + 2 PAD) + 1) half-spacing points at most LATTICE_BUDGET:
    # the small flat (130 x 170) gets 4 (1,057 x 1,377), a 300 x 300 map 2, the 400 x 400 arena 1
    # (2 would be 1,617^2 = 2.6 M) and so the 2,000 x 2,000 warehouse (4,017^2: over the budget at any k)
    def points(k, rows, cols):
        return (2 * (k * rows + 2 * PAD) + 1) * (2 * (k * cols + 2 * PAD) + 1)
    for shape, k in (((130, 170), 4), ((300, 300), 2), ((400, 400), 1), ((2000, 2000), 1)):
        assert field_subdivision(shape) == k
        assert k == 1 or points(k, *shape) <= LATTICE_BUDGET
        assert k == 4 or points(2 * k, *shape) > LATTICE_BUDGET
    assert field_subdivision((400, 400), budget=points(4, 400, 400)) == 4


def test_cell_distance_is_exact_where_asked_and_a_lower_bound_elsewhere():
    grid = random_grid(3)
    cells = CellDistance(grid)
    finer = CellDistance(grid, DistanceField(grid, 4))  # the field's lattice finer than the cells
    rng = np.random.default_rng(6)
    pts = rng.uniform([0.3, -0.2], [0.3 + 2.5, -0.2 + 2.0], (2000, 2))
    exact = brute_signed_distance(grid, pts)
    d = cells.signed_distance(pts)
    outside = exact > 0
    np.testing.assert_allclose(d[outside], exact[outside], atol=1e-12)
    assert np.all(d[~outside] < 0)  # the verdict, overlap, is exact
    np.testing.assert_array_equal(finer.signed_distance(pts), d)
    limited = cells.signed_distance(pts, limit=0.1)
    near = outside & (exact < 0.1)
    np.testing.assert_allclose(limited[near], exact[near], atol=1e-12)
    far = outside & (exact >= 0.1)
    assert np.all(limited[far] >= 0.1 - 1e-12) and np.all(limited[far] <= exact[far] + 1e-12)


def taylor_before(f, points):
    """``DistanceField.taylor`` (without ``third``) as it was written before the flat gather (commit
    0f0cb7e): per-axis ``column_stack`` bases, 2-D fancy indexing of the clipped rows and columns,
    ``scipy.ndimage``-free. The reference for the rewrite, which must give the same numbers."""
    p = np.asarray(points, dtype=float).reshape(-1, 2)
    r, c = f.index_coordinates(p)
    ny, nx = f.coefficients.shape
    r, c = np.clip(r, 0.0, ny - 1.0), np.clip(c, 0.0, nx - 1.0)
    r0, c0 = np.floor(r), np.floor(c)
    tr, tc = r - r0, c - c0
    rows = np.clip(r0.astype(np.intp)[:, None] + np.arange(-1, 3), 0, ny - 1)
    cols = np.clip(c0.astype(np.intp)[:, None] + np.arange(-1, 3), 0, nx - 1)
    C = f.coefficients[rows[:, :, None], cols[:, None, :]]

    def basis(t):
        t2, t3, u = t * t, t * t * t, 1.0 - t
        return (np.column_stack([u ** 3, 3 * t3 - 6 * t2 + 4, -3 * t3 + 3 * t2 + 3 * t + 1, t3]) / 6.0,
                np.column_stack([-0.5 * u * u, 1.5 * t2 - 2 * t, -1.5 * t2 + t + 0.5, 0.5 * t2]),
                np.column_stack([u, 3 * t - 2, 1 - 3 * t, t]))
    (bv, dv, hv), (bu, du, hu) = basis(tr), basis(tc)
    res = f.resolution
    Cv = np.matmul(np.stack([bv, dv, hv])[:, :, None, :], C[None])[:, :, 0, :]
    val = np.sum(Cv[0] * bu, axis=1)
    gu, gv = np.sum(Cv[0] * du, axis=1) / res, np.sum(Cv[1] * bu, axis=1) / res
    huu, huv, hvv = (np.sum(Cv[0] * hu, axis=1) / res ** 2, np.sum(Cv[1] * du, axis=1) / res ** 2,
                     np.sum(Cv[2] * bu, axis=1) / res ** 2)
    co, si = f._c, f._s
    return np.column_stack([val - f.margin, co * gu - si * gv, si * gu + co * gv,
                            co * co * huu - 2 * co * si * huv + si * si * hvv,
                            co * si * (huu - hvv) + (co * co - si * si) * huv,
                            si * si * huu + 2 * co * si * huv + co * co * hvv])


@pytest.mark.parametrize("yaw", [0.0, 0.4])
def test_taylor_is_the_computation_it_replaced_and_the_fields_own_values(yaw):
    # points inside, on the cells' lines, and beyond every edge (where both clip to the edge's values)
    grid = random_grid(4, origin=(0.3, -0.2, yaw))
    f = DistanceField(grid)
    rng = np.random.default_rng(7)
    c, s = np.cos(yaw), np.sin(yaw)
    local = np.vstack([rng.uniform([-0.6, -0.6], [3.1, 2.6], (2000, 2)),
                       np.column_stack([np.arange(-8, 60) * 0.05, np.full(68, 1.0)]),  # cell edges
                       [[-5.0, -5.0], [10.0, 10.0], [-5.0, 10.0], [10.0, -5.0]]])  # far beyond the edges
    pts = local @ np.array([[c, s], [-s, c]]) + np.array([0.3, -0.2])
    new, old = f.taylor(pts), taylor_before(f, pts)
    np.testing.assert_array_equal(new, old)  # the same arithmetic: the same bits
    # and scipy's spline's values on the map (beyond the padding scipy's "nearest" extends differently)
    on_map = np.all((local >= 0.0) & (local <= [2.5, 2.0]), axis=1)
    assert on_map.sum() > 800
    np.testing.assert_allclose(new[on_map, 0], f.lower_bound(pts[on_map]), atol=1e-12)
    v3, t3 = f.taylor(pts, third=True)
    np.testing.assert_array_equal(v3, new)
    # the third derivatives: central differences of the second (f_xx, f_xy, f_yy -> xxx, xxy, xyy, yyy)
    e = 1e-6
    inner = pts[on_map][:200]
    _, t3 = f.taylor(inner, third=True)
    dx = (f.taylor(inner + [e, 0.0]) - f.taylor(inner - [e, 0.0])) / (2 * e)
    dy = (f.taylor(inner + [0.0, e]) - f.taylor(inner - [0.0, e])) / (2 * e)
    fd = np.column_stack([dx[:, 3], dx[:, 4], dx[:, 5], dy[:, 5]])
    ok = np.abs(t3 - fd) <= 1e-3 * (1 + np.abs(fd))
    assert ok.mean() > 0.95  # (the cubic's third derivative jumps at the cell lines, where a difference straddles)
