"""The refinement NLP's workspace-wall rows (issue 32, item 4): one row per wall and sample,
x - x_min - need, x_max - x - need, y - y_min - need, y_max - y - need, ``need`` = R + the
clearance margin + the sample's between-samples reach, as an obstacle's row has it; their values
against the same quantities computed by the NumPy model (``physics.wall_distances`` on
``TrajectoryModel``'s positions and speeds); none unless asked for."""
import casadi as ca
import numpy as np
import pytest

from wmr_pymoo.model.physics import wall_distances
from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.refine.nlp import DEFAULT_MARGINS
from wmr_pymoo.refine.nlp.formulation import _SMOOTH_MAX, WALLS, NLPFormulation, scene_parameters
from wmr_pymoo.refine.starts import refined_weights
from wmr_pymoo.trajectory import TrajectoryModel
from wmr_pymoo.world.geometry import CircleObstacle
from wmr_pymoo.world.scene import Scene

R = 0.22
LIMITS = Limits(v_max=0.3, a_max=0.2, j_max=0.5)


def scene(edge="wall", y=0.5, obstacles=()):
    return Scene(name="walls", robot=RobotParams(radius=R), limits=LIMITS, workspace=(0.0, 3.0, 0.0, 2.0),
                 start=np.array([0.5, y]), goal=np.array([2.5, y]), obstacles=tuple(obstacles), workspace_edge=edge)


def rows_of(nlp, ctrl, law, margins):
    """The NLP's per-sample rows (S m, rows per sample) at a trajectory, by CasADi."""
    g = ca.Function("g", [nlp._x, nlp._p], [nlp._g])
    p = np.concatenate([[law.T], ctrl[1:-1].T.ravel(), scene_parameters(nlp.scene), margins])
    values = np.asarray(g(nlp.pack(ctrl, law), p)).ravel()
    n = nlp._n_span_rows // nlp.m
    return values[:n * nlp.S * nlp.m].reshape(nlp.S * nlp.m, n)


def test_wall_rows_equal_the_numpy_models_distances_minus_the_clearance_need():
    sc = scene(obstacles=(CircleObstacle("post", np.array([1.5, 1.2]), 0.2),))
    S, m = 8, 9
    weights = refined_weights(sc, 2)
    nlp = NLPFormulation(sc, S, weights, m=m, walls=WALLS)
    assert nlp.walls == ("x_min", "x_max", "y_min", "y_max")
    rng = np.random.default_rng(3)
    ctrl = np.column_stack([np.linspace(0.5, 2.5, S + 3), 0.5 + rng.uniform(-0.2, 0.2, S + 3)])
    ctrl[0], ctrl[-1] = sc.start, sc.goal
    law = PiecewiseLaw.from_durations(rng.uniform(1.0, 3.0, S))
    margins = np.array(DEFAULT_MARGINS, dtype=float)
    margins[4] = 0.013
    rows = rows_of(nlp, ctrl, law, margins)
    walls = rows[:, -4:]  # after the 5 limits and the post's row
    # the NumPy side: positions and speeds at the same local times of every span
    model = TrajectoryModel(sc, n_samples=S * m, spans=(S, weights))
    b = model.sample_law(ctrl, law)
    pos, v = b.pos[0].reshape(-1, 2), b.kin.v[0]  # (S m, 2), (S, m)
    dt = law.h / (m - 1)
    e2 = (_SMOOTH_MAX * LIMITS.v_max) ** 2
    upper = lambda x, y: 0.5 * (x + y + np.sqrt((x - y) ** 2 + e2))  # noqa: E731  (the rows' smooth max)
    before = np.concatenate([v[:, :1], v[:, :-1]], axis=1)  # an end sample is its own outer neighbour
    after = np.concatenate([v[:, 1:], v[:, -1:]], axis=1)
    reach = 0.5 * dt[:, None] * upper(before, upper(v, after)) + LIMITS.a_max * dt[:, None] ** 2 / 8
    need = R + margins[4] + reach.ravel()
    want = np.column_stack(wall_distances(pos[:, 0], pos[:, 1], sc.workspace)) - need[:, None]
    np.testing.assert_allclose(walls, want, rtol=0, atol=1e-10)
    # the obstacle's row shares the need: its value plus the need is the distance to the post
    np.testing.assert_allclose(rows[:, 5] + need, np.hypot(pos[:, 0] - 1.5, pos[:, 1] - 1.2) - 0.2, atol=1e-10)


def test_without_walls_asked_there_are_no_wall_rows():
    # the default: none (the sweep asks for all four once a result comes too near a wall)
    S, m = 4, 5
    open_nlp = NLPFormulation(scene("open"), S, refined_weights(scene("open"), 1), m=m)
    walled = NLPFormulation(scene(), S, refined_weights(scene(), 1), m=m, walls=WALLS)
    assert open_nlp.walls == () and NLPFormulation(scene(), S, refined_weights(scene(), 1), m=m).walls == ()
    assert walled._g.shape[0] - open_nlp._g.shape[0] == 4 * S * m
    with pytest.raises(ValueError, match="walls: expected names among x_min"):
        NLPFormulation(scene(), S, refined_weights(scene(), 1), m=m, walls=("left",))


def test_the_wall_rows_bounds_follow_the_optional_limits_and_the_obstacles():
    # per sample: 3 squared rows (<= 1), 2 torques and the optional limits' rows in [-1, 1], then
    # the clearance form d - need >= 0 of the obstacle and of the four walls
    from dataclasses import replace
    sc = replace(scene(obstacles=(CircleObstacle("post", np.array([1.5, 1.2]), 0.2),)),
                 robot=RobotParams(radius=R, wheel_speed_max=3.0), limits=replace(LIMITS, omega_max=0.5))
    S, m = 4, 5
    nlp = NLPFormulation(sc, S, refined_weights(sc, 1), m=m, walls=WALLS)
    n_opt = 2 + 1  # both wheels' speeds, the turn rate
    per = nlp._n_span_rows // m
    assert per == 5 + n_opt + 1 + 4
    lo, hi = nlp._lbg[:per], nlp._ubg[:per]
    np.testing.assert_array_equal(lo, [-np.inf] * 3 + [-1.0] * (2 + n_opt) + [0.0] * 5)
    np.testing.assert_array_equal(hi, [1.0] * (5 + n_opt) + [np.inf] * 5)


@pytest.mark.slow  # a planning run (search and refinement): the slow lane
def test_the_refinement_adds_the_wall_rows_when_a_result_comes_too_near_a_wall(small_refine):
    # a post whose underside leaves the centre at most 0.40 - R = 0.18 m above the bottom edge: the
    # way under it (shorter) puts the footprint 4 cm through the wall, the way over is clear.  The NLP
    # without the walls' rows, from the straight line through the post, takes the way under; the check
    # refuses it, the NLP is made again with the rows, and every written member keeps its footprint in
    from wmr_pymoo.planner import plan, verify
    sc = Scene(name="post", robot=RobotParams(radius=R), limits=Limits(v_max=0.5, a_max=0.5, j_max=2.0),
               workspace=(0.0, 4.0, 0.0, 3.0), start=np.array([0.6, 0.3]), goal=np.array([3.4, 0.3]),
               obstacles=(CircleObstacle("post", np.array([2.0, 0.6]), 0.2),), segments=4,
               duration_bounds=(1.0, 20.0))
    result = plan(sc, pop_size=40, n_gen=30, seed=1, refine="full", refine_options=small_refine)
    info = result.summary["stages"]["refine"]
    assert info["wall_rerun"] and info["n_wall_checks_failed"] > 0
    assert info["nlp_walls"] == ["x_min", "x_max", "y_min", "y_max"]
    assert result.trajectories
    for tr in result.trajectories:
        assert tr.model.wall_gap(tr.derivative(0)(np.linspace(0.0, tr.T, 4000))).min() >= 0.0
        assert verify(tr)["feasible"]
