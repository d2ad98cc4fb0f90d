"""Route starts of the refinement: a way round the obstacles that no other start takes."""
from dataclasses import replace

import numpy as np
import pytest

from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.refine.starts import from_route, rest_to_rest_time, segment_lengths
from wmr_pymoo.refine.sweep import Sweep
from wmr_pymoo.world.routes import find_routes, homotopy_refs, winding_angles


def test_route_starts_take_the_ways_round_that_no_other_start_takes(block_scene, small_refine):
    sweep = Sweep(WMRProblem(block_scene), replace(small_refine, routes=2))
    curve = sweep.model.curve
    routes = find_routes(block_scene, k=4)
    # below the box, or above box and disc (the 0.2 m gap between them is narrower than the footprint)
    assert len(routes) == 2
    refs = homotopy_refs(block_scene)
    u = np.linspace(0.0, curve.n_spans, 400)

    def signature(start):
        return winding_angles(curve.evaluate_at(start.ctrl, u, order=0)[0], refs)

    given = from_route(block_scene, curve, routes[0], small_refine.factor, 20.0)
    # the fitted NURBS stays in its route's class: the same winding angles to within pi/2
    assert np.max(np.abs(signature(given) - routes[0].winding)) < np.pi / 2
    assert np.allclose(given.ctrl[0], block_scene.start) and np.allclose(given.ctrl[-1], block_scene.goal)
    added = sweep.route_starts([given], 20.0)
    assert len(added) == 1  # two asked for, one class left
    s = signature(added[0])
    assert np.max(np.abs(s - signature(given))) > np.pi  # another class: some angle differs by over half a turn
    assert np.max(np.abs(s - routes[1].winding)) < np.pi / 2  # the other route's
    assert sweep.route_starts([given, added[0]], 20.0) == []  # every class taken: nothing added
    assert all(s.law.T > 0 and s.law.n_spans == curve.n_spans for s in added)
    assert given.route and all(s.route for s in added)  # (re-timed where no least time is found)


def test_the_nlp_takes_the_pieces_near_the_starts_paths_in_a_cluttered_scene(block_scene, small_refine):
    from wmr_pymoo.refine.sweep import MAX_NLP_PIECES, NEAR_PIECES
    from wmr_pymoo.world.geometry import PolygonObstacle, rectangle_vertices
    # the block scene plus a row of small boxes 3 m below the start-goal line: far from every start
    far = tuple(PolygonObstacle(f"far {k}", rectangle_vertices([0.1 * k, -3.0], [0.05, 0.05]))
                for k in range(MAX_NLP_PIECES + 4))
    scene = replace(block_scene, obstacles=block_scene.obstacles + far, workspace=(-0.5, 2.5, -3.5, 1.5))
    sweep = Sweep(WMRProblem(scene), small_refine)
    routes = find_routes(scene, k=1)
    start = from_route(scene, sweep.model.curve, routes[0], small_refine.factor, 20.0)
    kept = sweep.nlp_obstacles([start])
    names = {ob.name for ob in kept}
    # independent: the pieces whose distance to the start's path (dense points) is below the radius
    near = max(NEAR_PIECES * scene.robot.radius, 0.25 * 2.0)
    P = sweep.model.curve.evaluate_at(start.ctrl, np.linspace(0, sweep.model.curve.n_spans, 2000), order=0)[0]
    expected = {ob.name for ob in scene.obstacles if np.min(ob.signed_distance(P)) < near}
    assert names == expected and {"box", "disc"} <= names and not any(n.startswith("far") for n in names)
    # with few pieces every one is kept
    assert len(Sweep(WMRProblem(block_scene), small_refine).nlp_obstacles([start])) == 2


def _double_s(length, v_max, a_max, j_max, T):
    """Integrate the symmetric jerk-limited profile whose duration ``rest_to_rest_time`` gives,
    reconstructed independently: jerk +j, 0, -j on the ramp (plateau where a_max binds), cruise,
    mirrored ramp down; returns the distance covered, the final speed and the peak speed and |a|."""
    from scipy.optimize import brentq

    def ramp_phases(v):
        tj = min(a_max / j_max, np.sqrt(v / j_max))
        return tj, v / (j_max * tj) - tj  # jerk phase, constant-acceleration phase

    def ramp_distance(v):
        tj, ta = ramp_phases(v)
        return v * (2 * tj + ta) / 2

    v_peak = v_max if 2 * ramp_distance(v_max) <= length else brentq(
        lambda v: 2 * ramp_distance(v) - length, 1e-12, v_max)
    tj, ta = ramp_phases(v_peak)
    cruise = (length - 2 * ramp_distance(v_peak)) / v_peak
    phases = [(tj, j_max), (ta, 0.0), (tj, -j_max), (cruise, 0.0), (tj, -j_max), (ta, 0.0), (tj, j_max)]
    assert sum(d for d, _ in phases) == pytest.approx(T, rel=1e-9)
    x = v = a = 0.0
    peak_v = peak_a = 0.0
    n = 20000
    for d, jerk in phases:  # exact piecewise-cubic integration, sub-stepped for the peaks
        dt = d / n
        for _ in range(n):
            x += v * dt + a * dt ** 2 / 2 + jerk * dt ** 3 / 6
            v += a * dt + jerk * dt ** 2 / 2
            a += jerk * dt
            peak_v, peak_a = max(peak_v, v), max(peak_a, abs(a))
    return x, v, peak_v, peak_a


@pytest.mark.parametrize("length, v_max, a_max, j_max", [
    (10.0, 0.13, 0.05, 0.05),   # cruises at v_max, a_max reached (app2's limits)
    (3.0, 0.3, 0.2, 0.5),       # cruises, a_max reached
    (0.05, 1.0, 1.0, 1.0),      # short: neither v_max nor a_max reached
    (0.5, 1.0, 0.3, 1.0),       # a_max reached, v_max not
])
def test_rest_to_rest_time_is_a_double_s_profile_that_covers_the_length(length, v_max, a_max, j_max):
    T = rest_to_rest_time(length, v_max, a_max, j_max)
    x, v, peak_v, peak_a = _double_s(length, v_max, a_max, j_max, T)
    assert x == pytest.approx(length, rel=1e-6) and abs(v) < 1e-9
    assert peak_v <= v_max * (1 + 1e-9) and peak_a <= a_max * (1 + 1e-9)


def test_rest_to_rest_time_of_a_pure_jerk_profile_is_analytic():
    # neither speed nor acceleration binds: +j for tau, -j for tau, mirrored: L = 2 j tau^3, T = 4 tau
    L, j = 1e-3, 2.0
    assert rest_to_rest_time(L, 100.0, 100.0, j) == pytest.approx(4 * (L / (2 * j)) ** (1 / 3), rel=1e-9)
    # long enough to cruise: T = L / v + v / a + a / j
    assert rest_to_rest_time(100.0, 1.0, 0.5, 2.0) == pytest.approx(100.0 + 2.0 + 0.25, rel=1e-12)


def _arc_lengths_by_quadrature(curve, ctrl, segments):
    """Independent arc lengths of the law's segments: adaptive quadrature of the speed |p'(u)|."""
    from scipy.integrate import quad
    per = curve.n_spans / segments
    speed = lambda u: float(np.linalg.norm(curve.evaluate_at(ctrl, np.array([u]), order=1)[1][0]))
    pieces = lambda s: [(s * per + k, s * per + min(k + 1, per)) for k in range(int(np.ceil(per)))]
    return np.array([sum(quad(speed, a, b, epsabs=1e-10, limit=200)[0] for a, b in pieces(s)) for s in range(segments)])


def test_segment_lengths_agree_with_the_integral_of_the_path_speed(block_scene, small_refine):
    sweep = Sweep(WMRProblem(block_scene), small_refine)
    curve = sweep.model.curve
    start = from_route(block_scene, curve, find_routes(block_scene, k=1)[0], small_refine.factor, 20.0)
    L = segment_lengths(curve, start.ctrl, block_scene.segments)
    expected = _arc_lengths_by_quadrature(curve, start.ctrl, block_scene.segments)
    # 200 chords per segment: the chord error is O(h^2) relative, well below 1e-4 on these curves
    assert L == pytest.approx(expected, rel=1e-4)


def test_route_starts_cover_every_segment_of_the_law_at_the_same_mean_speed(block_scene, small_refine):
    """The paper's law on equal durations would drive a long segment as many times faster as it is
    longer; the route start's durations are in proportion to its segments' arc lengths."""
    sweep = Sweep(WMRProblem(block_scene), small_refine)
    curve, S = sweep.model.curve, block_scene.segments
    start = from_route(block_scene, curve, find_routes(block_scene, k=1)[0], small_refine.factor, 20.0)
    L = _arc_lengths_by_quadrature(curve, start.ctrl, S)
    assert L.max() > 1.05 * L.min()  # unevenly spread along the route (9 % here): equal durations fail below
    h = start.law.h.reshape(S, small_refine.factor).sum(axis=1)  # the law's segment durations
    assert h.sum() == pytest.approx(20.0, rel=1e-12)
    assert L / h == pytest.approx(np.full(S, L.sum() / 20.0), rel=1e-4)


def test_route_starts_take_their_own_time_where_the_search_member_is_infeasible(block_scene, small_refine):
    from wmr_pymoo.operators.sampling import encode_paths
    from wmr_pymoo.refine.starts import start_time
    problem = WMRProblem(block_scene)
    sweep = Sweep(problem, replace(small_refine, routes=2))
    routes = find_routes(block_scene, k=4)
    S = block_scene.segments
    # a member on the straight line through the box, 12 s: infeasible (it runs through the box)
    line = block_scene.start + np.linspace(0, 1, S + 3)[1:-1, None] * (block_scene.goal - block_scene.start)
    X = encode_paths(problem.model, line[None], np.full((1, S), 12.0 / S))
    assert np.any(problem.model.evaluate(X).G > 0.0)
    added = [s for s in sweep.starts(X, np.array([[12.0, 1.0]])) if s.name.startswith("route")]
    # the route below the box (the straight line's class is above its centre): timed by its own
    # length, as the straight line is, not by the infeasible member's 12 s times L / chord
    assert len(added) == 1
    route = next(r for r in routes if added[0].name == f"route {r.length:.3g} m")
    assert added[0].law.T == pytest.approx(start_time(block_scene, route.length), rel=1e-12)
    # given the search's fastest feasible time T0 (here 20 s), a route start takes T0 times its length
    # over the start-goal distance (2 m)
    again = Sweep(problem, replace(small_refine, routes=2)).route_starts([], 20.0)
    assert [s.law.T for s in again] == pytest.approx([20.0 * r.length / 2.0 for r in routes], rel=1e-12)
