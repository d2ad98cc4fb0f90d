"""python-fcl clearance against analytic disc-box and disc-disc distances, penetration included."""
import numpy as np
import pytest

from wmr_pymoo.world.clearance import ClearanceModel
from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices

R = 0.1  # robot radius


def box_model(angle=0.0, velocity=(0.0, 0.0)):
    # a 0.4 x 0.2 box centred at the origin
    ob = PolygonObstacle("box", rectangle_vertices([0, 0], [0.4, 0.2], angle), np.array(velocity, float))
    return ClearanceModel([ob], R)


@pytest.mark.parametrize("p,expected", [
    ((0.5, 0.0), 0.5 - 0.2 - R),                    # right of the box: gap 0.3 - R
    ((0.0, 0.3), 0.3 - 0.1 - R),                    # above: touching (0)
    ((0.5, 0.4), np.hypot(0.3, 0.3) - R),           # diagonal to the corner (0.2, 0.1)
    ((0.15, 0.0), -(0.2 - 0.15) - R),               # inside, 0.05 from the right face: depth 0.05 + R
    ((0.0, 0.0), -0.1 - R),                         # centre: 0.1 from the long faces
])
def test_disc_box_distance(p, expected):
    d = box_model().clearance(np.array([p]), np.array([0.0]))[0, 0]
    assert d == pytest.approx(expected, abs=1e-6)


def test_rotated_box_matches_rotated_points():
    # rotating the box by 30 deg and the query point with it leaves the distance unchanged
    a = np.radians(30)
    rot = np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])
    pts = np.array([[0.5, 0.0], [0.5, 0.4], [0.15, 0.0], [-0.3, -0.05]])
    d0 = box_model().clearance(pts, np.zeros(4))[:, 0]
    d1 = box_model(30.0).clearance(pts @ rot.T, np.zeros(4))[:, 0]
    np.testing.assert_allclose(d1, d0, atol=1e-6)


@pytest.mark.parametrize("p,expected", [((1.0, 0.0), 1.0 - 0.3 - R), ((0.2, 0.0), 0.2 - 0.3 - R),
                                        ((0.0, 0.0), -0.3 - R)])
def test_disc_disc_distance(p, expected):
    m = ClearanceModel([CircleObstacle("c", np.zeros(2), 0.3)], R)
    assert m.clearance(np.array([p]), np.zeros(1))[0, 0] == pytest.approx(expected, abs=1e-6)


def test_moving_obstacle_at_given_times():
    # disc of radius 0.1 starting at the origin moving at (0.5, 0) m/s; robot fixed at (1, 0)
    m = ClearanceModel([CircleObstacle("c", np.zeros(2), 0.1, np.array([0.5, 0.0]))], R)
    t = np.array([0.0, 1.0, 2.0, 3.0])
    d = m.clearance(np.tile([1.0, 0.0], (4, 1)), t)[:, 0]
    centre = 0.5 * t
    np.testing.assert_allclose(d, np.abs(1.0 - centre) - 0.1 - R, atol=1e-6)


def test_general_convex_polygon_through_trimesh_prism():
    tri = PolygonObstacle("tri", np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    m = ClearanceModel([tri], R)
    pts = np.array([[2.0, 0.0], [0.5, 0.5 + 0.3 / np.sqrt(2) * np.sqrt(2)], [0.2, 0.2]])
    d = m.clearance(pts, np.zeros(3))[:, 0]
    expected = tri.signed_distance(pts) - R  # exact planar formula
    np.testing.assert_allclose(d, expected, atol=5e-4)  # fcl's GJK on Convex: ~2e-4 m
    assert d[2] < -R  # inside: penetration deeper than the footprint


def brute_force(m, pts, t, base, rate, floor=None, worst=False):
    """max over samples of (required - fcl clearance) per (trajectory, obstacle), one fcl query per
    sample and obstacle (``ClearanceModel.clearance``), then the floor and the worst obstacle."""
    speed = m.obstacle_speeds
    out = np.array([np.max(base[i][:, None] + rate[i][:, None] * speed - m.clearance(pts[i], t[i]), axis=0)
                    for i in range(len(pts))])
    if worst:
        out = out.max(axis=1, keepdims=True)
    return out if floor is None else np.maximum(out, -floor)


def mixed_obstacles():
    return [PolygonObstacle("b", rectangle_vertices([0.5, 0.5], [0.3, 0.2], 20.0), np.array([0.05, 0.0])),
            CircleObstacle("c", np.array([1.2, 0.3]), 0.15, np.array([0.0, -0.02])),
            PolygonObstacle("fixed box", rectangle_vertices([1.0, 1.1], [0.4, 0.3], -35.0)),
            CircleObstacle("fixed disc", np.array([0.3, 1.2]), 0.2)]


@pytest.mark.parametrize("floor", [None, 0.05, 0.0])
@pytest.mark.parametrize("worst", [False, True])
def test_critical_clearance_equals_brute_force(floor, worst):
    rng = np.random.default_rng(0)
    m = ClearanceModel(mixed_obstacles(), R)
    pts = rng.uniform(0, 1.5, (6, 40, 2))
    pts[3:] = rng.uniform(1.6, 1.7, (3, 40, 2))  # three trajectories clear of every obstacle
    t = np.tile(np.linspace(0, 10, 40), (6, 1))
    base, rate = rng.uniform(0, 0.01, (6, 40)), rng.uniform(0, 0.5, (6, 40))
    fast = m.critical_clearance(pts, t, base, rate, floor, worst=worst)
    brute = brute_force(m, pts, t, base, rate, floor, worst)
    assert fast.shape == (6, 1 if worst else 4)
    # contacts: the planar depth, where fcl's EPA agrees to ~1e-6 m; elsewhere fcl's own value
    np.testing.assert_allclose(fast, brute, atol=2e-6, rtol=0)
    assert np.any(fast > 0) and np.any(fast <= 0)  # violated and satisfied pairs both exercised
    if floor is not None:
        assert fast.min() >= -floor and np.any(fast == -floor)


def test_contact_depth_is_the_exact_planar_depth():
    # robot centre 0.05 inside the right face of the 0.4 x 0.2 box: clearance -(0.05 + R)
    m = box_model()
    pts = np.array([[[0.15, 0.0], [0.5, 0.0]]])
    short = m.critical_clearance(pts, np.zeros((1, 2)), np.zeros((1, 2)), np.zeros((1, 2)), 0.1)
    assert short[0, 0] == pytest.approx(0.05 + R, abs=1e-12)


def test_separated_pairs_take_fcl_distance():
    # an fcl-specific value: a general convex polygon (fcl.Convex, GJK) differs from the planar
    # distance by ~1e-4 m, and critical_clearance must return fcl's, not the planar one
    tri = PolygonObstacle("tri", np.array([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]))
    m = ClearanceModel([tri], R)
    p = np.array([[[0.9, 0.6]]])
    fcl_d = m.clearance(p[0], np.zeros(1))[0, 0]
    short = m.critical_clearance(p, np.zeros((1, 1)), np.zeros((1, 1)), np.zeros((1, 1)), None)
    assert short[0, 0] == -fcl_d


def test_pickling_rebuilds_fcl_objects():
    import pickle
    m = box_model()
    m2 = pickle.loads(pickle.dumps(m))
    p = np.array([[0.5, 0.0]])
    assert m2.clearance(p, np.zeros(1))[0, 0] == pytest.approx(0.5 - 0.2 - R)


@pytest.mark.parametrize("floor", [None, 0.05])
@pytest.mark.parametrize("worst", [False, True])
def test_many_obstacle_clearance_equals_brute_force_fcl(floor, worst):
    """The grid broadphase behind the speed figures keeps G exact: equal to per-sample fcl."""
    from wmr_pymoo.world.clearance import GRID_MIN_OBSTACLES

    rng = np.random.default_rng(7)
    obs = []
    for k in range(120):  # fixed (> GRID_MIN_OBSTACLES: the grid index) and moving; boxes, discs, triangles
        c, v = rng.uniform(0, 3, 2), (rng.uniform(-0.05, 0.05, 2) if k % 3 == 0 else np.zeros(2))
        if k % 5 == 4:
            obs.append(PolygonObstacle(f"tri{k}", c + np.array([[0.0, 0.0], [0.2, 0.0], [0.0, 0.15]]), v))
        elif k % 2:
            obs.append(CircleObstacle(f"d{k}", c, rng.uniform(0.05, 0.2), v))
        else:
            obs.append(PolygonObstacle(f"r{k}", rectangle_vertices(c, rng.uniform(0.1, 0.4, 2), rng.uniform(0, 90)), v))
    m = ClearanceModel(obs, 0.1)
    assert m._grid is not None and len(m._static) >= GRID_MIN_OBSTACLES
    pts = rng.uniform(-0.5, 3.5, (5, 30, 2))
    t = np.tile(np.linspace(0, 5, 30), (5, 1))
    # required clearances spread over several grid levels, one far beyond the last (dense fallback)
    base = rng.uniform(0, 0.02, (5, 30)) * 10.0 ** rng.integers(0, 3, (5, 30))
    base[0, 0] = 50.0
    rate = rng.uniform(0, 0.2, (5, 30))
    fast = m.critical_clearance(pts, t, base, rate, floor, worst=worst)
    brute = brute_force(m, pts, t, base, rate, floor, worst)
    # triangles are fcl.Convex (GJK, ~2e-4 m): the deciding sample is chosen by the planar distance
    np.testing.assert_allclose(fast, brute, atol=5e-4, rtol=0)
    boxes_discs = [k for k, o in enumerate(obs) if not o.name.startswith("tri")]
    if not worst:
        np.testing.assert_allclose(fast[:, boxes_discs], brute[:, boxes_discs], atol=2e-6, rtol=0)


@pytest.mark.parametrize("n_extra", [0, 60])
def test_min_clearance_equals_the_minimum_over_fcl(n_extra):
    rng = np.random.default_rng(3)
    obs = mixed_obstacles() + [CircleObstacle(f"e{k}", rng.uniform(0, 3, 2), 0.05) for k in range(n_extra)]
    m = ClearanceModel(obs, R)
    pts = np.vstack([rng.uniform(-0.5, 2.0, (200, 2)), [[40.0, -30.0]]])  # one point far from everything
    t = rng.uniform(0, 10, len(pts))
    fast = m.min_clearance(pts, t, reach=0.05)  # small first reach: most points need several rounds
    ref = m.clearance(pts, t).min(axis=1)
    np.testing.assert_allclose(fast, ref, atol=2e-6, rtol=0)
    assert np.any(fast < 0) and fast[-1] > 30.0
    assert np.all(np.isinf(ClearanceModel([], R).min_clearance(pts, t)))


def test_unfloored_evaluation_in_chunks_equals_one_piece(monkeypatch):
    rng = np.random.default_rng(5)
    m = ClearanceModel(mixed_obstacles(), R)
    pts, t = rng.uniform(0, 1.5, (7, 20, 2)), np.tile(np.linspace(0, 10, 20), (7, 1))
    base, rate = rng.uniform(0, 0.01, (7, 20)), rng.uniform(0, 0.5, (7, 20))
    whole = m.critical_clearance(pts, t, base, rate, None)
    monkeypatch.setattr("wmr_pymoo.world.clearance.MAX_PAIRS", 2 * 20 * 4)  # chunks of two trajectories
    np.testing.assert_array_equal(m.critical_clearance(pts, t, base, rate, None), whole)
    np.testing.assert_array_equal(m.critical_clearance(pts, t, base, rate, None, worst=True),
                                  whole.max(axis=1, keepdims=True))
