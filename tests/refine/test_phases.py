"""The sweep's phases (``Sweep``) on scripted solves (its ``solve`` hook) and its space-time classes: no
NLP is solved here."""
from dataclasses import replace
from types import SimpleNamespace

import numpy as np
import pytest

from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.refine.policies import drop_redundant
from wmr_pymoo.refine.starts import Start
from wmr_pymoo.refine.sweep import Sweep
from wmr_pymoo.refine.tracks import Candidate, Outcome, SolveStatus, Track, TrackState

ACTIVE, DROPPED = TrackState.ACTIVE, TrackState.DROPPED


def _crossing_disc_sweep(block_scene, small_refine):
    """The block scene with one disc that crosses the straight line x = 1 upwards at T / 2 = 10 s,
    and the straight line's path on two time laws of T = 20 s: one reaches x = 1 at 4 s (ahead of
    the disc), the other at 16 s (behind it)."""
    from wmr_pymoo.model.timelaw import PiecewiseLaw
    from wmr_pymoo.refine.starts import straight_line
    from wmr_pymoo.world.geometry import CircleObstacle

    T = 20.0
    disc = CircleObstacle("disc", np.array([1.0, -1.0]), 0.1, np.array([0.0, 2.0 / T]))
    scene = replace(block_scene, obstacles=(disc,))
    sweep = Sweep(WMRProblem(scene), replace(small_refine, routes=0))
    line = straight_line(scene, small_refine.factor, T)
    S = line.law.n_spans  # the path's halves are spans 0 .. S/2 - 1 and S/2 .. S - 1 (x = 1 in between)
    laws = {}
    for name, first in (("ahead", 0.2 * T), ("behind", 0.8 * T)):
        h = np.concatenate([np.full(S // 2, first / (S // 2)), np.full(S // 2, (T - first) / (S // 2))])
        laws[name] = PiecewiseLaw(h, PiecewiseLaw.from_durations(h).A)
    return sweep, line.ctrl, laws


def test_the_class_of_a_trajectory_tells_which_side_of_a_moving_obstacle_it_passes(block_scene, small_refine):
    sweep, ctrl, laws = _crossing_disc_sweep(block_scene, small_refine)
    sig = {k: sweep.signature(SimpleNamespace(ctrl=ctrl, law=law)) for k, law in laws.items()}
    # the disc at (1, -1) + (0, 0.1) t, the path (0, 0) -> (2, 0): relative to the disc the robot goes
    # from (-1, 1) to (1, -1); at 4 s it crosses above the disc (-0.6): clockwise, at 16 s below it (0.6)
    ends = np.arctan2([1.0, -1.0], [-1.0, 1.0])
    assert sig["ahead"][0] == pytest.approx(-np.pi, abs=1e-9) and ends[1] - ends[0] == pytest.approx(-np.pi)
    assert sig["behind"][0] == pytest.approx(np.pi, abs=1e-9)


def test_a_track_shadowed_in_its_own_class_is_dropped_one_of_another_class_is_kept(block_scene, small_refine):
    sweep, ctrl, laws = _crossing_disc_sweep(block_scene, small_refine)
    sig = {k: sweep.signature(SimpleNamespace(ctrl=ctrl, law=law)) for k, law in laws.items()}

    def drop(*tracks):  # tracks: (efforts at the last two sweep times, side)
        return drop_redundant(np.array([e for e, _ in tracks]), [ACTIVE] * len(tracks), [sig[s] for _, s in tracks])

    # higher at both of the last two sweep times (by far more than the twins' tolerance)
    best, same, other = ([1.0, 0.5], "ahead"), ([1.3, 0.6], "ahead"), ([1.3, 0.6], "behind")
    assert drop(best, same, other) == [ACTIVE, DROPPED, ACTIVE]
    # lower at one of the two: kept, whatever its class
    best, same = ([1.0, 0.5], "ahead"), ([0.9, 0.6], "ahead")
    assert drop(best, same) == [ACTIVE, ACTIVE]


def _solution(ctrl, T, converged=True):
    return SimpleNamespace(ctrl=ctrl, law=SimpleNamespace(T=T), converged=converged)


def test_tracks_tried_again_after_every_carried_one_failed_keep_their_efforts(block_scene, small_refine):
    # at the sweep time where the one carried track fails, the dropped track that reaches it is carried
    # on again, and both rows of the efforts table gain that sweep time's column (the twin and class
    # rules compare the last two columns as the same two sweep times)
    def solve(sweep, kind, track, T=None, warm=None, origin=None, give_up=None):
        if track.start.name == "carried":
            return Outcome(SolveStatus.FAILED)
        # (0.1: below the 5 s point slowed to 10 s, 1 x (5 / 10)^3, so its sweep does not end there)
        return Outcome(SolveStatus.SOLVED, _solution(track.start.ctrl, T), np.array([T, 0.1]), track.margins)

    sweep = Sweep(WMRProblem(block_scene), small_refine, solve=solve)
    carried, dropped = (Track(Start(name, np.zeros((4, 2)), None), last=_solution(None, 5.0), effort=1.0)
                        for name in ("carried", "dropped"))
    dropped.state = DROPPED
    sweep.tracks = [carried, dropped]
    sweep.efforts = np.array([[0.9], [np.nan]])
    sweep.sweep_step(10.0)
    assert dropped.state is ACTIVE and carried.state is ACTIVE
    np.testing.assert_array_equal(sweep.efforts, [[0.9, np.nan], [np.nan, 0.1]])
    assert sweep.stats.n_halved == 1 and [c.name for c in sweep.found] == ["dropped"]


def _failed():
    """A failed solve's outcome (its violation 1, no time found)."""
    return Outcome(SolveStatus.FAILED, SimpleNamespace(violation=1.0, law=SimpleNamespace(T=0.0)))


def _start_retimed(track, T):
    """A converged solve at T that returns the track's start re-timed to T, with effort (30 / T)^3."""
    from wmr_pymoo.model.timelaw import PiecewiseLaw
    law = track.start.law
    sol = SimpleNamespace(ctrl=track.start.ctrl, law=PiecewiseLaw(law.h * (T / law.T), law.A), converged=True)
    return Outcome(SolveStatus.SOLVED, sol, np.array([T, (30.0 / T) ** 3]))


def _scripted_sweep(block_scene, small_refine, outcomes, origins=None):
    """A sweep whose solves are answered from ``outcomes`` (a function of kind, T, warm, origin: None
    for a failure, an ``Outcome`` as it is, else (T found, effort, converged)), recording every call
    (and, into ``origins`` if given, every call's ``origin``)."""
    calls = []

    def solve(sweep, kind, track, T=None, warm=None, origin=None, give_up=None):
        calls.append((kind, T, warm is not None))
        if origins is not None:
            origins.append(origin)
        out = outcomes(kind, T, warm, origin)
        if out is None:
            return _failed()
        if isinstance(out, Outcome):
            return out
        T_found, effort, converged = out
        return Outcome(SolveStatus.SOLVED, _solution(track.start.ctrl, T_found, converged), np.array([T_found, effort]))

    sweep = Sweep(WMRProblem(block_scene), small_refine, solve=solve)
    start = SimpleNamespace(name="start", ctrl=np.zeros((4, 2)), law=SimpleNamespace(T=30.0))
    return sweep, start, calls


@pytest.mark.parametrize("converged", [True, False])
def test_a_track_is_walked_down_only_if_its_least_time_did_not_converge(block_scene, small_refine, converged):
    # below a least time that IPOPT converged to, nothing near the track is feasible: walking down the
    # sweep's times from it only fails; one that stopped feasible at the cap may lie above the least
    from wmr_pymoo.refine.sweep import T_SLACK

    def outcomes(kind, T, warm, origin):
        return (20.0, 5.0, converged) if kind == "min_time" else (T, 3.0, True)

    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    track = sweep.fastest(start)
    assert track.walk is (not converged)
    assert calls == [("min_time", None, False), ("min_effort", 20.0 * (1.0 + T_SLACK), True)]
    assert track.last.law.T == pytest.approx(20.0 * (1.0 + T_SLACK)) and track.effort == 3.0 and len(sweep.found) == 1
    assert track.first is track.last  # where a walk down begins, whatever the sweep does to track.last


def test_a_track_whose_least_time_was_never_found_begins_at_its_own_time_and_is_walked(block_scene, small_refine):
    # the minimum-time solve fails from the start and from the fixed-time point: the track begins at
    # the start's own time (30 s here), the least effort there, and is walked down from it
    def outcomes(kind, T, warm, origin):
        return None if kind == "min_time" else (T, 2.0, True)

    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    track = sweep.fastest(start)
    assert calls == [("min_time", None, False), ("min_effort", 30.0, False), ("min_time", None, True)]
    assert track.walk and track.last.law.T == 30.0 and track.effort == 2.0
    none, _, _ = _scripted_sweep(block_scene, small_refine, lambda *args: None)
    assert none.fastest(start) is None  # nothing solved: no track


def test_a_failed_least_time_that_stopped_nearly_feasible_is_where_the_rescue_begins(block_scene, small_refine):
    # the minimum-time solve failed at 40 s within RESCUE_VIOLATION of every row, slower than the
    # start (30 s): the fixed-time rescue is solved there, from that failed result
    from wmr_pymoo.refine.sweep import RESCUE_VIOLATION

    near = SimpleNamespace(violation=0.5 * RESCUE_VIOLATION, law=SimpleNamespace(T=40.0))

    def outcomes(kind, T, warm, origin):
        if kind == "min_time" and warm is None:
            return Outcome(SolveStatus.FAILED, near)
        return (35.0 if kind == "min_time" else T, 1.0, True)

    origins = []
    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes, origins)
    track = sweep.fastest(start)
    assert [(kind, T) for kind, T, _ in calls[:3]] == [("min_time", None), ("min_effort", 40.0), ("min_time", None)]
    assert origins[1] is near and calls[2][2]  # from the failed result; then warm from the rescue
    assert track.last.law.T == pytest.approx(35.0 * 1.001) and not track.walk


@pytest.mark.parametrize("own_time_ok", [False, True])
def test_a_failed_least_time_that_stopped_nearly_feasible_faster_than_the_start_is_the_last_rescue(
        block_scene, small_refine, own_time_ok):
    # the minimum-time solve failed at 20 s within RESCUE_VIOLATION of every row, faster than the
    # start (30 s): the start's own time is rescued first, and only should that fail, the time where
    # the failed solve stopped, from its result (the arena of seed 2's pair 3: front member 0 stopped
    # at 63.09 s, violation 3.2e-6, and its rescue at its own 83.76 s failed: no track in the class of
    # the shortest route)
    from wmr_pymoo.refine.sweep import RESCUE_VIOLATION, T_SLACK

    near = SimpleNamespace(violation=0.5 * RESCUE_VIOLATION, law=SimpleNamespace(T=20.0))

    def outcomes(kind, T, warm, origin):
        if kind == "min_time" and warm is None:
            return Outcome(SolveStatus.FAILED, near)
        if kind == "min_effort" and T == 30.0 and not own_time_ok:
            return Outcome(SolveStatus.FAILED, SimpleNamespace(violation=1.0, law=SimpleNamespace(T=30.0)))
        return (19.0 if kind == "min_time" else T, 1.0, True)

    origins = []  # (the block scene's obstacles are fixed: no slower rescue)
    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes, origins)
    track = sweep.fastest(start)
    rescues = [("min_effort", 30.0)] + ([] if own_time_ok else [("min_effort", 20.0)])
    assert [(kind, T) for kind, T, _ in calls[:-2]] == [("min_time", None)] + rescues
    assert origins[len(rescues)] is (None if own_time_ok else near)  # the last rescue from the failed result
    assert calls[-2] == ("min_time", None, True)  # warm from the rescue, then the least effort at its time
    assert calls[-1] == ("min_effort", pytest.approx(19.0 * (1.0 + T_SLACK)), True)
    assert track.last.law.T == pytest.approx(19.0 * (1.0 + T_SLACK)) and not track.walk


def test_a_rescue_faster_than_the_start_that_did_not_converge_gives_no_track(block_scene, small_refine):
    # the same, but the rescue at the stop's 20 s ends at IPOPT's cap (a feasible iterate, not
    # converged): no track, as where no rescue succeeded (arena_1's route start: a capped 102.89 s
    # began a track the sweep carried for 9 solves, 3.8 s of CPU, for 0.3 % on the least time)
    from wmr_pymoo.refine.sweep import RESCUE_VIOLATION

    near = SimpleNamespace(violation=0.5 * RESCUE_VIOLATION, law=SimpleNamespace(T=20.0))

    def outcomes(kind, T, warm, origin):
        if kind == "min_time" or T == 30.0:
            return Outcome(SolveStatus.FAILED, near if kind == "min_time" else None)
        return (T, 1.0, False)

    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    assert sweep.fastest(start) is None
    assert [(kind, T) for kind, T, _ in calls] == [("min_time", None), ("min_effort", 30.0), ("min_effort", 20.0)]
    assert not sweep.found


@pytest.mark.parametrize("ratios, solves", [
    ((3.0, 3.0, 1.0), [("min_effort", 27.0), ("min_effort", 24.0)]),  # twice above PRUNE_FACTOR: stopped
    ((3.0, 1.0, 3.0), [("min_effort", 27.0), ("min_effort", 24.0), ("min_effort", 21.0), ("min_time", None)]),
])
def test_a_walk_down_stops_once_twice_running_far_above_another_tracks_efforts(block_scene, small_refine, ratios,
                                                                                solves):
    # the walk's efforts against another track's at the same times (the sweep's points): more than
    # PRUNE_FACTOR (2) times those at two times in a row ends the walk, without its least-time solve,
    # as the sweep drops such a track; once only, it walks on to the end and solves for its least time
    times = np.array([21.0, 24.0, 27.0])
    other_effort = {27.0: 1.0, 24.0: 2.0, 21.0: 4.0}
    ratio = dict(zip((27.0, 24.0, 21.0), ratios))

    def outcomes(kind, T, warm, origin):
        return None if kind == "min_time" else (T, ratio[T] * other_effort[T], True)

    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    track = Track(start)
    track.first = SimpleNamespace(law=SimpleNamespace(T=30.0))
    track.last = SimpleNamespace(law=SimpleNamespace(T=60.0))  # where the sweep left it: not where the walk begins
    other = Track(start)
    sweep.found.extend(Candidate(T + 1e-9, E, None, None, "other", None, other) for T, E in other_effort.items())
    sweep.walk_down(track, times)
    assert [(kind, T) for kind, T, _ in calls] == solves
    assert sweep.stats.n_walks_stopped == (len(solves) == 2)


@pytest.mark.parametrize("converged", [False, True])
def test_where_no_track_found_its_least_time_the_walks_go_below_the_least_time_found(block_scene, small_refine,
                                                                                     converged):
    # every minimum-time solve fails (the trajectories of several minutes whose least-time solves
    # diverge): the one track begins at its start's 30 s and is walked down 0.9^k 30 s, every one
    # above the route's time bound (1 + T_SLACK), then its least time solved from the lowest point;
    # where a least time was found (at 30 s, converged), nothing is tried below it
    from wmr_pymoo.refine.sweep import T_SLACK, WALK_NEAR, WALK_RATIO
    from wmr_pymoo.world.routes import route_time_bound

    def outcomes(kind, T, warm, origin):
        if kind == "min_time":
            return (30.0, 1.0, True) if converged else None
        return (T, (30.0 / T) ** 3, True)

    sweep, start, calls = _scripted_sweep(block_scene, replace(small_refine, fill=0.0), outcomes)
    sweep.retimed_track = lambda start: None  # (its own test below)
    sweep.solves([start], 0.0)
    below = sorted({T for kind, T, _ in calls if kind == "min_effort" and T < 30.0 * (1.0 - T_SLACK)}, reverse=True)
    if converged:
        assert below == []
        return
    floor = route_time_bound(block_scene)["time"] * (1 + T_SLACK)
    want, T = [], 30.0  # 0.9 T, or half the gap to the floor where that is more, until within 1 % of it
    while T > floor * (1 + WALK_NEAR):
        T = max(WALK_RATIO * T, floor + 0.5 * (T - floor))
        want.append(T)
    assert 9 <= len(want) and below == pytest.approx(want, rel=1e-12)  # (30 s is 3.3 times the bound)
    assert want[5] == pytest.approx(30.0 * WALK_RATIO ** 6) and want[-1] < floor * (1 + WALK_NEAR) < want[-2]
    assert calls[-1][0] == "min_time" and calls[-1][2]  # from the lowest point reached, warm
    assert min(c.T for c in sweep.found) == pytest.approx(want[-1])


@pytest.mark.parametrize("found", [False, True])
def test_where_no_track_found_its_least_time_the_first_start_and_the_routes_are_retimed(block_scene, small_refine,
                                                                                      found):
    # the route starts are timed from the search's fastest member (its T times the route's length over
    # the start-goal distance), so where no least time was found they are re-timed to the pace of their
    # lengths as that member is (the arena of seed 4, pair 2: its route at 289.4 s, re-timed 108.5 s,
    # reached 96.45 s against 108.09 s); the other members and the straight line are not; where some
    # start's least time was found, none is
    from wmr_pymoo.refine.starts import Start

    def outcomes(kind, T, warm, origin):
        if kind == "min_time":
            return (25.0, 1.0, True) if found and warm is None else None
        return (T, (30.0 / T) ** 3, True)

    sweep, _, calls = _scripted_sweep(block_scene, replace(small_refine, fill=0.0), outcomes)
    n = sweep.model.curve.n_ctrl
    line = np.column_stack([np.linspace(0.0, 2.0, n), np.zeros(n)])
    law = SimpleNamespace(T=30.0)
    starts = [Start(name, line + [0.0, dy], law, route=name == "route") for name, dy in
              (("member 0", 0.0), ("member 1", 1.0), ("straight line", 2.0), ("route", 3.0))]
    retimed = []
    sweep.retimed_track = lambda start: retimed.append(start.name)
    sweep.signature = lambda sol: np.zeros(1)  # (the scripted laws have no time samples: one class)
    sweep.solves(starts, 0.0)
    assert len(sweep.tracks) == 4 and all(t.walk is not found for t in sweep.tracks)
    assert retimed == ([] if found else ["member 0", "route"])


def test_a_walk_below_tries_a_failed_step_again_at_half_the_step_twice_then_ends(block_scene, small_refine):
    # least-effort solves below 20 s fail: from 30 s the walk takes 27, 24.3, 21.87 (ratio 0.9), fails
    # at 19.683, then at the ratio's square root 0.9^(1/2) succeeds at 20.75 and fails at 19.68, then at
    # 0.9^(1/4) succeeds at 20.21 and fails at 19.69: two halvings used, the walk ends there, with the
    # least time solved warm from its lowest point 20.21 s
    from wmr_pymoo.refine.sweep import WALK_HALVINGS, WALK_RATIO
    from wmr_pymoo.refine.tracks import Candidate, Track

    def outcomes(kind, T, warm, origin):
        return None if kind == "min_time" or T < 20.0 else (T, (30.0 / T) ** 3, True)

    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    track = Track(start)
    point = Candidate(30.0, 1.0, None, None, "start", _solution(start.ctrl, 30.0), track)
    sweep.walk_on(track, point, top=30.0, floor=5.0)
    q1, q2, q4 = WALK_RATIO, WALK_RATIO ** 0.5, WALK_RATIO ** 0.25
    ok = [30.0 * q1, 30.0 * q1 ** 2, 30.0 * q1 ** 3]
    ok += [ok[-1] * q2]
    ok += [ok[-1] * q4]
    want = [ok[0], ok[1], ok[2], ok[2] * q1, ok[3], ok[3] * q2, ok[4], ok[4] * q4]
    assert WALK_HALVINGS == 2
    assert [T for kind, T, _ in calls if kind == "min_effort"] == pytest.approx(want, rel=1e-12)
    assert all(T >= 20.0 for T in (ok[3], ok[4])) and ok[4] * q4 < 20.0
    assert calls[-1] == ("min_time", None, True)
    assert [c.T for c in sweep.found] == pytest.approx(ok, rel=1e-12)


def test_a_walk_below_halves_the_gap_to_the_floor_near_it_and_stops_within_one_percent(block_scene, small_refine):
    # every step succeeds: 27, 24.3 (0.9 T), then 0.9 x 24.3 = 21.87 would leave less than half the gap
    # to the floor of 20 s: 22.15, 21.075, 20.5375, 20.26875, 20.134375 (the gap halved), which is
    # within 1 % of 20 s (20.2): the walk ends
    def outcomes(kind, T, warm, origin):
        return None if kind == "min_time" else (T, (30.0 / T) ** 3, True)

    from wmr_pymoo.refine.tracks import Candidate, Track
    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    track = Track(start)
    sweep.walk_on(track, Candidate(30.0, 1.0, None, None, "start", _solution(start.ctrl, 30.0), track), top=30.0,
                  floor=20.0)
    assert [T for kind, T, _ in calls if kind == "min_effort"] == pytest.approx(
        [27.0, 24.3, 22.15, 21.075, 20.5375, 20.26875, 20.134375], rel=1e-12)
    # a track whose own fastest point (60 s) is above the least time found (25 s) walks below the
    # latter only (22.5 = 0.9 x 25 = 20 + 2.5, from its point), then halves the gap: 21.25 ... 20.15625
    calls.clear()
    sweep.walk_on(track, Candidate(60.0, 1.0, None, None, "start", _solution(start.ctrl, 60.0), track), top=25.0,
                  floor=20.0)
    assert [T for kind, T, _ in calls if kind == "min_effort"] == pytest.approx(
        [22.5, 21.25, 20.625, 20.3125, 20.15625], rel=1e-12)
    # a least time within 1 / 0.9 of the floor (the 100 m warehouse's pair 1: 762.9 s against 693.4 s)
    # is still walked towards it: 1.05 F -> 1.025 F, 1.0125 F, 1.00625 F
    calls.clear()
    sweep.walk_on(track, Candidate(21.0, 1.0, None, None, "start", _solution(start.ctrl, 21.0), track), top=21.0,
                  floor=20.0)
    assert [T for kind, T, _ in calls if kind == "min_effort"] == pytest.approx([20.5, 20.25, 20.125], rel=1e-12)


def test_where_no_least_time_was_found_the_first_start_is_solved_again_at_the_pace_of_its_length(block_scene,
                                                                                                  small_refine):
    # every minimum-time solve fails; the first start (30 s, far slower than its 2 m allow) is posed
    # again re-timed: its fastest phase (least time, then the least effort at its own time) runs from
    # the re-timed start, whose time is START_SLOWDOWN times the path's least rest-to-rest time
    from wmr_pymoo.refine.starts import START_SLOWDOWN, rest_to_rest_time, straight_line

    def outcomes(kind, T, warm, origin):
        return None if kind == "min_time" else (T, (30.0 / T) ** 3, True)

    sweep, _, calls = _scripted_sweep(block_scene, replace(small_refine, fill=0.0), outcomes)
    start = straight_line(block_scene, small_refine.factor, 30.0)
    sweep.solves([start], 0.0)
    lim = block_scene.limits
    T_line = START_SLOWDOWN * rest_to_rest_time(2.0, lim.v_max, min(lim.a_max, block_scene.robot.tau_max
                                                                     / block_scene.robot.k_linear), lim.j_max)
    assert ("min_effort", pytest.approx(T_line, rel=1e-6), False) in calls  # the straight line's length: 2 m
    assert [c.T for c in sweep.found if c.name == "straight line, re-timed"][0] == pytest.approx(T_line, rel=1e-6)
    assert min(c.T for c in sweep.found) < 0.5 * 30.0  # and the walks below begin there


@pytest.mark.parametrize("infeasible", [False, True])
def test_a_member_of_a_search_that_found_nothing_feasible_is_solved_at_its_own_time_first(block_scene, small_refine,
                                                                                          infeasible):
    # a feasible member: its least time first (cold); on a long path the least-violating member of a
    # search with no feasible one (``Sweep.infeasible``): the least effort at its own time first, then the least time
    # warm from it -- what the fixed-time rescue does after a failed least time, without that solve
    from wmr_pymoo.refine.sweep import T_SLACK

    def outcomes(kind, T, warm, origin):
        return (25.0, 2.0, True) if kind == "min_time" else (T, 1.0, True)

    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    if infeasible:  # (``Sweep.starts`` sets it on long paths only)
        sweep.infeasible = (start,)
    track = sweep.fastest(start)
    head = [("min_effort", 30.0, False), ("min_time", None, True)] if infeasible else [("min_time", None, False)]
    assert calls == head + [("min_effort", 25.0 * (1.0 + T_SLACK), True)]
    assert track.first.law.T == pytest.approx(25.0 * (1.0 + T_SLACK)) and not track.walk


@pytest.mark.parametrize("route_track", [True, False])
def test_a_route_start_at_the_pace_of_its_length_stands_for_the_retimed_start(block_scene, small_refine,
                                                                             route_track):
    # every minimum-time solve fails; the route start was timed by its own length (the search's member
    # infeasible: ``Sweep.member_infeasible``), so where it gave a track the member is not posed again re-timed
    # (the 100 m warehouse's pair 1: 10.1 s of capped solves for nothing); where the route gave no
    # track (all its solves fail) the re-timed member is posed as before
    from wmr_pymoo.refine.starts import retimed, straight_line

    names = []

    def solve(sweep, kind, track, T=None, warm=None, origin=None, give_up=None):
        names.append(track.start.name)
        if kind == "min_time" or (track.start.name == "route" and not route_track):
            return _failed()
        return _start_retimed(track, T)

    sweep = Sweep(WMRProblem(block_scene), replace(small_refine, fill=0.0), solve=solve)
    member = straight_line(block_scene, small_refine.factor, 30.0)
    route = replace(straight_line(block_scene, small_refine.factor, 40.0), name="route", route=True)
    route.ctrl[1:-1, 1] += 0.5  # another path than the member's (not merged with it)
    # timed by its own length, as ``route_starts`` times it where the member is infeasible
    route = replace(route, law=retimed(block_scene, sweep.model.curve, route, small_refine.factor).law)
    sweep.member_infeasible = True
    sweep.solves([member, route], 0.0)
    # (the re-timed member, on the member's path at a higher effort, is merged into the member's track)
    assert {t.start.name for t in sweep.tracks} == ({"straight line", "route"} if route_track else {"straight line"})
    assert ("straight line, re-timed" in names) is (not route_track)


def test_a_retimed_start_keeps_the_path_and_spends_time_in_proportion_to_arc_length(block_scene):
    # the search's members run unequal segments in about equal times; re-timed, each segment's share
    # of the time is its share of the length (measured here on a dense polyline of the curve), in all
    # START_SLOWDOWN times the least rest-to-rest time of the whole length
    from wmr_pymoo.refine.starts import START_SLOWDOWN, Start, refined_weights, rest_to_rest_time, retimed
    from wmr_pymoo.model.timelaw import PiecewiseLaw
    from wmr_pymoo.trajectory import TrajectoryModel

    S, factor = block_scene.segments, 2
    model = TrajectoryModel(block_scene, n_samples=S * factor * 9, spans=(S * factor, refined_weights(block_scene, factor)))
    n = model.curve.n_ctrl
    t = np.linspace(0.0, 1.0, n) ** 2  # control points bunched at the start: unequal segments
    ctrl = np.column_stack([2.0 * t, 0.6 * np.sin(np.pi * t)])
    law = PiecewiseLaw.from_durations(np.full(S, 40.0 / S)).split(factor)
    st = retimed(block_scene, model.curve, Start("member", ctrl, law), factor)
    assert st.name == "member, re-timed" and np.array_equal(st.ctrl, ctrl)
    lengths = []
    for s in range(S):
        P = model.curve.evaluate_at(ctrl, np.linspace(s * factor, (s + 1) * factor, 4001), order=0)[0]
        lengths.append(np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)))
    lengths = np.array(lengths)
    h = st.law.h.reshape(S, factor).sum(axis=1)
    assert np.ptp(lengths / lengths.max()) > 0.3  # the segments do differ
    assert h / h.sum() == pytest.approx(lengths / lengths.sum(), rel=1e-4)
    lim, r = block_scene.limits, block_scene.robot
    want = START_SLOWDOWN * rest_to_rest_time(lengths.sum(), lim.v_max, min(lim.a_max, r.tau_max / r.k_linear),
                                              lim.j_max)
    assert st.law.T == pytest.approx(want, rel=1e-4)


def test_long_paths_get_more_spans_so_that_the_nlps_samples_stay_near_each_other(block_scene):
    # the straight line's decision vector (control points on the line: its polyline is the distance
    # exactly) from a start 90 m from the goal, footprint radius R: spans per segment
    # ceil(L / (S R spacing (m - 1))), at least the factor given; inf spacing keeps the factor
    from wmr_pymoo.refine import RefineOptions
    from wmr_pymoo.refine.sweep import span_factor

    far = replace(block_scene, goal=np.array([90.0, 0.0]), workspace=(-1.0, 91.0, -1.0, 1.5), obstacles=(),
                  duration_bounds=(1.0, 400.0))
    problem = WMRProblem(far)
    n_free = problem.model.n_free
    x = np.concatenate([np.column_stack([np.linspace(0.0, 90.0, n_free + 2)[1:-1], np.zeros(n_free)]).ravel(),
                        np.full(far.segments, 100.0)])
    R, S = far.robot.radius, far.segments
    for options in (RefineOptions(), RefineOptions(m=25, factor=1), RefineOptions(spacing=1.0)):
        want = max(options.factor, int(np.ceil(90.0 / (S * R * options.spacing * (options.m - 1)))))
        assert span_factor(problem, x[None], options) == want > options.factor
    assert span_factor(problem, x[None], RefineOptions(spacing=np.inf)) == 3
    assert span_factor(WMRProblem(block_scene), np.empty((0, problem.n_var)), RefineOptions()) == 3  # 2 m: the factor


def test_the_iteration_cap_grows_with_the_spans_only_where_the_spacing_raised_them(monkeypatch):
    # the same cap per span: 160 at 3 spans per segment -> 160 * 7 / 3 = 373.3, rounded up; where the
    # factor is the one given (every shipped app and arena map at the defaults) the cap is the option's
    from wmr_pymoo.refine import RefineOptions, sweep as sweep_module
    from wmr_pymoo.refine.sweep import long_path_iterations

    assert long_path_iterations(160, 7, 3) == 374 and long_path_iterations(160, 5, 3) == 267
    assert long_path_iterations(160, 3, 3) == 160 and long_path_iterations(80, 1, 3) == 80
    seen = []

    class Recorder:  # refine's Sweep, recording the options it is given
        def __init__(self, problem, options, progress=None, long_path=False):
            seen.append((options, long_path))

        def run(self, X, F):
            return None

    class Problem:
        n_var = 2

    monkeypatch.setattr(sweep_module, "Sweep", Recorder)
    for factor, want in ((7, 374), (3, 160)):
        monkeypatch.setattr(sweep_module, "span_factor", lambda problem, X, options, f=factor: f)
        sweep_module.refine(Problem(), np.zeros((1, 2)), np.zeros((1, 2)), RefineOptions())
        assert (seen[-1][0].factor, seen[-1][0].max_iter, seen[-1][1]) == (factor, want, factor != 3)


def test_a_long_paths_nlp_keeps_the_long_path_reach_and_others_the_full_one(block_scene):
    # the block scene has one obstacle, so no passage (an infinite spare): the full reach (1) unless
    # the sweep is told the path is long, then long_path_reach (0.875 at the defaults)
    from wmr_pymoo.refine import RefineOptions
    from wmr_pymoo.refine.policies import long_path_reach
    from wmr_pymoo.refine.starts import straight_line, straight_line_time
    from wmr_pymoo.refine.sweep import Sweep

    problem = WMRProblem(block_scene)
    start = straight_line(block_scene, 3, straight_line_time(block_scene))
    assert Sweep(problem, RefineOptions()).reach([start]) == 1.0
    assert Sweep(problem, RefineOptions(), long_path=True).reach([start]) == long_path_reach(3.0, 8) == 0.875


@pytest.mark.parametrize("spacing", [0.0, -1.0, True, "3"])
def test_a_spacing_that_is_not_a_positive_number_is_refused(spacing):
    from wmr_pymoo.refine import RefineOptions
    with pytest.raises(ValueError, match=r"^refine spacing: expected a number > 0"):
        RefineOptions(spacing=spacing)




@pytest.mark.parametrize("long_path", [False, True])
def test_only_a_long_paths_infeasible_members_skip_their_cold_least_time(block_scene, small_refine, long_path):
    # the search's one member runs straight through the box (infeasible): ``starts`` names it in
    # ``infeasible`` on a long path only (arena_1's q005, a short one, needs its cold least time), and
    # the route starts are timed by their own lengths (``member_infeasible``)
    problem = WMRProblem(block_scene)
    n_free = problem.model.n_free
    pts = np.column_stack([np.linspace(0.0, 2.0, n_free + 2)[1:-1], np.zeros(n_free)]).ravel()
    x = np.concatenate([pts, np.full(problem.n_var - pts.size, 5.0)])
    assert np.any(problem.model.evaluate(x[None]).G > 0.0)  # through the box
    sweep = Sweep(problem, small_refine, long_path=long_path)
    starts = sweep.starts(x[None], np.array([[20.0, 1.0]]))
    assert starts[0].name == "front member 0"
    assert sweep.infeasible == ((starts[0],) if long_path else ())
    assert sweep.member_infeasible and any(s.route for s in starts)


@pytest.mark.parametrize("moving", [False, True])
def test_a_static_tracks_sweep_ends_at_a_solve_no_lower_than_its_last_point_slowed_down(block_scene, small_refine,
                                                                                      moving):
    # a track at 20 s (effort 1) carried to the sweep times 22, 26, 32 s: at 22 s the solve needs 0.7,
    # below the 20 s point slowed to 22 s ((20/22)^3 = 0.751); at 26 s it needs 1.05 x the 22 s point
    # slowed to 26 s, no lower than that copy: where nothing moves the track's sweep ends there (the
    # solve recorded, the 22 s point kept as its last), and at 32 s it makes no solve, its effort there
    # that of the 22 s point slowed down; where the goal moves (a slowed copy is sheared, not the
    # same motion) every sweep time is solved
    from wmr_pymoo.refine.policies import slowed_effort

    scene = replace(block_scene, goal_velocity=np.array([0.001, 0.0])) if moving else block_scene
    E22 = 0.7
    script = {22.0: E22, 26.0: 1.05 * slowed_effort(E22, 22.0, 26.0), 32.0: 0.2}

    def outcomes(kind, T, warm, origin):
        return (T, script[T], True)

    sweep, start, calls = _scripted_sweep(scene, small_refine, outcomes)
    track = Track(start, last=_solution(start.ctrl, 20.0), effort=1.0)
    sweep.tracks = [track]
    sweep.sweep(np.array([22.0, 26.0, 32.0]))
    asked = [T for kind, T, _ in calls]
    assert sweep.static is (not moving) and sweep.sweep_end == 32.0
    if moving:
        assert asked == [22.0, 26.0, 32.0] and not track.ended and track.effort == 0.2
        np.testing.assert_allclose(sweep.efforts, [[E22, script[26.0], 0.2]], rtol=1e-15)
        return
    assert asked == [22.0, 26.0] and track.ended and sweep.stats.n_ended == 1
    assert track.last.law.T == 22.0 and track.effort == E22  # the last point stays the 22 s one
    assert [c.T for c in sweep.found] == [22.0, 26.0]  # the solve at 26 s is recorded all the same
    assert [(c.T, c.effort) for c in sweep.ends] == [(22.0, E22)]
    np.testing.assert_allclose(sweep.efforts, [[E22, slowed_effort(E22, 22.0, 26.0), slowed_effort(E22, 22.0, 32.0)]],
                               rtol=1e-15)
    assert track.state is ACTIVE  # (the only track: not pruned, and nothing to revive)


def test_an_ended_track_stands_for_the_dropped_ones_no_revival(block_scene, small_refine):
    # a dropped track is tried again only where no carried track reaches a sweep time: an ended track's
    # slowed last point reaches every later one, so the dropped track makes no solve
    def outcomes(kind, T, warm, origin):
        return (T, 0.5, True)

    sweep, start, calls = _scripted_sweep(block_scene, small_refine, outcomes)
    ended = Track(start, last=_solution(start.ctrl, 20.0), effort=1.0, ended=True)
    dropped = Track(start, last=_solution(start.ctrl, 20.0), effort=1.0, state=DROPPED)
    sweep.tracks = [ended, dropped]
    sweep.sweep(np.array([25.0]))
    assert calls == [] and dropped.state is DROPPED
    np.testing.assert_allclose(sweep.efforts, [[0.8 ** 3], [np.nan]], rtol=1e-15)


@pytest.mark.parametrize("member_track", [True, False])
def test_a_retimed_route_is_carried_only_if_it_begins_faster_than_every_track(block_scene, small_refine,
                                                                             member_track):
    # no least time found and no track from the starts' own times: the member (the straight line, 2 m)
    # and a route (a longer path) are re-timed to the pace of their lengths, the route's slower; where
    # the re-timed member gave a track, the route's track (its first point slower) is not carried (the
    # arena of seed 2's pair 1: 17 solves for nothing); where it gave none, the route's is
    from wmr_pymoo.refine.starts import straight_line

    def solve(sweep, kind, track, T=None, warm=None, origin=None, give_up=None):
        name = track.start.name
        if kind == "min_time" or name in ("straight line", "route") or (
                name == "straight line, re-timed" and not member_track):
            return _failed()
        return _start_retimed(track, T)

    sweep = Sweep(WMRProblem(block_scene), replace(small_refine, fill=0.0), solve=solve)
    member = straight_line(block_scene, small_refine.factor, 30.0)
    route = replace(straight_line(block_scene, small_refine.factor, 40.0), name="route", route=True)
    route.ctrl[1:-1, 1] += 0.5  # a longer path than the member's: slower at the pace of its length
    sweep.solves([member, route], 0.0)
    firsts = {c.name: c.T for c in sweep.found if c.name.endswith("re-timed")}
    assert ("route, re-timed" in firsts) and (("straight line, re-timed" in firsts) is member_track)
    if member_track:
        assert firsts["straight line, re-timed"] < firsts["route, re-timed"]  # the route begins slower
    assert [t.start.name for t in sweep.tracks] == (["straight line, re-timed"] if member_track else ["route, re-timed"])
