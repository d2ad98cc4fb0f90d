"""Non-convex polygons and holes: exact signed distances against independent references (shapely's
GEOS distance and containment), convex parts that tile the polygon exactly, refusal of
self-intersecting rings, and the clearance model on such obstacles against brute force."""
import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon

from wmr_pymoo.world.clearance import ClearanceModel
from wmr_pymoo.world.geometry import (CircleObstacle, PolygonObstacle, RegionObstacle, is_convex_ccw,
                                      polygon_area, polygon_signed_distance, rectangle_vertices)
from wmr_pymoo.world.polygons import PolygonError, polygon_obstacle

R = 0.1
# a U-shaped wall as one polygon: 3 x 3 m, 1 m thick arms, the cavity 1 m wide and 2 m deep
U = np.array([[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]], dtype=float)
SQUARE_RING = (np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float), [np.array([[1, 1], [3, 1], [3, 3], [1, 3]], float)])
# a comb (non-convex, many reflex vertices) with a hole in its spine
COMB = (np.array([[0, 0], [5, 0], [5, 3], [4, 3], [4, 1], [3, 1], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]],
                 float), [np.array([[0.2, 0.2], [0.2, 0.6], [4.5, 0.6], [4.5, 0.2]], float)])


def shapely_sd(shell, holes, pts):
    """Independent signed distance: GEOS's distance to the boundary, negative where GEOS says inside."""
    poly = Polygon(shell, holes)
    d = np.array([poly.boundary.distance(Point(p)) for p in pts])
    inside = np.array([poly.contains(Point(p)) for p in pts])
    return np.where(inside, -d, d)


@pytest.mark.parametrize("shell,holes", [(U, []), SQUARE_RING, COMB])
def test_region_signed_distance_equals_geos(shell, holes):
    ob = polygon_obstacle("x", shell, holes)
    assert isinstance(ob, RegionObstacle)
    pts = np.random.default_rng(1).uniform(-1, 6, (3000, 2))
    np.testing.assert_allclose(ob.signed_distance(pts), shapely_sd(shell, holes, pts), atol=1e-12, rtol=0)


def test_u_wall_cavity_is_free():
    # the middle of the cavity (1.5, 2) is 0.5 m from both arms and 1 m above the base
    ob = polygon_obstacle("U", U)
    assert ob.signed_distance(np.array([1.5, 2.0])) == pytest.approx(0.5)
    assert ob.signed_distance(np.array([1.5, 0.5])) == pytest.approx(-0.5)  # in the base, 0.5 from its top


@pytest.mark.parametrize("shell,holes", [(U, []), SQUARE_RING, COMB])
def test_convex_parts_tile_the_polygon_exactly(shell, holes):
    ob = polygon_obstacle("x", shell, holes)
    parts = [Polygon(p) for p in ob.parts]
    assert all(is_convex_ccw(p) for p in ob.parts)
    union = shapely.union_all(parts)
    assert union.symmetric_difference(Polygon(shell, holes)).area < 1e-12  # same set
    assert sum(p.area for p in parts) == pytest.approx(Polygon(shell, holes).area, rel=1e-12)  # no overlap
    # every part's vertices are vertices of the polygon (nothing added)
    verts = {tuple(v) for v in np.vstack([shell, *holes]).tolist()}
    assert all(tuple(v) in verts for p in ob.parts for v in p.tolist())


def test_hertel_mehlhorn_finds_few_parts():
    # the U needs 3 convex parts at least (each arm's reflex corner needs a cut); the ring 4
    assert len(polygon_obstacle("U", U).parts) == 3
    assert len(polygon_obstacle("ring", *SQUARE_RING).parts) == 4


def test_convex_input_stays_a_polygon_obstacle_bit_for_bit():
    for v in (rectangle_vertices([1.0, 2.0], [0.4, 0.3], 27.0), np.array([[0.0, 0.0], [1.0, 0.1], [0.3, 0.8]])):
        ob = polygon_obstacle("c", v)
        assert type(ob) is PolygonObstacle and np.array_equal(ob.vertices, v)
        cw = polygon_obstacle("c", v[::-1])  # clockwise input: reversed back, the same vertices
        assert type(cw) is PolygonObstacle and np.array_equal(cw.vertices, v[::-1][::-1])


def test_region_distance_equals_convex_distance_on_a_convex_region():
    # the same convex polygon as a region (its one part) and as a convex polygon: same distances
    v = np.array([[0.0, 0.0], [2.0, 0.0], [2.5, 1.0], [1.0, 2.0], [-0.5, 1.0]])
    region = RegionObstacle("r", v, (), (v,))
    pts = np.random.default_rng(2).uniform(-1, 3, (2000, 2))
    np.testing.assert_allclose(region.signed_distance(pts), polygon_signed_distance(v, pts), atol=1e-13, rtol=0)


@pytest.mark.parametrize("shell,holes,reason", [
    ([[0, 0], [2, 0], [0, 1], [2, 1]], [], "self-intersect"),  # a bow tie
    (np.c_[np.cos(np.pi / 2 + np.arange(5) * 0.8 * np.pi), np.sin(np.pi / 2 + np.arange(5) * 0.8 * np.pi)], [],
     "self-intersect"),  # the pentagram: convex-looking turns, twice round
    (SQUARE_RING[0], [np.array([[3, 3], [5, 3], [5, 5], [3, 5]], float)], "self-intersect"),
    (SQUARE_RING[0], [np.array([[5, 5], [6, 5], [6, 6], [5, 6]], float)], "hole"),  # hole outside the shell  # hole sticks out
    ([[0, 0], [1, 0], [2, 0]], [], "zero area"),
])
def test_invalid_polygons_are_refused(shell, holes, reason):
    with pytest.raises(PolygonError, match=f"(?i){reason}"):
        polygon_obstacle("bad", shell, holes)


def test_polygon_area_of_parts_sign():
    assert all(polygon_area(p) > 0 for p in polygon_obstacle("x", *COMB).parts)


# -- the clearance model on non-convex obstacles -------------------------------------------------

def region_obstacles():
    return [polygon_obstacle("U", U * 0.5),
            polygon_obstacle("ring", SQUARE_RING[0] * 0.3 + [2.0, 0.0], [SQUARE_RING[1][0] * 0.3 + [2.0, 0.0]],
                             np.array([0.02, 0.01])),
            CircleObstacle("disc", np.array([1.0, 2.2]), 0.2),
            PolygonObstacle("box", rectangle_vertices([2.5, 2.0], [0.4, 0.3], 15.0))]


def test_clearance_of_a_region_is_the_exact_distance_minus_the_radius():
    ob = polygon_obstacle("U", U)
    m = ClearanceModel([ob], R)
    pts = np.random.default_rng(3).uniform(-0.5, 3.5, (300, 2))
    want = shapely_sd(U, [], pts) - R
    got = m.clearance(pts, np.zeros(len(pts)))[:, 0]
    np.testing.assert_allclose(got, want, atol=5e-4, rtol=0)  # fcl's GJK on the convex parts: ~1e-4 m
    deep = want < -R  # robot centre inside: the exact depth of the U, not of one part
    np.testing.assert_allclose(got[deep], want[deep], atol=1e-12, rtol=0)
    np.testing.assert_allclose(m.min_clearance(pts, np.zeros(len(pts))), want, atol=5e-4, rtol=0)


@pytest.mark.parametrize("floor", [None, 0.05])
@pytest.mark.parametrize("worst", [False, True])
def test_critical_clearance_on_regions_equals_brute_force(floor, worst):
    from test_clearance import brute_force
    rng = np.random.default_rng(4)
    m = ClearanceModel(region_obstacles(), R)
    assert m.n_obstacles == 4 and m.n_pieces == 3 + 4 + 1 + 1
    pts = rng.uniform(-0.2, 3.2, (6, 40, 2))
    pts[3:] = rng.uniform(-1.5, -1.3, (3, 40, 2))  # three trajectories clear of every obstacle
    t = np.tile(np.linspace(0, 10, 40), (6, 1))
    base, rate = rng.uniform(0, 0.01, (6, 40)), rng.uniform(0, 0.5, (6, 40))
    fast = m.critical_clearance(pts, t, base, rate, floor, worst=worst)
    brute = brute_force(m, pts, t, base, rate, floor, worst)
    assert fast.shape == (6, 1 if worst else 4)
    np.testing.assert_allclose(fast, brute, atol=2e-6, rtol=0)
    assert np.any(fast > 0) and np.any(fast <= 0)


def test_many_regions_go_through_the_grid_broadphase():
    # 40 small U's (120 pieces, above GRID_MIN_OBSTACLES): the grid lookup gives the dense answer
    from wmr_pymoo.world import clearance
    obs = [polygon_obstacle(f"U{k}", U * 0.1 + [0.5 * (k % 8), 0.5 * (k // 8)]) for k in range(40)]
    m = ClearanceModel(obs, R)
    assert m._grid is not None
    rng = np.random.default_rng(5)
    pts = rng.uniform(0, 4, (5, 60, 2))
    z = np.zeros((5, 60))
    fast = m.critical_clearance(pts, z, z, z, 0.2)
    dense = np.maximum(m.critical_clearance(pts, z, z, z, None), -0.2)
    np.testing.assert_allclose(fast, dense, atol=1e-12, rtol=0)
    assert clearance.GRID_MIN_OBSTACLES <= m.n_pieces


U_SCENE = """start = [1.5, -0.8]
goal = [1.5, 3.8]
[workspace]
x = [-1.5, 4.5]
y = [-1.5, 4.5]
[limits]
v_max = 0.3
a_max = 0.1
j_max = 0.1
[timing]
segment_duration = [1.0, 60.0]
[[obstacles]]
name = "U"
kind = "polygon"
vertices = [[0, 0], [3, 0], [3, 3], [2, 3], [2, 1], [1, 1], [1, 3], [0, 3]]
"""


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])
def test_plan_around_a_u_wall_given_as_one_polygon(tmp_path, seed):
    """From below the U's base to above its open cavity (a trap for a straight path): the search at
    the default settings (the refinement takes minutes here and is left out): every exported
    trajectory passes the dense re-check and keeps the footprint off the U by GEOS's own distance."""
    from wmr_pymoo.planner import plan, verify
    from wmr_pymoo.world.scenario import load_scenario
    (tmp_path / "u.toml").write_text(U_SCENE)
    scene = load_scenario(tmp_path / "u.toml")
    r = plan(scene, seed=seed, refine="none")
    assert r.feasible and r.trajectories
    wall = Polygon(U)
    for traj in r.trajectories:
        assert verify(traj)["feasible"]
        xy = traj.derivative(0)(np.linspace(0.0, traj.T, 2000))  # the centre at 2,000 times
        d = shapely.distance(wall, shapely.points(xy))
        assert d.min() >= scene.robot.radius - 1e-9


def test_the_refinement_nlp_takes_the_convex_parts_one_constraint_each(tmp_path):
    from wmr_pymoo.refine.nlp import TrajectoryNLP
    from wmr_pymoo.world.scenario import load_scenario
    (tmp_path / "u.toml").write_text(U_SCENE)
    scene = load_scenario(tmp_path / "u.toml")
    nlp = TrajectoryNLP(scene, 4, np.ones(7), m=5)
    assert [type(o) for o in nlp.obstacles] == [PolygonObstacle] * 3
    assert [o.name for o in nlp.obstacles] == ["U/0", "U/1", "U/2"]
    for part, piece in zip(scene.obstacles[0].parts, nlp.obstacles):
        assert np.array_equal(piece.vertices, part)


def test_many_regions_at_once_equal_one_at_a_time():
    from wmr_pymoo.world.geometry import edges_signed_distance, ring_edges
    regions = [polygon_obstacle("U", U), polygon_obstacle("ring", *SQUARE_RING), polygon_obstacle("comb", *COMB)]
    rings = [(r.vertices, *r.holes) for r in regions]
    a, b = ring_edges([ring for rs in rings for ring in rs])
    ptr = np.concatenate([[0], np.cumsum([sum(len(x) for x in rs) for rs in rings])])
    rng = np.random.default_rng(6)
    pts, which = rng.uniform(-1, 6, (3000, 2)), rng.integers(0, 3, 3000)
    for max_pairs in (2_000_000, 50):  # one group, and many small groups
        got = edges_signed_distance(a, b, ptr, which, pts, max_pairs=max_pairs)
        want = np.array([regions[w].signed_distance(p) for w, p in zip(which, pts)])
        np.testing.assert_array_equal(got, want)
