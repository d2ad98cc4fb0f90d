"""The workspace edge as a wall (issue 32, item 4): the search's ``workspace`` constraint against
analytic values, the adaptive between-samples rule on it against a 100x denser grid, ``verify`` on
its dense grid, and an open edge that leaves only the path's centre inside the box.

The scene is the issue's: a partition from y = 0.30 m up to y = 2.2 m at x = 2 m in a 4 m x 3 m
workspace, a robot of radius R = 0.22 m.  The gap under the partition (0.30 m < 2 R) lets the centre
pass only if the footprint crosses the edge y = 0; the gap above it (0.80 m) is the other way round.
"""
from dataclasses import replace

import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.model.timelaw import PiecewiseLaw, time_law
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.trajectory import Trajectory, TrajectoryModel, verification_model, verify
from wmr_pymoo.trajectory.verification import margins
from wmr_pymoo.world.geometry import PolygonObstacle
from wmr_pymoo.world.scene import Scene

R = 0.22
LIMITS = Limits(v_max=0.5, a_max=0.5, j_max=2.0)
PARTITION = PolygonObstacle("partition", np.array([[1.95, 0.30], [2.05, 0.30], [2.05, 2.2], [1.95, 2.2]]))
KINEMATIC = ("speed", "acceleration", "jerk", "torque")


def partition_scene(edge="wall", start=(0.6, 0.6), goal=(3.4, 0.6), between="margin", obstacles=(PARTITION,)):
    return Scene(name="partition", robot=RobotParams(radius=R), limits=LIMITS, workspace=(0.0, 4.0, 0.0, 3.0),
                 start=np.array(start), goal=np.array(goal), obstacles=tuple(obstacles), segments=4,
                 duration_bounds=(1.0, 20.0), between_samples=between, workspace_edge=edge)


def straight(model, y, T=24.0):
    """The straight line at height y from x = 0.6 to 3.4 m under the paper's law, equal durations:
    control points on the line, so the path's y is y exactly."""
    S = model.curve.n_spans
    ctrl = np.column_stack([np.linspace(0.6, 3.4, S + 3), np.full(S + 3, y)])
    return Trajectory.from_law(model, ctrl, PiecewiseLaw.from_durations(np.full(S, T / S)))


def largest_margin(model, traj):
    """The largest between-samples margin of any sample (m): over every sample interval of duration
    dt, dt/2 times the larger end speed plus a_max dt^2/8 (computed here from the sampled speeds)."""
    b = model.sample_law(traj.control_points, traj.law)
    dt = b.h[0] / (model.m - 1)  # (S,)
    v = b.kin.v[0]  # (S, m)
    return float(np.max(0.5 * dt[:, None] * np.maximum(v[:, :-1], v[:, 1:]) + LIMITS.a_max * dt[:, None] ** 2 / 8))


def dense_positions(model, X, factor):
    """Positions (n, S, factor (m - 1) + 1, 2) of decision vectors X at ``factor`` times the model's
    sample intervals per segment (the paper's time law; positions only)."""
    ctrl, h = model.decode(X)
    law = time_law(h, np.linspace(0.0, 1.0, factor * (model.m - 1) + 1))
    return model.curve.evaluate(ctrl, law.xi, order=0)[0]


def test_the_constraint_is_named_after_the_clearances_and_only_with_a_wall():
    model = TrajectoryModel(partition_scene())
    assert model.constraint_names == KINEMATIC + ("clearance:partition", "workspace")
    assert model.workspace_column == 5 and model.clearance_columns == slice(4, 5)
    assert "workspace" not in TrajectoryModel(partition_scene("open")).constraint_names
    assert TrajectoryModel(partition_scene("open")).workspace_column is None
    # without obstacles the walls are still a constraint; the search's problem has the column too
    assert TrajectoryModel(partition_scene(obstacles=())).constraint_names == KINEMATIC + ("workspace",)
    p = WMRProblem(partition_scene())
    assert p.n_ieq_constr == 6 and p.constraint_names[-1] == "workspace"


@pytest.mark.parametrize("y", [0.30, 0.15, 0.03])
def test_the_constraint_is_the_footprints_overshoot_of_its_margin(y):
    # along y = const the footprint's gap to the nearest wall is y - R at every sample (the x walls
    # are 0.6 - R = 0.38 m away), so G = (largest margin - (y - R)) / R, floored at -1
    model = TrajectoryModel(partition_scene(obstacles=()))
    traj = straight(model, y)
    G = dict(zip(model.constraint_names, traj.evaluate().G[0]))
    assert all(G[k] <= 0 for k in KINEMATIC)  # only the wall may fail
    want = max((largest_margin(model, traj) - (y - R)) / R, -1.0)
    assert G["workspace"] == pytest.approx(want, rel=1e-9)
    assert (G["workspace"] > 0) == (y < R + largest_margin(model, traj))


def test_the_nearest_wall_decides_at_every_sample():
    # a straight line along y = 1.5 starting 0.25 m from x_min: the gap to the nearest wall, written
    # out here from the four walls, is 0.25 - R = 3 cm at the start and grows along the path; the
    # constraint (no floor) is the worst sample's between-samples margin minus that gap, over R
    S = 4
    scene = partition_scene(obstacles=(), start=(0.25, 1.5), goal=(3.4, 1.5))
    model = TrajectoryModel(scene, clearance_floor=None)
    ctrl = np.column_stack([np.linspace(0.25, 3.4, S + 3), np.full(S + 3, 1.5)])
    traj = Trajectory.from_law(model, ctrl, PiecewiseLaw.from_durations(np.full(S, 6.0)))
    g = traj.evaluate().G[0, model.workspace_column]
    b = model.sample_law(ctrl, traj.law)
    x, y = b.pos[0, ..., 0], b.pos[0, ..., 1]
    gap = np.minimum.reduce([x - 0.0, 4.0 - x, y - 0.0, 3.0 - y]) - R
    assert gap.min() == pytest.approx(0.25 - R, abs=1e-12)
    np.testing.assert_allclose(model.wall_gap(b.pos[0]), gap, rtol=0, atol=1e-15)
    base, _ = model.clearance_margin(b.h, b.kin.v)
    assert g == pytest.approx(float(np.max(base[0] - gap)) / R, rel=1e-12)


def test_the_issue_case_through_the_gap_under_the_partition():
    # the centre 3 cm above the edge: clear of the partition (0.30 - 0.03 - R = 0.05 m) but the
    # footprint 0.19 m through the edge; an open edge lets it pass, a wall does not
    traj_open = straight(TrajectoryModel(partition_scene("open", (0.6, 0.03), (3.4, 0.03))), 0.03)
    assert np.all(traj_open.evaluate().G[0] <= 0)
    assert verify(traj_open)["feasible"] and "workspace" not in verify(traj_open)["constraints"]
    walled = TrajectoryModel(partition_scene("wall", (0.6, 0.03), (3.4, 0.03)))
    traj = straight(walled, 0.03)
    G = dict(zip(walled.constraint_names, traj.evaluate().G[0]))
    assert G["clearance:partition"] <= 0 and G["workspace"] > (R - 0.03) / R
    check = verify(traj)
    assert not check["feasible"]
    dense = verification_model(walled)
    assert check["constraints"]["workspace"] == pytest.approx(
        (largest_margin(dense, traj) + R - 0.03) / R, rel=1e-9)  # 0.19 m through the edge, plus the margin
    # the physical margin: the least gap is -0.19 m, the footprint's depth beyond y = 0
    assert margins(traj)["workspace"]["gap"] == pytest.approx(0.03 - R, abs=1e-12)
    assert "workspace" not in margins(traj_open)


def test_adaptive_certifies_a_path_that_the_coarse_margin_refuses():
    # 6 mm of gap to the wall at every sample (y = R + 6 mm): above the finest margin (1/16 of the
    # coarse one) but below the coarse one, so only the subdivision can certify it
    scene = partition_scene(between="adaptive", obstacles=())
    adaptive = TrajectoryModel(scene)
    coarse = TrajectoryModel(scene, between_samples="margin")
    traj = straight(adaptive, R + 0.006, T=60.0)
    assert 0.006 < largest_margin(adaptive, traj) < 16 * 0.006
    g_adaptive = adaptive.evaluate_law(traj.control_points, traj.law).G[0, -1]
    g_coarse = coarse.evaluate_law(traj.control_points, traj.law).G[0, -1]
    assert g_coarse > 0 >= g_adaptive


@pytest.mark.parametrize("between", ["margin", "adaptive"])
def test_certified_paths_keep_the_footprint_inside_on_a_100x_denser_grid(between):
    # random wavy paths near the bottom wall: adaptive <= coarse everywhere, and every path the
    # constraint certifies (G <= 0) keeps its footprint inside the box at 100 times the samples
    scene = partition_scene(between="adaptive", obstacles=())
    model = TrajectoryModel(scene, between_samples=between)
    coarse = TrajectoryModel(scene, between_samples="margin")
    rng = np.random.default_rng(5)
    n = 300
    x = np.linspace(0.6, 3.4, model.n_free + 2)[1:-1]
    y = R + rng.uniform(-0.02, 0.06, size=(n, model.n_free))
    X = np.hstack([np.stack([np.broadcast_to(x, y.shape), y], axis=-1).reshape(n, -1),
                   rng.uniform(2.0, 15.0, size=(n, scene.segments))])
    g, gc = model.evaluate(X).G[:, -1], coarse.evaluate(X).G[:, -1]
    assert np.all(g <= gc + 1e-15)
    ok = g <= 0
    assert 0 < ok.sum() < n
    if between == "adaptive":
        assert np.sum(gc <= 0) < ok.sum()  # some certified only by the subdivision
    gap = model.wall_gap(dense_positions(model, X[ok], 100))
    assert gap.min() >= 0.0
    # and the grid is fine enough to see the others cross: a refused path is not all inside
    assert model.wall_gap(dense_positions(model, X[~ok], 100)).min() < 0.0


def test_an_open_edge_judges_only_the_centre():
    model = TrajectoryModel(partition_scene("open"))
    assert model.evaluate(np.atleast_2d(0.5 * (model.xl + model.xu))).G.shape[1] == len(KINEMATIC) + 1


@pytest.mark.slow  # a planning run (search and refinement): the slow lane
def test_a_plan_beside_the_partition_goes_round_the_top_with_its_footprint_inside(small_refine):
    # the issue's case end to end: the short way under the partition would put the footprint 0.14 m
    # or more through the edge (its centre at most 0.30 - R = 0.08 m above it); with the wall, every
    # member of the search's and of the refined front takes the gap above (centre above y = 2.2 m
    # where it passes x = 2 m), its footprint inside the box on a dense grid, and passes verify
    from wmr_pymoo.planner import plan
    result = plan(partition_scene(between="adaptive"), pop_size=40, n_gen=30, seed=1, refine="full",
                  refine_options=small_refine)
    assert result.feasible and result.trajectories
    for tr in result.trajectories:
        xy = tr.derivative(0)(np.linspace(0.0, tr.T, 4000))  # the centre: sample(n=4000)'s x, y
        assert tr.model.wall_gap(xy).min() >= 0.0
        over = xy[np.abs(xy[:, 0] - 2.0) <= 0.05, 1]  # where the centre passes the partition's width
        assert over.size and over.min() > 2.2
        assert verify(tr)["feasible"]
