"""Start and goal headings: the trajectory leaves and arrives with them exactly, by construction.

With a heading, the second (second-to-last) control point lies on the heading ray at a distance
that is a decision variable; the tangent of a clamped NURBS at u = 0 is (w_1 / w_0) S (V_1 - V_0), so
the direction of motion at t = 0 is the heading whatever the other variables are.  Checked on
random decision vectors, on the front of short searches (several seeds) and on a refined front.
"""
import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.planner import plan
from wmr_pymoo.trajectory import HEADING_MIN_DISTANCE, Trajectory, TrajectoryModel
from wmr_pymoo.world.geometry import PolygonObstacle, rectangle_vertices
from wmr_pymoo.world.scene import Scene

R = RobotParams().radius
START_HEADING, GOAL_HEADING = -np.pi / 4, np.pi / 2


def docked_scene(**kw):
    """A robot docked in a bay open to +x (a wall behind it, one above it), facing -45 degrees, away
    from the goal (which lies at +16 degrees); it must arrive facing a shelf (+90 degrees) 0.1 m in
    front of its footprint."""
    obstacles = (PolygonObstacle("dock back", rectangle_vertices([-0.05, 0.0], [0.1, 1.0])),
                 PolygonObstacle("dock top", rectangle_vertices([0.2, 0.3], [0.4, 0.1])),
                 PolygonObstacle("shelf", rectangle_vertices([2.0, 0.5 + R + 0.1 + 0.05], [0.6, 0.1])))
    args = dict(name="docked", robot=RobotParams(), limits=Limits(v_max=0.3, a_max=0.2, j_max=0.5),
                workspace=(0.0, 2.6, -1.0, 1.2), start=np.array([0.25, 0.0]), goal=np.array([2.0, 0.5]),
                obstacles=obstacles, duration_bounds=(1.0, 20.0), start_heading=START_HEADING,
                goal_heading=GOAL_HEADING)
    args.update(kw)
    return Scene(**args)


def end_directions(tr: Trajectory, rel: float = 1e-4):
    """Heading at t = 0 and t = T read from the motion itself: the direction of p(eps) - p(0) and
    p(T) - p(T - eps) (the robot starts and ends at rest, so the velocity vanishes at both ends and
    only a small displacement shows the direction)."""
    p, eps = tr.derivative(0), rel * tr.T
    d0, d1 = p(eps)[0] - p(0.0)[0], p(tr.T)[0] - p(tr.T - eps)[0]
    return np.arctan2(d0[1], d0[0]), np.arctan2(d1[1], d1[0])


def angle_error(a, b):
    return abs((a - b + np.pi) % (2 * np.pi) - np.pi)


def test_heading_variables_replace_the_coordinates():
    free, headed = TrajectoryModel(docked_scene(start_heading=None, goal_heading=None)), TrajectoryModel(docked_scene())
    assert headed.n_var == free.n_var - 2  # one distance instead of two coordinates, at each end
    # start (0.25, 0) at -45 degrees leaves the box y >= -1 after 1 / sin(45) = sqrt(2) m (x <= 2.6: 3.3 m);
    # the goal ray points back along -90 degrees from (2, 0.5): 1.5 m to y = -1
    assert headed.xl[0] == pytest.approx(HEADING_MIN_DISTANCE * R)
    assert headed.xu[0] == pytest.approx(np.sqrt(2.0))
    k = headed.n_coord - 1
    assert headed.xu[k] == pytest.approx(1.5)


def test_decode_puts_the_control_points_on_the_rays_and_encode_inverts_it():
    model = TrajectoryModel(docked_scene())
    rng = np.random.default_rng(4)
    X = rng.uniform(model.xl, model.xu, size=(50, model.n_var))
    ctrl, h = model.decode(X)
    e0 = np.array([np.cos(START_HEADING), np.sin(START_HEADING)])
    e1 = np.array([np.cos(GOAL_HEADING), np.sin(GOAL_HEADING)])
    np.testing.assert_allclose(ctrl[:, 1] - ctrl[:, 0], X[:, :1] * e0, atol=1e-15)
    np.testing.assert_allclose(ctrl[:, -1] - ctrl[:, -2], X[:, model.n_coord - 1:model.n_coord] * e1, atol=1e-15)
    np.testing.assert_allclose(model.encode(ctrl, h), X, rtol=1e-13, atol=1e-13)


def test_any_decision_vector_leaves_and_arrives_with_the_headings():
    model = TrajectoryModel(docked_scene())
    rng = np.random.default_rng(5)
    for x in rng.uniform(model.xl, model.xu, size=(20, model.n_var)):
        tr = model.trajectory(x)
        s = tr.sample(np.array([0.0, tr.T]))
        assert angle_error(s.theta[0], START_HEADING) < 1e-12 and angle_error(s.theta[1], GOAL_HEADING) < 1e-12
        a0, a1 = end_directions(tr)
        # the displacement over eps turns away from the tangent by O(u(eps)): a small angle
        assert angle_error(a0, START_HEADING) < 1e-3 and angle_error(a1, GOAL_HEADING) < 1e-3


def check_front(trajectories):
    assert trajectories
    for tr in trajectories:
        a0, a1 = end_directions(tr)
        assert angle_error(a0, START_HEADING) < 1e-3, a0
        assert angle_error(a1, GOAL_HEADING) < 1e-3, a1
        s = tr.sample(n=4000)
        assert s.clearance.min() > 0  # and the dense check of the obstacles


@pytest.mark.slow  # a planning run per seed
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_search_front_keeps_the_headings(seed):
    result = plan(docked_scene(), pop_size=40, n_gen=30, seed=seed, refine="none")
    assert result.feasible
    check_front(result.trajectories)


@pytest.mark.slow  # a planning run with refinement
def test_refined_front_keeps_the_headings(small_refine, compiled):  # compiled: 7.3 s CPU against 12.4 s
    result = plan(docked_scene(), pop_size=40, n_gen=30, seed=1, refine="full", refine_options=small_refine)
    assert result.refine_mode == "full" and result.refined is not None
    refined = [t for t in result.trajectories if t.x is None]  # members the refinement produced
    assert refined
    check_front(result.trajectories)
    for tr in refined:  # the refined path's own control points, on the rays
        c = tr.control_points
        for d, heading in ((c[1] - c[0], START_HEADING), (c[-1] - c[-2], GOAL_HEADING)):
            assert np.linalg.norm(d) >= HEADING_MIN_DISTANCE * R * (1 - 1e-6)
            assert angle_error(np.arctan2(d[1], d[0]), heading) < 1e-6
