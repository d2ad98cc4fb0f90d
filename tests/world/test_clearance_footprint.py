"""Clearance of the oriented footprint (``world/clearance.py`` with ``footprint``, ``geometry.footprint_*``):
fcl's oriented prism against analytic distances and a brute-force polygon distance."""
import pickle

import numpy as np
import pytest

from wmr_pymoo.world.clearance import ClearanceModel
from wmr_pymoo.world.geometry import (CircleObstacle, PolygonObstacle, footprint_disc_distance,
                                      footprint_polygon_distance, rectangle_vertices)

BOX = rectangle_vertices([0.0, 0.0], [0.6, 0.3])  # 0.6 m long (x forward), 0.3 m wide
WALL = PolygonObstacle("wall", rectangle_vertices([1.0, 0.0], [0.2, 4.0]))  # its face at x = 0.9


def _model(obstacles, footprint=BOX):
    return ClearanceModel(obstacles, float(np.max(np.hypot(*footprint.T))), footprint=footprint)


def test_box_turned_45_degrees_next_to_a_wall_matches_the_analytic_distance():
    # turned by 45 degrees, the box reaches (0.6 + 0.3) / 2 cos 45 deg ahead of its centre: a corner
    reach = 0.45 * np.sqrt(0.5)
    x = np.array([0.0, 0.3, 0.5])
    pts = np.column_stack([x, np.zeros(3)])
    m = _model([WALL])
    d = m.clearance(pts, np.zeros(3), headings=np.full(3, np.pi / 4))[:, 0]  # fcl, one query each
    assert d == pytest.approx(0.9 - x - reach, abs=1e-6)
    # heading 0: the front face, 0.3 m ahead; heading pi/2: the side, 0.15 m
    d0 = m.clearance(pts, np.zeros(3), headings=np.zeros(3))[:, 0]
    d90 = m.clearance(pts, np.zeros(3), headings=np.full(3, np.pi / 2))[:, 0]
    assert d0 == pytest.approx(0.9 - x - 0.3, abs=1e-6) and d90 == pytest.approx(0.9 - x - 0.15, abs=1e-6)


def test_a_corner_in_the_wall_gives_its_depth():
    # the 45-degree corner 2 cm into the wall: the least translation out is 2 cm along the wall's normal
    x = 0.9 - 0.45 * np.sqrt(0.5) + 0.02
    d = _model([WALL]).clearance(np.array([[x, 0.0]]), np.zeros(1), headings=np.array([np.pi / 4]))[0, 0]
    assert d == pytest.approx(-0.02, abs=1e-9)


def _brute_distance(A, B, n=200):
    """Distance between two disjoint polygons from their boundaries sampled n points per edge."""
    def boundary(P):
        f = np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
        return np.concatenate([P[i] + f * (P[(i + 1) % len(P)] - P[i]) for i in range(len(P))])
    a, b = boundary(A), boundary(B)
    return float(np.min(np.linalg.norm(a[:, None] - b[None], axis=-1)))


def test_planar_and_fcl_distances_agree_with_a_brute_force_distance():
    tri = np.array([[0.0, 1.0], [0.5, 1.2], [0.1, 1.6]])
    obstacles = [PolygonObstacle("tri", tri), CircleObstacle("disc", np.array([-1.0, 0.5]), 0.2)]
    m = _model(obstacles)
    rng = np.random.default_rng(3)
    P, th = rng.uniform(-1.2, 1.2, (60, 2)), rng.uniform(-np.pi, np.pi, 60)
    fcl_d = m.clearance(P, np.zeros(60), headings=th)
    planar = np.column_stack([footprint_polygon_distance(BOX, P, th, tri),
                              footprint_disc_distance(BOX, P, th, np.tile([-1.0, 0.5], (60, 1)), 0.2)])
    assert np.abs(fcl_d - planar).max() < 1e-5  # fcl's GJK on the prisms; EPA not used (planar depth on overlap)
    from wmr_pymoo.model.footprint import place
    apart = np.flatnonzero(planar[:, 0] > 0.01)
    assert apart.size > 20
    # the sampled boundaries overestimate by at most half a sample spacing on each polygon
    spacing = lambda V: np.max(np.linalg.norm(np.roll(V, -1, axis=0) - V, axis=1)) / 200
    tol = 0.5 * (spacing(BOX) + spacing(tri))
    for i in apart[:6]:
        brute = _brute_distance(place(BOX, P[i:i + 1], th[i:i + 1])[0], tri)
        assert brute - tol <= planar[i, 0] <= brute + 1e-12


def test_critical_clearance_with_headings_equals_the_brute_force_maximum():
    obstacles = [WALL, CircleObstacle("disc", np.array([0.0, 1.0]), 0.2, np.array([0.1, 0.0]))]
    m = _model(obstacles)
    rng = np.random.default_rng(5)
    P, T = rng.uniform(-0.5, 0.9, (4, 30, 2)), rng.uniform(0.0, 3.0, (4, 30))
    th = rng.uniform(-np.pi, np.pi, (4, 30))
    base, rate = np.full((4, 30), 0.01), np.full((4, 30), 0.05)
    got = m.critical_clearance(P, T, base, rate, None, headings=th)
    d = m.clearance(P.reshape(-1, 2), T.reshape(-1), headings=th.reshape(-1)).reshape(4, 30, 2)
    need = base[..., None] + rate[..., None] * np.array([0.0, 0.1])
    assert got == pytest.approx((need - d).max(axis=1), abs=1e-5)
    # with a floor: the pairs pruned by the footprint's bounds (and the broadphase) never decide
    floored = m.critical_clearance(P, T, base, rate, 0.3, headings=th)
    assert floored == pytest.approx(np.maximum((need - d).max(axis=1), -0.3), abs=1e-5)
    with pytest.raises(ValueError, match="needs the headings"):
        m.critical_clearance(P, T, base, rate, None)


def test_the_model_pickles_with_its_footprint():
    m = pickle.loads(pickle.dumps(_model([WALL])))
    d = m.clearance(np.array([[0.0, 0.0]]), np.zeros(1), headings=np.zeros(1))[0, 0]
    assert d == pytest.approx(0.6, abs=1e-6)  # 0.9 - 0.3
