"""The wheel-speed, turn-rate and motor limits (issue 33 item 2) in the search's model and in ``verify``:
present only when their keys are, each column the independent computation of its ratio, the other
columns unchanged to the bit, and the dense check judging them against the limits themselves."""
from dataclasses import replace

import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.model.timelaw import PiecewiseLaw
from wmr_pymoo.trajectory import Trajectory, TrajectoryModel, verify
from wmr_pymoo.trajectory.model import CONSTRAINT_NAMES_KINEMATIC, LIMIT_MARGIN
from wmr_pymoo.world.geometry import CircleObstacle
from wmr_pymoo.world.scene import Scene

LIMITS = Limits(v_max=0.3, a_max=0.2, j_max=0.5)
ROBOT = RobotParams()  # the paper's: r = 0.15 m, b = 0.05 m, tau_max = 1 N*m


def scene(robot=ROBOT, limits=LIMITS, obstacles=()):
    return Scene(name="field", robot=robot, limits=limits, workspace=(-1.0, 3.0, -2.0, 2.0),
                 start=np.array([0.0, 0.0]), goal=np.array([2.0, 0.0]), obstacles=tuple(obstacles))


LIMITED = dict(robot=replace(ROBOT, wheel_speed_max=1.5, motor_no_load_speed=2.5),
               limits=replace(LIMITS, omega_max=0.4))


def curved(model, T=14.0):
    """A trajectory that turns both ways (an S through (1, +-0.5)) under the paper's law."""
    S = model.curve.n_spans
    x = np.linspace(0.0, 2.0, S + 3)
    ctrl = np.column_stack([x, 0.5 * np.sin(np.pi * x)])
    return Trajectory.from_law(model, ctrl, PiecewiseLaw.from_durations(np.full(S, T / S)))


def test_absent_keys_give_no_constraint_and_present_ones_leave_the_others_unchanged():
    plain = TrajectoryModel(scene(obstacles=[CircleObstacle("c", np.array([1.0, 1.5]), 0.2)]))
    # the scene's edge is a wall (a Scene's default): the workspace column follows the clearances
    assert plain.constraint_names == CONSTRAINT_NAMES_KINEMATIC + ("clearance:c", "workspace")
    limited = TrajectoryModel(scene(obstacles=[CircleObstacle("c", np.array([1.0, 1.5]), 0.2)], **LIMITED))
    assert limited.constraint_names == CONSTRAINT_NAMES_KINEMATIC + ("wheel_speed", "turn_rate", "motor", "clearance:c",
                                                                     "workspace")
    X = np.random.default_rng(2).uniform(plain.xl, plain.xu, (12, plain.n_var))
    a, b = plain.evaluate(X), limited.evaluate(X)
    assert a.F.tobytes() == b.F.tobytes()
    assert a.G[:, :4].tobytes() == b.G[:, :4].tobytes() and a.G[:, 4:].tobytes() == b.G[:, 7:].tobytes()


def test_each_new_column_is_the_log_of_its_largest_ratio_with_the_margin():
    model = TrajectoryModel(scene(**LIMITED), n_samples=60)
    X = np.random.default_rng(5).uniform(model.xl, model.xu, (6, model.n_var))
    G = model.evaluate(X).G
    s = model.sample(X)
    n, r, robot = len(X), ROBOT.wheel_radius, LIMITED["robot"]
    v, w = s.kin.v.reshape(n, -1), s.kin.omega.reshape(n, -1)
    tau_r, tau_l = s.tau_r.reshape(n, -1), s.tau_l.reshape(n, -1)
    # written out here: the wheels turn at (v +- b omega) / r; the motor's load is |tau| / tau_stall
    # + |omega_w| / omega_nl, tau_stall = tau_max
    right, left = (v + 0.05 * w) / r, (v - 0.05 * w) / r
    wheel = np.maximum(np.abs(right), np.abs(left)).max(axis=1) / 1.5
    turn = np.abs(w).max(axis=1) / 0.4
    motor = np.maximum(np.abs(tau_r) / 1.0 + np.abs(right) / 2.5, np.abs(tau_l) / 1.0 + np.abs(left) / 2.5).max(axis=1)
    for col, ratio in zip((4, 5, 6), (wheel, turn, motor)):
        np.testing.assert_allclose(G[:, col], np.log(ratio * (1 + LIMIT_MARGIN)), rtol=1e-12, atol=1e-12)
    assert robot.tau_max == 1.0


def test_a_straight_run_turns_both_wheels_at_v_over_r():
    model = TrajectoryModel(scene())
    S = model.curve.n_spans
    ctrl = np.column_stack([np.linspace(0.0, 2.0, S + 3), np.zeros(S + 3)])
    t = Trajectory.from_law(model, ctrl, PiecewiseLaw.from_durations(np.full(S, 4.0)))
    s = t.sample(n=500)
    assert np.all(s.omega == 0.0)  # collinear control points: the cross product vanishes exactly
    np.testing.assert_allclose(s.omega_right, s.v / 0.15, rtol=1e-15)
    np.testing.assert_array_equal(s.omega_right, s.omega_left)
    right, left = t.wheel_speeds(s.t)
    np.testing.assert_array_equal(right, s.omega_right)


def test_verify_judges_the_wheels_on_the_dense_grid_against_the_limits_themselves():
    model = TrajectoryModel(scene(**LIMITED))
    t = curved(model)
    check = verify(t)
    dense = t.sample(n=check["n_samples"] * 4)
    # independently: the largest wheel speed on a uniform grid 4 times as fine as the check's, over the
    # limit; the check's grid may miss the peak by its sampling error, (pi / 40)^2 / 8 of the curvature's
    # swing (4e-5 at most here: 20 times 21 samples per span; 1.5e-5 found)
    peak = np.maximum(np.abs(dense.omega_right), np.abs(dense.omega_left)).max()
    assert check["constraints"]["wheel_speed"] == pytest.approx(np.log(peak / 1.5), abs=4e-5)
    assert check["constraints"]["turn_rate"] == pytest.approx(np.log(np.abs(dense.omega).max() / 0.4), abs=4e-5)
    # with every other limit far away, a wheel-speed limit just below the peak fails the check and one
    # just above it passes (the check has no margin)
    for factor, ok in ((0.999, False), (1.001, True)):
        robot = replace(ROBOT, tau_max=1e4, wheel_speed_max=peak * factor)
        m = TrajectoryModel(scene(robot=robot, limits=Limits(v_max=10.0, a_max=10.0, j_max=10.0)))
        check = verify(Trajectory.from_law(m, t.control_points, t.law))
        assert check["feasible"] is ok and (check["constraints"]["wheel_speed"] <= 0) is ok


def test_every_limit_is_declared_once_with_its_kind_and_time_power():
    # a limit column without an entry would get no NLP margin and no time-scaling law
    from wmr_pymoo.trajectory.model import CONSTRAINT_NAMES_OPTIONAL, LIMIT_KIND

    assert tuple(LIMIT_KIND) == CONSTRAINT_NAMES_KINEMATIC + CONSTRAINT_NAMES_OPTIONAL
    # each kinematic limit is its own kind; a ratio of a speed scales as 1/c, of an acceleration as
    # 1/c^2, of a jerk as 1/c^3, of a torque (inertia times acceleration) as 1/c^2
    assert {n: LIMIT_KIND[n] for n in CONSTRAINT_NAMES_KINEMATIC} == {
        "speed": ("speed", 1.0), "acceleration": ("acceleration", 2.0), "jerk": ("jerk", 3.0),
        "torque": ("torque", 2.0)}
    assert all(kind in CONSTRAINT_NAMES_KINEMATIC for kind, _ in LIMIT_KIND.values())
