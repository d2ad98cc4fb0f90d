"""python-fcl clearance against analytic disc-box and disc-disc distances, penetration included."""
import numpy as np
import pytest

from wmr_pymoo.collision import ClearanceModel
from wmr_pymoo.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices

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


def test_critical_clearance_equals_brute_force():
    rng = np.random.default_rng(0)
    obs = [PolygonObstacle("b", rectangle_vertices([0.5, 0.5], [0.3, 0.2], 20.0), np.array([0.05, 0.0])),
           CircleObstacle("c", np.array([1.2, 0.3]), 0.15, np.array([0.0, -0.02]))]
    m = ClearanceModel(obs, R)
    pts = rng.uniform(0, 1.5, (6, 40, 2))
    t = np.tile(np.linspace(0, 10, 40), (6, 1))
    margin = rng.uniform(0, 0.01, (6, 40, 2))
    fast = m.critical_clearance(pts, t, margin)
    brute = np.array([np.max(margin[i] - m.clearance(pts[i], t[i]), axis=0) for i in range(6)])
    np.testing.assert_allclose(fast, brute, atol=1e-9)


def test_pickling_rebuilds_fcl_objects():
    import pickle
    m = box_model()
    m2 = pickle.loads(pickle.dumps(m))
    p = np.array([[0.5, 0.0]])
    assert m2.clearance(p, np.zeros(1))[0, 0] == pytest.approx(0.5 - 0.2 - R)
