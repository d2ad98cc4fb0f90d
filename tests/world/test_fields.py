"""The distance field of an occupancy grid against the exact distance to its cells (world/fields.py)."""
import numpy as np
import pytest

from wmr_pymoo.world.fields import (MARGIN_CELLS, CellDistance, DistanceField, _bspline_weights_bound,
                                    exact_centre_distances)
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


def test_cell_distance_is_exact_where_asked_and_a_lower_bound_elsewhere():
    grid = random_grid(3)
    cells = CellDistance(grid)
    rng = np.random.default_rng(6)
    pts = rng.uniform([0.3, -0.2], [0.3 + 2.5, -0.2 + 2.0], (2000, 2))
    exact = brute_signed_distance(grid, pts)
    d = cells.signed_distance(pts)
    outside = exact > 0
    np.testing.assert_allclose(d[outside], exact[outside], atol=1e-12)
    assert np.all(d[~outside] < 0)  # the verdict, overlap, is exact
    limited = cells.signed_distance(pts, limit=0.1)
    near = outside & (exact < 0.1)
    np.testing.assert_allclose(limited[near], exact[near], atol=1e-12)
    far = outside & (exact >= 0.1)
    assert np.all(limited[far] >= 0.1 - 1e-12) and np.all(limited[far] <= exact[far] + 1e-12)
