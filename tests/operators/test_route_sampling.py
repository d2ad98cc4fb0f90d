"""RouteSampling: individuals laid along the distinct routes; the aisle of a block of shelves is found."""
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.model.nurbs import NurbsCurveFamily, repeat_segment_weights
from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.operators.routes import RouteSampling, _even_points, route_control_points
from wmr_pymoo.operators.choice import DefaultSampling, make_sampling
from wmr_pymoo.operators.sampling import CorridorSampling
from wmr_pymoo.planner import plan
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.world.geometry import PolygonObstacle, rectangle_vertices
from wmr_pymoo.world.routes import find_routes, winding_angles
from wmr_pymoo.world.scenario import load_scenario
from wmr_pymoo.world.scene import Scene

SQUARE = Scene(name="square", robot=RobotParams(), limits=Limits(0.3, 0.2, 0.5), workspace=(-3.0, 3.0, -3.0, 3.0),
               start=np.array([-2.0, 0.3]), goal=np.array([2.0, 0.0]),
               obstacles=(PolygonObstacle("square", rectangle_vertices([0.0, 0.0], [1.0, 1.0])),),
               duration_bounds=(1.0, 20.0))

SHELVES = Path(__file__).resolve().parents[2] / "benchmarks" / "scenes" / "shelves.toml"
# the aisle between the shelves: |y| < 0.3 at x in [1.5, 2.5]


def _draw(sampling, problem, seed=5, n=40):
    return sampling._do(problem, n, random_state=np.random.default_rng(seed))


@pytest.mark.parametrize("S", [4, 6])
def test_route_control_points_put_the_nurbs_on_the_route(S):
    route = np.array([[-2.0, 0.3], [-0.7, 0.7], [0.7, 0.7], [2.0, 0.0]])
    curve = NurbsCurveFamily(S, repeat_segment_weights(S))
    V = route_control_points(route, curve, steps=30)
    ctrl = np.vstack([route[0], V, route[-1]])
    # the curve passes through its targets on the route, at the Greville abscissae
    knots = np.concatenate([np.zeros(4), np.arange(1, S), np.full(4, S)])
    g = np.array([knots[i + 1:i + 4].mean() for i in range(S + 3)])[1:-1]
    C = curve.evaluate_at(ctrl, g, order=0)[0]
    seg = np.diff(route, axis=0)
    # distance of each curve point to the polyline
    d = [min(np.linalg.norm(p - (a + np.clip((p - a) @ e / (e @ e), 0, 1) * e)) for a, e in zip(route[:-1], seg))
         for p in C]
    assert max(d) < 1e-4  # the fixed-point steps converge linearly: 0.1 mm after 30
    # the two corners are among the targets when there are enough free points
    assert all(np.min(np.linalg.norm(C - c, axis=1)) < 1e-4 for c in route[1:-1])


def _jogged(n_jogs=9, amplitude=1e-3):
    """A 10 m straight route along x with ``n_jogs`` inner corners that turn by about 0.1 degrees (a
    map's route past jagged cells: corners, but no bends)."""
    x = np.linspace(0.0, 10.0, n_jogs + 2)
    y = amplitude * (np.arange(n_jogs + 2) % 2)
    y[-1] = 0.0
    return np.column_stack([x, y])


def test_even_points_lie_at_their_arc_length_fractions_and_on_the_bends():
    # an L: 6 m along x, then 4 m up; the fractions of S = 4 spans' free Greville abscissae
    route = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 4.0]])
    fractions = np.array([1 / 3, 1, 2, 3, 11 / 3]) / 4
    P = _even_points(route, fractions)
    # arc lengths 0.833, 2.5, 5, 7.5, 9.167 m; the bend at 6 m is 1 m from the third point, within half
    # its spacing ((7.5 - 2.5) / 2 = 2.5 m): that point moves onto it, the others stay
    expected = np.array([[10 / 12, 0.0], [2.5, 0.0], [6.0, 0.0], [6.0, 1.5], [6.0, 4 - 10 / 12]])
    np.testing.assert_allclose(P, expected, atol=1e-12)
    # a second bend 0.2 m after the first, closer than half the spacing to it: no point of its own
    twice = np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 0.2], [6.2, 0.2], [6.2, 4.0]])
    Q = _even_points(twice, fractions)
    assert sum(np.min(np.linalg.norm(Q - c, axis=1)) < 1e-12 for c in twice[1:-1]) == 1
    # jogs of 0.1 degree are not bends: the points stay at their fractions (to the jogs' 1 mm)
    np.testing.assert_allclose(_even_points(_jogged(), fractions), np.column_stack([10 * fractions, 0 * fractions]),
                               atol=1.1e-3)


@pytest.mark.parametrize("S", [4, 7])
def test_even_control_points_advance_the_path_evenly_along_a_jagged_straight_route(S):
    # B-splines have linear precision: control points at the Greville abscissae of a straight line
    # reproduce it at a uniform parameter speed, so each of the S spans covers 10 / S m; the corner
    # placement gives the 9 jogs (more than the free points at S = 4) points of their own instead
    curve = NurbsCurveFamily(S, np.ones(S + 3))
    route = _jogged()

    def span_lengths(V):
        ctrl = np.vstack([route[0], V, route[-1]])
        P = curve.evaluate_at(ctrl, np.linspace(0.0, S, 200 * S + 1), order=0)[0]
        return np.add.reduceat(np.linalg.norm(np.diff(P, axis=0), axis=1), np.arange(0, 200 * S, 200))

    even = span_lengths(route_control_points(route, curve, placement="even"))
    np.testing.assert_allclose(even, 10.0 / S, rtol=2e-3)
    if S == 4:
        corners = span_lengths(route_control_points(route, curve))
        assert corners.max() / corners.min() > 1.5  # what the route sampling of a map's route did
        with pytest.raises(ValueError, match="placement"):
            route_control_points(route, curve, placement="jogs")


def test_the_population_is_shared_among_the_routes_by_length_and_follows_their_classes():
    problem = WMRProblem(SQUARE)
    X = _draw(RouteSampling(), problem)
    assert X.shape == (40, problem.n_var)
    assert np.all(X >= problem.xl) and np.all(X <= problem.xu)
    routes = find_routes(SQUARE, 4)
    assert len(routes) == 2
    ctrl, _ = problem.model.decode(X)
    curve = problem.model.curve
    classes = []
    for c in ctrl:
        path = curve.evaluate_at(c, np.linspace(0, curve.n_spans, 400), order=0)[0]
        w = winding_angles(path, np.zeros((1, 2)))[0]
        near = [abs(w - r.winding[0]) < np.pi / 2 for r in routes]
        assert sum(near) == 1  # each individual in the class of one route
        classes.append(near.index(True))
    # shares (L_1 / L_i)^4: 1 : (4.215 / 4.483)^4 = 1 : 0.781, so 40 / 1.781 = 22.46: the first 22 of 40
    share = (routes[0].length / routes[1].length) ** 4
    assert classes.count(0) == int(np.ceil(40 / (1 + share) - 0.5))


def test_without_obstacles_routes_fall_back_to_the_corridor_draw_for_draw():
    empty = WMRProblem(replace(SQUARE, obstacles=()))
    np.testing.assert_array_equal(_draw(RouteSampling(), empty), _draw(CorridorSampling(), empty))


def test_headings_hold_for_route_samples():
    scene = replace(SQUARE, start_heading=np.pi / 2, goal_heading=0.0)
    problem = WMRProblem(scene)
    ctrl, _ = problem.model.decode(_draw(RouteSampling(), problem))
    d0, d1 = ctrl[:, 1] - ctrl[:, 0], ctrl[:, -1] - ctrl[:, -2]
    np.testing.assert_allclose(np.arctan2(d0[:, 1], d0[:, 0]), np.pi / 2, atol=1e-12)
    np.testing.assert_allclose(np.arctan2(d1[:, 1], d1[:, 0]), 0.0, atol=1e-12)


def test_a_new_scene_names_the_route_sampling_and_the_applications_the_corridor():
    assert WMRProblem(SQUARE).default_sampling == "routes"
    np.testing.assert_array_equal(_draw(DefaultSampling(), WMRProblem(SQUARE)), _draw(RouteSampling(), WMRProblem(SQUARE)))
    assert WMRProblem("app1").default_sampling == "corridor"
    assert isinstance(make_sampling("routes"), RouteSampling)
    with pytest.raises(ValueError, match="k must be a positive integer"):
        RouteSampling(k=0)


def _through_aisle(tr) -> bool:
    # the centre at 4,000 times: the positions of tr.sample(n=4000) (the same bits) without its
    # clearance queries, which took three times as long as the positions here
    x, y = tr.derivative(0)(np.linspace(0.0, tr.T, 4000)).T
    inside = (x > 1.5) & (x < 2.5)
    return bool(inside.any() and np.all(np.abs(y[inside]) < 0.3))


@pytest.mark.slow  # three default-budget searches, about 15 s each
def test_runs_find_the_shorter_aisle_through_the_shelves():
    scene = load_scenario(SHELVES)
    assert scene.sampling == "routes" and scene.segments_auto
    routes = find_routes(scene, 4)
    # the shortest route takes the aisle (down 1.08 m and back: 4.32 m), around the top is 5.80 m
    assert _through_aisle_polyline(routes[0].points) and routes[0].length < routes[1].length
    for seed in (1, 2, 3):
        result = plan(scene, seed=seed, refine="none")
        assert result.feasible
        assert all(_through_aisle(tr) for tr in result.trajectories), seed


def _through_aisle_polyline(points) -> bool:
    return bool(np.all(np.abs(points[1:-1, 1]) < 0.3))


def test_the_route_sampling_spreads_the_points_evenly_where_the_route_has_more_corners_than_points(monkeypatch):
    # a route from SQUARE's start to its goal with 9 jogs of 0.1 degree: more corners than the 5 free
    # points, so the points are spread by arc length (placement "even"); the 2-corner route of the
    # square keeps the corner placement (every corner a point of its own)
    import wmr_pymoo.operators.routes as sampling_routes
    from wmr_pymoo.world.routes import Route
    problem = WMRProblem(SQUARE)
    jogged = _jogged() * [0.4, 1.0] + SQUARE.start
    jogged[-1] = SQUARE.goal
    route = Route(points=jogged, length=float(np.sum(np.linalg.norm(np.diff(jogged, axis=0), axis=1))),
                  winding=np.zeros(1))
    assert route.corners == 9 > problem.model.n_free == 5
    for given, placement in (((route,), "even"), (find_routes(SQUARE, 4), "corners")):
        monkeypatch.setattr(sampling_routes, "find_routes", lambda scene, k, given=given: given)
        ctrl, _ = problem.model.decode(_draw(RouteSampling(jitter=0.0), problem))
        want = route_control_points(given[0].points, problem.model.curve, placement=placement)
        np.testing.assert_array_equal(ctrl[0, 1:-1], want)


def test_the_even_spread_is_taken_only_where_it_keeps_every_bend():
    # an L (one 90 degree bend at 6 m of 10 m): the even points at S = 4 put one onto it (within half
    # their spacing); two bends 0.2 m apart cannot both get one; jogs are no bends
    from wmr_pymoo.operators.routes import keeps_bends
    curve = NurbsCurveFamily(4, np.ones(7))
    assert keeps_bends(np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 4.0]]), curve)
    assert not keeps_bends(np.array([[0.0, 0.0], [6.0, 0.0], [6.0, 0.2], [6.2, 0.2], [6.2, 4.0]]), curve)
    assert keeps_bends(_jogged(), curve)
