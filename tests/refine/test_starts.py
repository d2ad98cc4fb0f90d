"""Route starts of the refinement: a way round the obstacles that no other start takes."""
from dataclasses import replace

import numpy as np

from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.refine.starts import from_route
from wmr_pymoo.refine.sweep import _Refiner
from wmr_pymoo.world.routes import find_routes, homotopy_refs, winding_angles


def test_route_starts_take_the_ways_round_that_no_other_start_takes(block_scene, small_refine):
    refiner = _Refiner(WMRProblem(block_scene), replace(small_refine, routes=2))
    curve = refiner.model.curve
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
    added = refiner.route_starts([given], 20.0)
    assert len(added) == 1  # two asked for, one class left
    s = signature(added[0])
    assert np.max(np.abs(s - signature(given))) > np.pi  # another class: some angle differs by over half a turn
    assert np.max(np.abs(s - routes[1].winding)) < np.pi / 2  # the other route's
    assert refiner.route_starts([given, added[0]], 20.0) == []  # every class taken: nothing added
    assert all(s.law.T > 0 and s.law.n_spans == curve.n_spans for s in added)


def test_the_nlp_takes_the_pieces_near_the_starts_paths_in_a_cluttered_scene(block_scene, small_refine):
    from wmr_pymoo.refine.sweep import MAX_NLP_PIECES, NEAR_PIECES
    from wmr_pymoo.world.geometry import PolygonObstacle, rectangle_vertices
    # the block scene plus a row of small boxes 3 m below the start-goal line: far from every start
    far = tuple(PolygonObstacle(f"far {k}", rectangle_vertices([0.1 * k, -3.0], [0.05, 0.05]))
                for k in range(MAX_NLP_PIECES + 4))
    scene = replace(block_scene, obstacles=block_scene.obstacles + far, workspace=(-0.5, 2.5, -3.5, 1.5))
    refiner = _Refiner(WMRProblem(scene), small_refine)
    routes = find_routes(scene, k=1)
    start = from_route(scene, refiner.model.curve, routes[0], small_refine.factor, 20.0)
    kept = refiner.nlp_obstacles([start])
    names = {ob.name for ob in kept}
    # independent: the pieces whose distance to the start's path (dense points) is below the radius
    near = max(NEAR_PIECES * scene.robot.radius, 0.25 * 2.0)
    P = refiner.model.curve.evaluate_at(start.ctrl, np.linspace(0, refiner.model.curve.n_spans, 2000), order=0)[0]
    expected = {ob.name for ob in scene.obstacles if np.min(ob.signed_distance(P)) < near}
    assert names == expected and {"box", "disc"} <= names and not any(n.startswith("far") for n in names)
    # with few pieces every one is kept
    assert len(_Refiner(WMRProblem(block_scene), small_refine).nlp_obstacles([start])) == 2
