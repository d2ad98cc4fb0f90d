"""The refinement stage end to end on a small scene: checked trajectories, a front better than the search's."""
import numpy as np
import pytest

from wmr_pymoo.indicators import hypervolume, non_dominated_mask
from wmr_pymoo.planner import front_table, plan, verify
from wmr_pymoo.trajectory import Trajectory

pytestmark = pytest.mark.slow  # planning runs with refinement (conftest's block_plans, and one more)


@pytest.fixture
def planned(block_plans):
    return block_plans


@pytest.mark.parametrize("mode", ["retime", "full"])
def test_every_member_passes_the_dense_recheck(planned, mode):
    r = planned[mode]
    assert r.feasible and len(r.trajectories) == len(r.F) > 0
    for t, F in zip(r.trajectories, r.F):
        check = verify(t)
        assert check["feasible"], check["constraints"]
        assert t.T == pytest.approx(F[0], rel=1e-12)
    assert np.all(non_dominated_mask(r.F)) and np.all(np.diff(r.F[:, 0]) > 0)


@pytest.mark.parametrize("mode", ["retime", "full"])
def test_the_refined_front_reaches_faster_than_the_search(planned, mode):
    # the refinement starts from members of the search's front, exactly, and only improves them
    r, search = planned[mode], planned["none"]
    assert r.F[0, 0] < search.F[0, 0]
    # and it covers more of the objective space: hypervolume in the normalization of both fronts
    both = np.vstack([r.F, search.F])
    ideal, nadir = both.min(axis=0), both.max(axis=0)
    assert hypervolume(r.F, ideal, nadir) > hypervolume(search.F, ideal, nadir)


def test_retime_keeps_the_search_paths(planned):
    r = planned["retime"]
    search_paths = []
    for x in r.front_X:
        c, _ = r.problem.model.decode(x[None])
        search_paths.append(c[0])
    u = np.linspace(0, 4, 41)
    for t in r.trajectories:
        # the same geometric path as one of the search's members (knot refinement is exact)
        p = t.model.curve.evaluate_at(t.control_points, 2 * u, order=0)[0]
        d = min(np.abs(r.problem.model.curve.evaluate_at(c, u, order=0)[0] - p).max() for c in search_paths)
        assert d < 1e-9


def test_front_table_rebuilds_every_member(planned):
    r = planned["full"]
    header, rows, layout = front_table(r)
    assert layout["kind"] == "piecewise" and header[:2] == ["T", "effort"]
    model = r.trajectories[0].model
    for row, t in zip(rows, r.trajectories):
        back = Trajectory.from_parameters(model, row[2:], layout["degree"])
        assert back.sample(n=40).table().tolist() == t.sample(n=40).table().tolist()
    header, rows, layout = front_table(planned["none"])
    assert layout["kind"] == "decision_vector" and rows.shape[1] == 2 + planned["none"].problem.n_var


def test_the_refinement_is_reproducible(planned, block_scene, small_refine, block_compiled):
    # planned["full"] ran with a stop hook that never stops and a progress callback: neither changes a bit
    # (block_compiled: its derivatives, the library it compiled found in the session's cache)
    again = plan(block_scene, pop_size=30, n_gen=15, seed=3, refine="full", refine_options=small_refine)
    assert again.F.tolist() == planned["full"].F.tolist()


@pytest.mark.parametrize("mode", ["retime", "full"])
def test_time_scaled_copies_fill_every_gap_of_the_front(planned, mode):
    refined = planned[mode].refined
    F, names = refined.F, refined.info["starts_of_front"]
    assert refined.info["n_copies_kept"] > 0 and sum(n.endswith(", slowed") for n in names) > 0
    # no moving obstacle and a fixed goal: every copy passes its check (a slower copy of a checked
    # trajectory is within every limit, on the same path), so no gap is wider than the spacing
    assert np.diff(F[:, 0]).max() <= refined.options.fill * F[0, 0] * (1.0 + 1e-9)
    # every copy is a solved trajectory of its start slowed down: its effort times (T_i / T)^3 -- the
    # member before it, or, where that start's track ended its sweep (``policies.sweep_ends``), that
    # track's last point, whose copies run on past a solve recorded there
    ends = [tuple(p) for p in refined.info["ended_at"]]  # (T, effort) of each ended track's last point
    parent = None
    for (T, E), name in zip(F, names):
        if name.endswith(", slowed"):
            candidates = [parent] + [p for p in ends if p[0] < T]
            assert any(E == pytest.approx(p[1] * (p[0] / T) ** 3, rel=1e-9) for p in candidates)
        else:
            parent = (T, E)


def test_a_start_whose_fixed_time_rescue_fails_is_solved_slower(block_scene, small_refine):
    # every solve from the straight line below RESCUE_SLOWER times its own time fails (as a start
    # through moving obstacles may): its track must begin at that slower time, from where the
    # minimum-time solve (warm-started) is solved again; with the disc fixed, no slower rescue.
    # The sweep's ``solve`` hook answers those failures and passes every other solve to its solver.
    from dataclasses import replace

    from wmr_pymoo import WMRProblem
    from wmr_pymoo.refine import RefineOptions
    from wmr_pymoo.refine.sweep import RESCUE_SLOWER, Sweep
    from wmr_pymoo.refine.tracks import Outcome, SolveStatus
    from wmr_pymoo.world.geometry import CircleObstacle

    calls = []

    def solve(sweep, kind, track, T=None, warm=None, origin=None, give_up=None):
        start = track.start
        if start.name == "straight line":
            calls.append((kind, None if T is None else T / start.law.T, warm is not None))
            if kind == "min_time" and warm is None or kind == "min_effort" and T < 0.99 * RESCUE_SLOWER * start.law.T:
                return Outcome(SolveStatus.FAILED)  # (and nowhere nearly feasible to begin a rescue)
        return sweep.solver.solve(kind, track, T=T, warm=warm, origin=origin, give_up=give_up)

    def refined(problem):
        return Sweep(problem, options, solve=solve).run(np.empty((0, problem.n_var)), np.empty((0, 2)))

    # the block scene with only a slow disc beside the line (moving, as the rescue needs): the straight
    # line itself is a fine start
    disc = CircleObstacle("disc", np.array([1.0, 0.8]), 0.15, np.array([0.0, 0.005]))
    options = replace(small_refine, routes=0)
    result = refined(WMRProblem(replace(block_scene, obstacles=(disc,))))
    assert calls[:3] == [("min_time", None, False), ("min_effort", 1.0, False),
                         ("min_effort", pytest.approx(RESCUE_SLOWER), False)]
    assert calls[3] == ("min_time", None, True)  # warm-started from the slower rescue
    assert len(result.F) > 0 and result.info["starts_of_front"][0] == "straight line"
    calls.clear()
    refined(WMRProblem(replace(block_scene, obstacles=(replace(disc, velocity=np.zeros(2)),))))
    assert calls == [("min_time", None, False), ("min_effort", 1.0, False)]
