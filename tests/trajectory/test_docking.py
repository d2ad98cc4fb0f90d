"""Straight stretches at the ends (``goal_approach``, ``start_departure``): the geometry of the
search's representation against independent computations, the dense check's heading error, the
cusp check, and the refinement NLP's rows."""
import casadi as ca
import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.refine.nlp.formulation import NLPFormulation
from wmr_pymoo.refine.starts import from_decision_vector, refined_weights, straight_line
from wmr_pymoo.trajectory import HEADING_MIN_DISTANCE, Trajectory, TrajectoryModel
from wmr_pymoo.trajectory.verification import verify
from wmr_pymoo.world.scene import DOCKING_TOLERANCE, Scene

R = RobotParams().radius
L_GOAL, L_START = 0.3, 0.25


def uturn(**kw):
    """Start (0.5, 1) to goal (2.5, 1), arriving facing -x (opposite to the straight line's direction:
    a U-turn) after a 0.3 m approach; with ``departure`` leaving facing +y after 0.25 m."""
    args = dict(name="uturn", robot=RobotParams(), limits=Limits(v_max=0.3, a_max=0.2, j_max=0.5),
                workspace=(0.0, 3.5, 0.0, 2.0), start=np.array([0.5, 1.0]), goal=np.array([2.5, 1.0]),
                segments=6, weights=(1, 2, 2, 1, 2, 2, 1, 2, 1), duration_bounds=(1.0, 20.0),
                goal_heading=np.pi, goal_approach=L_GOAL)
    args.update(kw)
    return Scene(**args)


def departing():
    return uturn(start_heading=np.pi / 2, start_departure=L_START)


def random_paths(model, n, seed):
    return np.random.default_rng(seed).uniform(model.xl, model.xu, size=(n, model.n_var))


def test_the_stretch_takes_three_coordinates_per_end():
    free = TrajectoryModel(uturn(goal_heading=None, goal_approach=None))
    assert TrajectoryModel(uturn()).n_var == free.n_var - 3  # three distances for three points (x, y)
    assert TrajectoryModel(departing()).n_var == free.n_var - 6
    # the goal ray runs +x from (2.5, 1) to the box's edge x = 3.5: 1 m; the decoded distances are
    # sorted and spread by d_min, so each variable ranges over [d_min, 1 - 2 d_min]
    m = TrajectoryModel(uturn())
    d_min = HEADING_MIN_DISTANCE * R
    assert m.xu[m._dock_columns("goal")] == pytest.approx(np.full(3, 1.0 - 2 * d_min))


@pytest.mark.parametrize("scene", [uturn(), departing()], ids=["approach", "approach+departure"])
def test_decoded_end_spans_lie_on_the_rays_in_order(scene):
    model = TrajectoryModel(scene)
    X = random_paths(model, 200, 3)
    ctrl, h = model.decode(X)
    d_min = HEADING_MIN_DISTANCE * R
    for which, (idx, e, _) in model.docks.items():
        end = ctrl[:, 0] if which == "start" else ctrl[:, -1]
        D = ctrl[:, [i + 1 for i in idx]] - end[:, None]
        np.testing.assert_allclose(D[..., 0] * e[1] - D[..., 1] * e[0], 0.0, atol=1e-15)  # on the ray
        along = D @ e
        assert np.all(along[:, 0] >= d_min) and np.all(np.diff(along, axis=1) >= d_min * (1 - 1e-12))
    # encode inverts decode up to the order of a stretch's three variables (decode sorts them)
    again = model.decode(model.encode(ctrl, h))[0]
    np.testing.assert_allclose(again, ctrl, atol=1e-13)


def test_end_span_length_and_straightness_against_dense_samples():
    """The last span is the segment from P(S - 1) to the goal, traversed forward: its length (from the
    basis values at the knot) equals the chord length of 4001 points of the span, none of them off
    the ray, each heading exactly the goal's."""
    model = TrajectoryModel(uturn())
    X = random_paths(model, 20, 8)
    ctrl, _ = model.decode(X)
    lengths = model.end_span_length(ctrl, "goal")
    S = model.curve.n_spans
    u = np.linspace(S - 1, S, 4001)
    for c, length in zip(ctrl, lengths):
        P, dP = model.curve.evaluate_at(c, u, order=1)[:2]
        assert np.sum(np.linalg.norm(np.diff(P, axis=0), axis=1)) == pytest.approx(length, rel=1e-9)
        np.testing.assert_allclose(P[:, 1], 1.0, atol=1e-14)  # on the line y = 1
        assert np.all(np.arctan2(dP[:, 1], dP[:, 0]) ** 2 > (np.pi - 1e-12) ** 2)  # heading +-pi: facing -x
    # the search's constraint is ln(L / length): feasible exactly when the span is L long or more
    G = model.evaluate(X).G[:, model.constraint_names.index("approach")]
    np.testing.assert_allclose(G, np.log(L_GOAL / lengths), rtol=1e-12)
    assert np.any(G > 0) and np.any(G < 0)


def test_dense_check_measures_the_heading_error_over_the_stretch():
    """On any decision vector whose end span is at least L long the dense check's heading error over
    the stretch is rounding (< 1e-9 rad); where it is shorter the check sees the turn before it, and
    agrees with an independent measurement on 20,000 samples of the trajectory."""
    model = TrajectoryModel(uturn())
    X = random_paths(model, 16, 11)
    G = model.evaluate(X).G[:, model.constraint_names.index("approach")]
    assert 3 <= np.sum(G <= 0) <= 13  # both kinds among them
    for x, g in zip(X, G):
        tr = model.trajectory(x)
        dense = verify(tr)["constraints"]["approach"]
        s = tr.sample(n=20000)
        p = np.column_stack([s.x, s.y])
        arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(p, axis=0), axis=1))])
        err = np.abs(np.angle(np.exp(1j * (s.theta[arc[-1] - arc <= L_GOAL] - np.pi)))).max()
        if g <= 0:
            assert dense < np.log(1e-9 / DOCKING_TOLERANCE) and err < 1e-9
        else:  # the dense check errs on the safe side (it also includes the first sample beyond L)
            assert np.exp(dense) * DOCKING_TOLERANCE >= err - 1e-3


def test_a_cusp_on_a_line_is_caught():
    """A path along y = 1 to x = 2.8 and back to the goal (2.5, 1) has omega = 0 throughout (P' x P''
    vanishes on a line) but its tangent flips by pi at x = 2.8: the heading-jump check reports about
    pi; a path that turns round through y = 1.5 does not jump (its change is omega's integral)."""
    scene = uturn()
    model = TrajectoryModel(scene, spans=(6, scene.weights))
    law = PiecewiseLaw.from_durations(np.full(6, 5.0))
    line = np.array([[0.5, 1], [1.2, 1], [2.0, 1], [2.8, 1], [2.8, 1], [2.8, 1], [2.7, 1], [2.6, 1], [2.5, 1.0]])
    j = verify(Trajectory.from_law(model, line, law))["constraints"]["heading_jump"]
    assert np.exp(j) * DOCKING_TOLERANCE == pytest.approx(np.pi, abs=0.05)
    loop = line.copy()
    loop[3:6] = [[2.9, 1.0], [3.2, 1.5], [2.9, 1.6]]
    loop[6:8] = [[2.4, 1.2], [2.8, 1.0]]
    assert verify(Trajectory.from_law(model, loop, law))["constraints"]["heading_jump"] < np.log(1e-3 / DOCKING_TOLERANCE)


def _rows(scene, ctrl, law, factor):
    S = scene.segments * factor
    f = NLPFormulation(scene, S, refined_weights(scene, factor), m=5)
    x = f.pack(ctrl, law)
    from wmr_pymoo.refine.nlp.formulation import scene_parameters
    g = ca.Function("g", [f._x, f._p], [f._g])(x, np.concatenate([[0.0], np.zeros(2 * (S + 1)), scene_parameters(scene),
                                                                  np.zeros(5)]))
    return np.asarray(g).ravel(), f._lbg, f._ubg


@pytest.mark.parametrize("factor", [2, 3])
def test_nlp_rows_hold_at_a_refined_search_member_and_fail_off_the_ray(factor):
    """The NLP's stretch rows (the refined end spans' control points on the ray, in order, the span
    end L or more away) hold at the knot-refined trajectory of a decision vector whose end span is
    long enough, and fail when a stretch control point is moved off the ray or the span shortened."""
    scene = uturn()
    model = TrajectoryModel(scene)
    X = random_paths(model, 200, 5)
    x = X[np.argmin(model.evaluate(X).G[:, model.constraint_names.index("approach")])]
    start = from_decision_vector(model, x, factor, "member")
    g, lo, hi = _rows(scene, start.ctrl, start.law, factor)
    k = 2 * (factor + 2) + 1  # the stretch's rows are the last: (cross, order) per point, then the length
    assert np.all(g[-k:] >= lo[-k:] - 1e-12) and np.all(g[-k:] <= hi[-k:] + 1e-12)
    off = start.ctrl.copy()
    off[-3, 1] += 0.01  # a stretch point 1 cm off the line y = 1
    g2, _, _ = _rows(scene, off, start.law, factor)
    assert np.any(np.abs(g2[-k:][0:-1:2]) > 1e-3)
    # the straight-line start puts the search layout's end span 1.1 L long: its length row holds
    line = straight_line(scene, factor, 20.0)
    g3, lo3, _ = _rows(scene, line.ctrl, line.law, factor)
    assert g3[-1] == pytest.approx(1.1 * L_GOAL, rel=1e-9) and g3[-1] >= lo3[-1]
