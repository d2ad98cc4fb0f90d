"""Route starts of the refinement: a way round the obstacles that no other start takes."""
from dataclasses import replace

import numpy as np
import pytest

from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.refine.starts import from_route, rest_to_rest_time, segment_lengths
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


def test_twin_tracks_keep_the_lower_effort_only_when_they_agree_at_two_sweep_times(block_scene, small_refine):
    from types import SimpleNamespace

    from wmr_pymoo.refine.sweep import TWIN_EFFORT

    refiner = _Refiner(WMRProblem(block_scene), small_refine)
    # each on its own way round the box (no two of one class): only the effort rule applies
    refiner.signature = lambda sol: np.array([10.0 * sol.k])  # winding angles 10 rad apart

    def track(efforts, k):
        return SimpleNamespace(efforts=list(efforts), behind=0, last=SimpleNamespace(k=k))

    close = 1.0 + TWIN_EFFORT / 2  # agree to within the tolerance
    a, b = track([1.0, 0.5], 0), track([close, 0.5 * close], 1)
    c = track([1.0 * close, None], 2)  # failed at the last sweep time: no agreement there
    d = track([2.0, 0.5], 3)  # agrees at the last time only
    refiner.drop_redundant([a, b, c, d])
    assert [t.behind for t in (a, b, c, d)] == [0, 2, 0, 0]


def _crossing_disc_refiner(block_scene, small_refine):
    """The block scene with one disc that crosses the straight line x = 1 upwards at T / 2 = 10 s,
    and the straight line's path on two time laws of T = 20 s: one reaches x = 1 at 4 s (ahead of
    the disc), the other at 16 s (behind it)."""
    from wmr_pymoo.model.timelaw import PiecewiseLaw
    from wmr_pymoo.refine.starts import straight_line
    from wmr_pymoo.world.geometry import CircleObstacle

    T = 20.0
    disc = CircleObstacle("disc", np.array([1.0, -1.0]), 0.1, np.array([0.0, 2.0 / T]))
    scene = replace(block_scene, obstacles=(disc,))
    refiner = _Refiner(WMRProblem(scene), replace(small_refine, routes=0))
    line = straight_line(scene, small_refine.factor, T)
    S = line.law.n_spans  # the path's halves are spans 0 .. S/2 - 1 and S/2 .. S - 1 (x = 1 in between)
    laws = {}
    for name, first in (("ahead", 0.2 * T), ("behind", 0.8 * T)):
        h = np.concatenate([np.full(S // 2, first / (S // 2)), np.full(S // 2, (T - first) / (S // 2))])
        laws[name] = PiecewiseLaw(h, PiecewiseLaw.from_durations(h).A)
    return refiner, line.ctrl, laws


def test_the_class_of_a_trajectory_tells_which_side_of_a_moving_obstacle_it_passes(block_scene, small_refine):
    from types import SimpleNamespace

    refiner, ctrl, laws = _crossing_disc_refiner(block_scene, small_refine)
    sig = {k: refiner.signature(SimpleNamespace(ctrl=ctrl, law=law)) for k, law in laws.items()}
    # the disc at (1, -1) + (0, 0.1) t, the path (0, 0) -> (2, 0): relative to the disc the robot goes
    # from (-1, 1) to (1, -1); at 4 s it crosses above the disc (-0.6): clockwise, at 16 s below it (0.6)
    ends = np.arctan2([1.0, -1.0], [-1.0, 1.0])
    assert sig["ahead"][0] == pytest.approx(-np.pi, abs=1e-9) and ends[1] - ends[0] == pytest.approx(-np.pi)
    assert sig["behind"][0] == pytest.approx(np.pi, abs=1e-9)


def test_a_track_shadowed_in_its_own_class_is_dropped_one_of_another_class_is_kept(block_scene, small_refine):
    from types import SimpleNamespace

    refiner, ctrl, laws = _crossing_disc_refiner(block_scene, small_refine)

    def track(efforts, side):
        return SimpleNamespace(efforts=list(efforts), behind=0, last=SimpleNamespace(ctrl=ctrl, law=laws[side]))

    # higher at both of the last two sweep times (by far more than the twins' tolerance)
    best, same, other = track([1.0, 0.5], "ahead"), track([1.3, 0.6], "ahead"), track([1.3, 0.6], "behind")
    refiner.drop_redundant([best, same, other])
    assert [t.behind for t in (best, same, other)] == [0, 2, 0]
    # lower at one of the two: kept, whatever its class
    best, same = track([1.0, 0.5], "ahead"), track([0.9, 0.6], "ahead")
    refiner.drop_redundant([best, same])
    assert [t.behind for t in (best, same)] == [0, 0]


def _arc_lengths_by_quadrature(curve, ctrl, segments):
    """Independent arc lengths of the law's segments: adaptive quadrature of the speed |p'(u)|."""
    from scipy.integrate import quad
    per = curve.n_spans / segments
    speed = lambda u: float(np.linalg.norm(curve.evaluate_at(ctrl, np.array([u]), order=1)[1][0]))
    pieces = lambda s: [(s * per + k, s * per + min(k + 1, per)) for k in range(int(np.ceil(per)))]
    return np.array([sum(quad(speed, a, b, epsabs=1e-10, limit=200)[0] for a, b in pieces(s)) for s in range(segments)])


def test_segment_lengths_agree_with_the_integral_of_the_path_speed(block_scene, small_refine):
    refiner = _Refiner(WMRProblem(block_scene), small_refine)
    curve = refiner.model.curve
    start = from_route(block_scene, curve, find_routes(block_scene, k=1)[0], small_refine.factor, 20.0)
    L = segment_lengths(curve, start.ctrl, block_scene.segments)
    expected = _arc_lengths_by_quadrature(curve, start.ctrl, block_scene.segments)
    # 200 chords per segment: the chord error is O(h^2) relative, well below 1e-4 on these curves
    assert L == pytest.approx(expected, rel=1e-4)


def test_route_starts_cover_every_segment_of_the_law_at_the_same_mean_speed(block_scene, small_refine):
    """The paper's law on equal durations would drive a long segment as many times faster as it is
    longer; the route start's durations are in proportion to its segments' arc lengths."""
    refiner = _Refiner(WMRProblem(block_scene), small_refine)
    curve, S = refiner.model.curve, block_scene.segments
    start = from_route(block_scene, curve, find_routes(block_scene, k=1)[0], small_refine.factor, 20.0)
    L = _arc_lengths_by_quadrature(curve, start.ctrl, S)
    assert L.max() > 1.05 * L.min()  # unevenly spread along the route (9 % here): equal durations fail below
    h = start.law.h.reshape(S, small_refine.factor).sum(axis=1)  # the law's segment durations
    assert h.sum() == pytest.approx(20.0, rel=1e-12)
    assert L / h == pytest.approx(np.full(S, L.sum() / 20.0), rel=1e-4)


def test_tracks_tried_again_after_every_carried_one_failed_keep_their_efforts(block_scene, small_refine):
    # at the sweep time where the one carried track fails, the dropped track that reaches it is carried
    # on again, and both efforts lists gain that sweep time's entry (the twin and class rules compare
    # the last two entries of each list as the same two sweep times)
    from types import SimpleNamespace

    refiner = _Refiner(WMRProblem(block_scene), small_refine)
    carried = SimpleNamespace(efforts=[0.9], behind=0, name="carried")
    dropped = SimpleNamespace(efforts=[None], behind=2, name="dropped")
    results = {"carried": None, "dropped": 0.5}
    refiner.sweep_point = lambda tracks, T, found: [results[t.name] for t in tracks]
    refiner.drop_redundant = lambda tracks: None
    refiner.sweep_step([carried, dropped], 10.0, [])
    assert dropped.behind == 0 and carried.behind == 0
    assert carried.efforts == [0.9, None] and dropped.efforts == [None, 0.5]


def test_a_solve_posed_again_is_answered_without_solving_again(block_scene, small_refine):
    # the NLP is deterministic: the same inputs (kind, origin, warm start, margins, give-up, T to
    # REPEAT_T) give the same result, so the second time the first result is returned, a failure too
    from types import SimpleNamespace

    from wmr_pymoo.refine.sweep import REPEAT_T, _Track

    refiner = _Refiner(WMRProblem(block_scene), small_refine)
    calls = []

    class NLP:
        def solve(self, kind, ctrl, law, T=None, margins=None, warm=None, give_up=None):
            calls.append((kind, T, tuple(margins)))
            return SimpleNamespace(success=T is not None and T > 5.0, gave_up=False, stalled=False, ctrl=ctrl,
                                   law=SimpleNamespace(T=T))

    refiner.nlp = NLP()
    refiner.check = lambda ctrl, law: (np.array([law.T, 1.0 / law.T]), True, np.ones(4), 0.0)
    track = _Track(SimpleNamespace(name="start", ctrl=np.zeros((4, 2)), law=None))
    first = refiner.solve("min_effort", track, T=10.0)
    assert refiner.solve("min_effort", track, T=10.0 + 0.1 * REPEAT_T) is first and len(calls) == 1
    assert refiner.solve("min_effort", track, T=10.0 + 2 * REPEAT_T) is not first and len(calls) == 2
    assert refiner.solve("min_effort", track, T=4.0) is None
    failed, refiner.failed = refiner.failed, None
    assert refiner.solve("min_effort", track, T=4.0) is None and refiner.failed is failed and len(calls) == 3
    track.margins = track.margins + 0.01  # other margins: another solve
    assert refiner.solve("min_effort", track, T=10.0) is not first and len(calls) == 4
    assert refiner.solve("min_time", track) is None and len(calls) == 5  # another kind
    assert refiner.n_solves == 5 and refiner.n_repeats == 2



def _scripted_refiner(block_scene, small_refine, outcomes):
    """A refiner whose ``solve`` answers (kind, T) from ``outcomes`` (a function of kind, T, warm,
    origin: None for a failure, else (T found, effort, converged)), recording every call."""
    from types import SimpleNamespace

    refiner = _Refiner(WMRProblem(block_scene), small_refine)
    calls = []

    def solve(kind, track, T=None, warm=None, origin=None, give_up=None):
        calls.append((kind, T, warm is not None))
        out = outcomes(kind, T, warm, origin)
        if out is None:
            refiner.failed = SimpleNamespace(violation=1.0, law=SimpleNamespace(T=0.0))
            return None
        T_found, effort, converged = out
        sol = SimpleNamespace(ctrl=track.start.ctrl, law=SimpleNamespace(T=T_found), converged=converged)
        return sol, np.array([T_found, effort])

    refiner.solve = solve
    start = SimpleNamespace(name="start", ctrl=np.zeros((4, 2)), law=SimpleNamespace(T=30.0))
    return refiner, start, calls


@pytest.mark.parametrize("converged", [True, False])
def test_a_track_is_walked_down_only_if_its_least_time_did_not_converge(block_scene, small_refine, converged):
    # below a least time that IPOPT converged to, nothing near the track is feasible: walking down the
    # sweep's times from it only fails; one that stopped feasible at the cap may lie above the least
    from wmr_pymoo.refine.sweep import T_SLACK

    def outcomes(kind, T, warm, origin):
        return (20.0, 5.0, converged) if kind == "min_time" else (T, 3.0, True)

    refiner, start, calls = _scripted_refiner(block_scene, small_refine, outcomes)
    found = []
    track = refiner.fastest(start, found)
    assert track.descend is (not converged)
    assert calls == [("min_time", None, False), ("min_effort", 20.0 * (1.0 + T_SLACK), True)]
    assert track.last.law.T == pytest.approx(20.0 * (1.0 + T_SLACK)) and track.effort == 3.0 and len(found) == 1
    assert track.first is track.last  # where a walk down begins, whatever the sweep does to track.last


def test_a_track_whose_least_time_was_never_found_begins_at_its_own_time_and_is_walked(block_scene, small_refine):
    # the minimum-time solve fails from the start and from the fixed-time point: the track begins at
    # the start's own time (30 s here), the least effort there, and is walked down from it
    def outcomes(kind, T, warm, origin):
        return None if kind == "min_time" else (T, 2.0, True)

    refiner, start, calls = _scripted_refiner(block_scene, small_refine, outcomes)
    track = refiner.fastest(start, [])
    assert calls == [("min_time", None, False), ("min_effort", 30.0, False), ("min_time", None, True)]
    assert track.descend and track.last.law.T == 30.0 and track.effort == 2.0
    none, _, _ = _scripted_refiner(block_scene, small_refine, lambda *args: None)
    assert none.fastest(start, []) is None  # nothing solved: no track


@pytest.mark.parametrize("ratios, solves", [
    ((3.0, 3.0, 1.0), [("min_effort", 27.0), ("min_effort", 24.0)]),  # twice above PRUNE_FACTOR: stopped
    ((3.0, 1.0, 3.0), [("min_effort", 27.0), ("min_effort", 24.0), ("min_effort", 21.0), ("min_time", None)]),
])
def test_a_walk_down_stops_once_twice_running_far_above_another_tracks_efforts(block_scene, small_refine, ratios,
                                                                                solves):
    # the walk's efforts against another track's at the same times (the sweep's points): more than
    # PRUNE_FACTOR (2) times those at two times in a row ends the walk, without its least-time solve,
    # as the sweep drops such a track; once only, it walks on to the end and solves for its least time
    from types import SimpleNamespace

    from wmr_pymoo.refine.sweep import _Track

    times = np.array([21.0, 24.0, 27.0])
    other_effort = {27.0: 1.0, 24.0: 2.0, 21.0: 4.0}
    ratio = dict(zip((27.0, 24.0, 21.0), ratios))

    def outcomes(kind, T, warm, origin):
        return None if kind == "min_time" else (T, ratio[T] * other_effort[T], True)

    refiner, start, calls = _scripted_refiner(block_scene, small_refine, outcomes)
    track = _Track(start)
    track.first = SimpleNamespace(law=SimpleNamespace(T=30.0))
    track.last = SimpleNamespace(law=SimpleNamespace(T=60.0))  # where the sweep left it: not where the walk begins
    other = object()
    found = [(T + 1e-9, E, None, None, "other", None, other) for T, E in other_effort.items()]
    refiner.descend(track, times, found)
    assert [(kind, T) for kind, T, _ in calls] == solves
    assert refiner.n_walks_stopped == (len(solves) == 2)
