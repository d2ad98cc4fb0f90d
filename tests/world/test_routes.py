"""Routes through the inflated map: distinct homotopy classes, lengths by hand, every edge free."""
import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices
from wmr_pymoo.world.routes import INFLATION, auto_segments, find_routes, winding_angles
from wmr_pymoo.world.scene import Scene

R = RobotParams().radius
DELTA = R * (1 + INFLATION)  # the inflation of the map


def scene_with(*obstacles, start=(-2.0, 0.3), goal=(2.0, 0.0), workspace=(-3.0, 3.0, -3.0, 3.0)):
    return Scene(name="t", robot=RobotParams(), limits=Limits(0.3, 0.2, 0.5), workspace=workspace,
                 start=np.array(start), goal=np.array(goal), obstacles=tuple(obstacles))


def route_clearance(scene, route, step=1e-3):
    """Smallest footprint-centre distance to the obstacles along the polyline, sampled every step."""
    pts = []
    for a, b in zip(route.points[:-1], route.points[1:]):
        n = int(np.ceil(np.linalg.norm(b - a) / step)) + 1
        pts.append(a + np.linspace(0, 1, n)[:, None] * (b - a))
    pts = np.vstack(pts)
    return min(float(ob.signed_distance(pts).min()) for ob in scene.obstacles)


def test_one_square_gives_two_routes_left_and_right_with_lengths_by_hand():
    scene = scene_with(PolygonObstacle("square", rectangle_vertices([0.0, 0.0], [1.0, 1.0])))
    routes = find_routes(scene, 4)
    assert len(routes) == 2  # one square: above or below it, nothing else is simple and distinct
    # by hand: the inflated square's corners (+-a, +-a), a = 0.5 + delta; start (-2, 0.3), goal (2, 0)
    a = 0.5 + DELTA
    above = np.hypot(2 - a, a - 0.3) + 2 * a + np.hypot(2 - a, a)
    below = np.hypot(2 - a, a + 0.3) + 2 * a + np.hypot(2 - a, a)
    assert routes[0].length == pytest.approx(above, rel=1e-12)  # the start is above the axis: shorter
    assert routes[1].length == pytest.approx(below, rel=1e-12)
    np.testing.assert_allclose(routes[0].points[1:-1], [[-a, a], [a, a]], atol=1e-12)
    np.testing.assert_allclose(routes[1].points[1:-1], [[-a, -a], [a, -a]], atol=1e-12)
    # their winding angles around the square's centre differ by one full turn
    assert abs(routes[0].winding[0] - routes[1].winding[0]) == pytest.approx(2 * np.pi, abs=1e-9)


def test_no_obstacle_is_one_straight_route_and_a_closed_wall_none():
    free = scene_with()
    (route,) = find_routes(free, 3)
    assert route.length == pytest.approx(np.hypot(4.0, 0.3)) and route.corners == 0
    wall = scene_with(PolygonObstacle("wall", rectangle_vertices([0.0, 0.0], [0.2, 6.2])))
    assert find_routes(wall, 3) == ()


def test_every_route_keeps_the_footprint_clear_and_classes_differ():
    # a disc and two boxes: several classes; the footprint clears every obstacle along every route
    scene = scene_with(CircleObstacle("disc", np.array([0.0, 0.0]), 0.4),
                       PolygonObstacle("box", rectangle_vertices([1.2, 1.0], [0.5, 1.2], 20.0)),
                       PolygonObstacle("low", rectangle_vertices([-1.0, -1.2], [0.6, 0.4])))
    routes = find_routes(scene, 5)
    assert len(routes) >= 3
    assert [r.length for r in routes] == sorted(r.length for r in routes)
    for r in routes:
        assert route_clearance(scene, r) >= R - 1e-9  # sampled at R (1.05) every 0.1 R: >= R everywhere
    W = np.array([r.winding for r in routes])
    for i in range(len(routes)):
        for j in range(i):
            assert np.max(np.abs(W[i] - W[j])) > np.pi  # a different homotopy class


def test_winding_angle_of_a_square_loop_is_a_full_turn():
    loop = np.array([[1, 0], [0, 1], [-1, 0], [0, -1], [1, 0]], float)
    assert winding_angles(loop, np.zeros((1, 2)))[0] == pytest.approx(2 * np.pi)
    assert winding_angles(loop, np.array([[5.0, 5.0]]))[0] == pytest.approx(0.0, abs=1e-12)


def test_winding_around_a_moving_point_tells_passing_ahead_from_passing_behind():
    # the robot runs from (-1, 0) to (1, 0) in 1 s; the point crosses its line at x = 0 from (0, -1) to
    # (0, 1).  Relative to the point the trajectory starts at (-1, 1) and ends at (1, -1), opposite
    # directions: it turns by exactly pi one way or the other, clockwise (-pi) when it crosses x = 0
    # while the point is still below (ahead of it: at t = 1/4), counter-clockwise (+pi) after (at t = 1/2^(1/2))
    t = np.linspace(0.0, 1.0, 2001)
    ref, velocity = np.array([[0.0, -1.0]]), np.array([[0.0, 2.0]])
    ahead = np.column_stack([-1.0 + 2.0 * np.sqrt(t), np.zeros_like(t)])
    behind = np.column_stack([-1.0 + 2.0 * t ** 2, np.zeros_like(t)])
    assert winding_angles(ahead, ref, t, velocity)[0] == pytest.approx(-np.pi, abs=1e-9)
    assert winding_angles(behind, ref, t, velocity)[0] == pytest.approx(np.pi, abs=1e-9)
    # a point at rest: the angles of the path alone, whatever the timing
    assert winding_angles(ahead, ref, t, np.zeros((1, 2)))[0] == pytest.approx(winding_angles(ahead, ref)[0], abs=1e-12)


def test_auto_segments_follow_the_bends():
    assert auto_segments(scene_with()) == 4  # straight: the paper's four
    square = scene_with(PolygonObstacle("square", rectangle_vertices([0.0, 0.0], [1.0, 1.0])))
    assert auto_segments(square) == 4  # two bends + 2
    # a slalom of three offset walls: the shortest way bends at both ends of every gap
    walls = [PolygonObstacle(f"w{i}", rectangle_vertices([x, y], [0.1, 4.0]))
             for i, (x, y) in enumerate([(-1.0, 1.2), (0.0, -1.2), (1.0, 1.2)])]
    slalom = scene_with(*walls, start=(-2.0, 0.0), goal=(2.0, 0.0))
    bends = find_routes(slalom, 4)[0].bends
    assert bends >= 4 and auto_segments(slalom) == min(find_routes(slalom, 4)[0].bends + 2, 10)


def test_a_large_map_without_a_route_near_its_diagonal_keeps_the_nodes_along_the_grid_guide(monkeypatch):
    # a wall from the bottom edge to y = 8.5 between start (1, 2) and goal (9, 2), and a row of small
    # squares low along the start-goal line: with room for 30 nodes, the 28 nearest the line are all
    # the squares' (no route over the wall); the guide goes over the wall, so its two top corners stay
    import wmr_pymoo.world.routes as routes

    monkeypatch.setattr(routes, "MAX_NODES", 30)
    monkeypatch.setattr(routes, "GUIDE_NODES", 6)
    squares = [PolygonObstacle(f"s{i}", rectangle_vertices([x, 0.6], [0.2, 0.2]))
               for i, x in enumerate(list(np.linspace(1.5, 4.2, 6)) + list(np.linspace(5.8, 8.5, 6)))]
    wall = PolygonObstacle("wall", rectangle_vertices([5.0, 4.25], [0.2, 8.5]))
    scene = scene_with(wall, *squares, start=(1.0, 2.0), goal=(9.0, 2.0), workspace=(0.0, 10.0, 0.0, 10.0))
    assert len(routes._map_graph(scene, list(scene.obstacles))[0]) > 30  # the reduction is needed
    routes._CACHE.clear()
    route = routes._find_routes(scene, 1)[0]
    # by hand: over the wall's inflated top corners (the mitre of a right angle puts them (delta, delta)
    # off the corner), straight from the start and on to the goal
    a, b = np.array([4.9 - DELTA, 8.5 + DELTA]), np.array([5.1 + DELTA, 8.5 + DELTA])
    by_hand = np.linalg.norm(a - [1.0, 2.0]) + np.linalg.norm(b - a) + np.linalg.norm([9.0, 2.0] - b)
    assert route.length == pytest.approx(by_hand, rel=1e-9)
    assert route_clearance(scene, route) >= R - 1e-9
    nodes, W = routes.route_graph(scene)  # the first graph, the nodes nearest the line: no route
    assert routes._routes_of_graph(scene, 1, (nodes, W)) == ()
    monkeypatch.setattr(routes, "_guide_path", lambda *args: None)  # no guide (a passage too narrow for it)
    assert routes._find_routes(scene, 1) == ()


def test_bad_k_is_refused():
    with pytest.raises(ValueError, match="k must be a positive integer"):
        find_routes(scene_with(), 0)


def class_search_before(nodes, W, refs, k):
    """``routes._class_search`` as written before commit "class search: one rounding per node"
    (np.isin for the simple paths, one np.round and one tuple of NumPy scalars per neighbour):
    the reference of the rewrite, which must find the same paths in the same order."""
    import heapq
    ang = np.arctan2(nodes[:, None, 1] - refs[None, :, 1], nodes[:, None, 0] - refs[None, :, 0])
    nbrs = [np.flatnonzero(np.isfinite(W[u])) for u in range(len(nodes))]
    heap = [(0.0, 0, 0, tuple(np.zeros(len(refs))), np.zeros(len(refs)), (0,))]
    pushed, settled, found = 1, {}, []
    while heap and len(found) < k:
        cost, _, u, key, wind, path = heapq.heappop(heap)
        if (u, key) in settled.setdefault(u, {}) or len(settled[u]) >= k:
            continue
        settled[u][(u, key)] = cost
        if u == 1:
            found.append((cost, list(path)))
            continue
        v = nbrs[u]
        v = v[~np.isin(v, path)]
        if v.size == 0:
            continue
        w_all = wind + (ang[v] - ang[u] + np.pi) % (2 * np.pi) - np.pi
        loose = np.all(np.abs(w_all) <= 2 * np.pi, axis=1)
        for vi, w_new, c in zip(v[loose].tolist(), w_all[loose], (cost + W[u, v])[loose]):
            key_new = tuple(np.round(w_new, 6))
            if (vi, key_new) not in settled.get(vi, {}):
                heapq.heappush(heap, (float(c), pushed, vi, key_new, w_new, path + (vi,)))
                pushed += 1
    return found


@pytest.mark.parametrize("k", [1, 3, 6])
def test_the_class_search_finds_what_the_code_it_replaced_found(k):
    # many small obstacles: many classes, nodes settled in up to k of them
    from wmr_pymoo.world import routes as routes_module
    rng = np.random.default_rng(11)
    obs = [CircleObstacle(f"c{i}", rng.uniform(-2.2, 2.2, 2), 0.15) for i in range(12)]
    obs = [ob for ob in obs if np.linalg.norm(ob.center - [-2.0, 0.3]) > 0.6 and np.linalg.norm(ob.center - [2.0, 0.0]) > 0.6]
    scene = scene_with(*obs, PolygonObstacle("box", rectangle_vertices([0.3, 1.0], [0.5, 0.9], 20.0)))
    nodes, W = routes_module.route_graph(scene)
    refs = routes_module.homotopy_refs(scene)
    new = routes_module._class_search(nodes, W, refs, k)
    old = class_search_before(nodes, W, refs, k)
    assert len(new) == len(old) == k  # enough classes for k routes
    for (c_new, p_new), (c_old, p_old) in zip(new, old):
        assert p_new == p_old and c_new == c_old


def test_a_search_for_more_routes_answers_one_for_fewer_and_builds_no_graph_again(monkeypatch):
    # the scenario reader asks for 4 routes and the refinement for 3 on the same scene: the second
    # answer is the first's first 3, which a search for 3 alone finds too (each checked here against a
    # fresh search); a search for more than was searched searches again
    from wmr_pymoo.world import routes as routes_module
    rng = np.random.default_rng(11)
    obs = [CircleObstacle(f"c{i}", rng.uniform(-2.2, 2.2, 2), 0.15) for i in range(12)]
    obs = [ob for ob in obs if np.linalg.norm(ob.center - [-2.0, 0.3]) > 0.6 and np.linalg.norm(ob.center - [2.0, 0.0]) > 0.6]
    scene = scene_with(*obs, PolygonObstacle("box", rectangle_vertices([0.3, 1.0], [0.5, 0.9], 20.0)))
    fresh = {}
    for k in (1, 3, 5):
        routes_module._CACHE.clear()
        fresh[k] = find_routes(scene, k)
    assert len(fresh[5]) == 5
    calls = []
    search = routes_module._find_routes
    monkeypatch.setattr(routes_module, "_find_routes", lambda sc, k: calls.append(k) or search(sc, k))
    routes_module._CACHE.clear()
    five = find_routes(scene, 5)
    for k in (3, 1):
        fewer = find_routes(scene, k)
        assert fewer == five[:k]  # the cached routes themselves
        assert [r.length for r in fewer] == [r.length for r in fresh[k]]
        assert all(np.array_equal(a.points, b.points) for a, b in zip(fewer, fresh[k]))
    assert calls == [5]
    assert len(find_routes(scene, 6)) == 6 and calls == [5, 6]


def segment_free_every_sample(obstacles, a, b, need, step):
    """``routes._segment_free`` as written before the coarse pass (every sample of every segment near
    an obstacle tested at once): the reference, whose answers the coarse-first test must give."""
    from wmr_pymoo.world.routes import _too_near
    free = np.ones(len(a), dtype=bool)
    d = b - a
    L = np.linalg.norm(d, axis=1)
    for ob in obstacles:
        n = np.maximum(2, np.ceil(L / step).astype(int) + 1)
        rows = np.repeat(np.arange(len(a)), n)
        s = (np.arange(rows.size) - np.repeat(np.cumsum(n) - n, n)) / np.repeat(n - 1, n)
        hit = np.zeros(len(a), dtype=bool)
        np.logical_or.at(hit, rows, _too_near(ob, a[rows] + s[:, None] * d[rows], need))
        free &= ~hit
    return free


def test_the_coarse_first_segment_test_answers_as_every_sample_does():
    # 400 random segments among small squares and discs, from a few mm (two samples) to 6 m long:
    # blocked ones and free ones; and one segment near a tiny disc at a single sample, its middle one
    # (x = 0 of 121 samples 0.016 m apart from x = -0.96 m), which is not one of the coarse ones
    from wmr_pymoo.world import routes as routes_module
    rng = np.random.default_rng(5)
    obs = [PolygonObstacle(f"s{i}", rectangle_vertices(rng.uniform(-2.5, 2.5, 2), [0.2, 0.2])) for i in range(8)]
    obs += [CircleObstacle(f"c{i}", rng.uniform(-2.5, 2.5, 2), 0.1) for i in range(8)]
    a = rng.uniform(-3.0, 3.0, (400, 2))
    b = a + rng.normal(0.0, 2.0, (400, 2)) * rng.choice([1e-3, 1.0], (400, 1))
    need, step = R * (1 + 0.5 * INFLATION), INFLATION * R
    got = routes_module._segment_free(obs, a, b, need, step)
    want = segment_free_every_sample(obs, a, b, need, step)
    np.testing.assert_array_equal(got, want)
    assert 50 < (~want).sum() < 350  # both kinds (99 blocked)
    # the tiny disc: 8 mm from the middle sample, 16.9 mm from its neighbours (0.016 m off, 0.01 m
    # beside the disc's centre, less its 2 mm radius); 60 is not a multiple of the stride
    tiny = CircleObstacle("tiny", np.array([0.0, 1e-2]), 2e-3)
    a, b = np.array([[-0.96, 0.0], [-0.96, 0.05]]), np.array([[0.96, 0.0], [0.96, 0.05]])
    assert step == pytest.approx(0.016) and 60 % routes_module.COARSE_STRIDE != 0
    np.testing.assert_array_equal(segment_free_every_sample([tiny], a, b, 0.012, step), [False, True])
    np.testing.assert_array_equal(routes_module._segment_free([tiny], a, b, 0.012, step), [False, True])


def test_a_winding_angle_rounded_to_minus_zero_is_the_class_of_zero():
    # two ways round no obstacle, above and below the line to a reference point far ahead: their
    # winding angles about it round to 0.0 and -0.0 (checked here), one class, so k = 2 finds one
    # route, as the tuples of floats the class search keyed by before said (-0.0 == 0.0); bytes
    # of the rounded angles without the + 0.0 would make two classes and two routes
    from wmr_pymoo.world import routes as routes_module
    nodes = np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 0.7], [1.0, -0.7]])
    refs = np.array([[10.0, 0.0]])
    wind = [winding_angles(nodes[p], refs)[0] for p in ([0, 2, 1], [0, 3, 1])]
    rounded = np.round(wind, 6)
    assert rounded[0] == rounded[1] == 0.0 and np.signbit(rounded).tolist() == [False, True]
    W = np.full((4, 4), np.inf)
    for a, b in ((0, 2), (2, 1), (0, 3), (3, 1)):
        W[a, b] = W[b, a] = float(np.linalg.norm(nodes[a] - nodes[b]))
    found = routes_module._class_search(nodes, W, refs, 2)
    assert found == class_search_before(nodes, W, refs, 2)
    assert len(found) == 1 and found[0][1] == [0, 2, 1]


def test_segments_checked_coarse_first_get_the_verdicts_of_every_sample_judged_alone():
    # long segments among discs: some blocked at one of the coarse samples (every COARSE_STRIDE-th and
    # the last), some only between them, some free; the verdicts must be those of sampling each
    # segment whole, one segment at a time with the exact signed distance (independent of the
    # vectorized code), so a segment blocked between its coarse samples alone is still blocked
    from wmr_pymoo.world import routes as routes_module
    rng = np.random.default_rng(5)
    # discs of 0.2 m (their 0.25 m reach a chord longer than the coarse samples' 0.32 m spacing)
    # and of 1 cm (a chord of at most 0.12 m: mostly between two coarse samples)
    obs = [CircleObstacle(f"c{i}", rng.uniform(-4.0, 4.0, 2), r) for i, r in enumerate([0.2] * 8 + [0.01] * 30)]
    a, b = rng.uniform(-5.0, 5.0, (300, 2)), rng.uniform(-5.0, 5.0, (300, 2))
    need, step = 0.05, 0.02

    def clear(i, fractions):
        pts = a[i] + fractions[:, None] * (b[i] - a[i])
        return min(float(np.min(ob.signed_distance(pts))) for ob in obs) >= need

    counts = [max(2, int(np.ceil(np.linalg.norm(b[i] - a[i]) / step)) + 1) for i in range(len(a))]
    expected = np.array([clear(i, np.arange(n) / (n - 1)) for i, n in enumerate(counts)])
    got = routes_module._segment_free(obs, a, b, need, step)
    stride = routes_module.COARSE_STRIDE
    between = [i for i in np.flatnonzero(~expected)  # blocked, yet every coarse sample clear
               if clear(i, np.r_[0:counts[i] - 1:stride, counts[i] - 1] / (counts[i] - 1))]
    assert len(between) >= 10 and expected.sum() >= 10 and (~expected).sum() - len(between) >= 10
    assert np.array_equal(got, expected)
