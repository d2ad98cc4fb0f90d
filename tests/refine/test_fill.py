"""The refinement's time-scaled copies (``Sweep.slowed``, ``Sweep.fill_in``) against time scaling.

Slowing a trajectory by c = T / T' (the same path, every duration times c) divides speeds by c,
accelerations and torques by c^2, jerks by c^3 and multiplies the effort, the integral of squared
torques over a c times longer time, by c / c^4 = c^-3: exact for the inertial torques of the model.
"""
from dataclasses import replace

import numpy as np
import pytest

from wmr_pymoo import WMRProblem
from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.trajectory import Trajectory
from wmr_pymoo.refine import RefineOptions
from wmr_pymoo.refine.starts import straight_line
from wmr_pymoo.refine.sweep import Sweep
from wmr_pymoo.refine.tracks import Candidate
from wmr_pymoo.world.geometry import CircleObstacle
from wmr_pymoo.world.scene import Scene


def field(obstacles=(), **kw):
    return Scene(name="field", robot=RobotParams(), limits=Limits(v_max=0.3, a_max=0.2, j_max=0.5),
                 workspace=(-1.0, 3.0, -2.0, 2.0), start=np.array([0.0, 0.0]), goal=np.array([2.0, 0.0]),
                 obstacles=tuple(obstacles), duration_bounds=(1.0, 20.0), **kw)


def refiner(scene, **options):
    return Sweep(WMRProblem(scene), RefineOptions(factor=2, m=9, **options))


def bent(scene, T):
    """The straight line with its inner control points pushed sideways (so it turns, and both wheel
    torques matter), on the paper's law of travel time T."""
    start = straight_line(scene, 2, T)
    ctrl = start.ctrl.copy()
    ctrl[2:-2, 1] += 0.05 * np.sin(np.linspace(0.0, np.pi, len(ctrl) - 4))
    return ctrl, start.law


def test_a_slowed_copy_is_the_same_motion_in_scaled_time():
    scene = field()
    ref = refiner(scene)
    ctrl, law = bent(scene, 40.0)
    c = 1.3
    ctrl2, law2 = ref.slowed(ctrl, law, c * law.T)
    assert law2.T == pytest.approx(c * law.T, rel=1e-14)
    np.testing.assert_array_equal(ctrl2, ctrl)  # a fixed goal: the path is untouched
    a, b = (Trajectory.from_law(ref.model, k, l) for k, l in ((ctrl, law), (ctrl2, law2)))
    t = np.linspace(0.0, law.T, 301)
    s, s2 = a.sample(t), b.sample(c * t)
    np.testing.assert_allclose([s2.x, s2.y], [s.x, s.y], atol=1e-12)
    np.testing.assert_allclose(s2.v, s.v / c, atol=1e-12)
    np.testing.assert_allclose(s2.acc, s.acc / c ** 2, atol=1e-12)
    np.testing.assert_allclose(s2.jerk, s.jerk / c ** 3, atol=1e-12)
    np.testing.assert_allclose([s2.tau_r, s2.tau_l], [s.tau_r / c ** 2, s.tau_l / c ** 2], atol=1e-12)
    F, ok, _, _ = ref.check(ctrl, law)
    F2, ok2, _, _ = ref.check(ctrl2, law2)
    assert F2[1] == pytest.approx(F[1] / c ** 3, rel=1e-12)
    assert ok and ok2  # slower within every limit, on the same path


def test_a_slowed_copy_is_sheared_to_a_moving_goal_and_keeps_both_headings():
    scene = field(goal_velocity=np.array([0.01, -0.02]), start_heading=0.0, goal_heading=0.3)
    ref = refiner(scene)
    ctrl, law = bent(scene, 40.0)
    ctrl[-1] = scene.goal_at(law.T)
    ctrl2, law2 = ref.slowed(ctrl, law, 52.0)
    shift = scene.goal_at(52.0) - scene.goal_at(40.0)
    np.testing.assert_allclose(ctrl2[-1], scene.goal_at(52.0), atol=1e-14)
    # both heading directions stay: the first two and the last two points move together
    np.testing.assert_array_equal(ctrl2[:2], ctrl[:2])
    np.testing.assert_allclose(ctrl2[-1] - ctrl2[-2], ctrl[-1] - ctrl[-2], atol=1e-14)
    # in between, a shear: point i moves by (i - 1) / (n - 3) of the goal's displacement
    n = len(ctrl)
    w = np.arange(1, n - 1) - 1.0
    np.testing.assert_allclose(ctrl2[1:-1] - ctrl[1:-1], np.outer(w / (n - 3), shift), atol=1e-14)
    # with neither heading, from the start point (fixed) to the goal
    ref = refiner(replace(scene, start_heading=None, goal_heading=None))
    ctrl3, _ = ref.slowed(ctrl, law, 52.0)
    np.testing.assert_allclose(ctrl3 - ctrl, np.outer(np.arange(n) / (n - 1), shift), atol=1e-14)
    # retime keeps the search's paths: only the goal point moves, as the NLP moves it
    ref = refiner(scene, mode="retime")
    ctrl4, _ = ref.slowed(ctrl, law, 52.0)
    np.testing.assert_array_equal(ctrl4[:-1], ctrl[:-1])
    np.testing.assert_allclose(ctrl4[-1], scene.goal_at(52.0), atol=1e-14)


def test_fill_in_spaces_the_copies_and_keeps_only_those_that_pass():
    # a disc crossing the path: in 40 s the robot passes ahead of it (the disc reaches the start-goal
    # line at 28 s, when the robot is past x = 0.9 m), slowed down towards 52 s it runs into it
    disc = CircleObstacle("crossing", np.array([0.9, -1.7]), 0.12, np.array([0.0, 0.06]))
    for obstacles, expect_all in (((), True), ((disc,), False)):
        scene = field(obstacles)
        ref = refiner(scene, fill=0.02)
        ctrl, law = bent(scene, 40.0)
        F0, ok0, _, _ = ref.check(ctrl, law)
        assert ok0
        found = [Candidate(F0[0], F0[1], ctrl, law, "a"), Candidate(52.0, 0.0, ctrl, law, "b")]  # a neighbour at 52 s
        copies = ref.fill_in(found, np.array([0, 1]))
        # 12 s / (0.02 * 40 s) = 15 gaps: 14 copies, evenly spaced
        assert ref.stats.n_copies == 14
        kept_T = np.array([c.T for c in copies])
        if expect_all:
            np.testing.assert_allclose(kept_T, 40.0 + 12.0 * np.arange(1, 15) / 15, rtol=1e-12)
            np.testing.assert_allclose([c.effort for c in copies], F0[1] * (F0[0] / kept_T) ** 3, rtol=1e-10)
        else:
            assert 0 < len(copies) < 14
        for c in copies:  # every copy kept passes the dense check on its own
            assert ref.check(c.ctrl, c.law)[1] and c.name == "a, slowed" and c.law.T == pytest.approx(c.T, rel=1e-12)
        rejected = sorted(set(40.0 + 12.0 * np.arange(1, 15) / 15) - set(np.round(kept_T, 9)))
        for T in rejected:
            assert not ref.check(*ref.slowed(ctrl, law, T))[1]


def test_an_ended_tracks_last_point_is_copied_up_to_the_sweeps_end():
    # a track whose sweep ended at 40 s (``Sweep.ends``) on a sweep that ran to 52 s: its point slowed
    # down at times no more than 0.02 x 40 s = 0.8 s apart, evenly, the last at 52 s itself (15 of them),
    # each effort the point's times (40 / T)^3; none where no track's sweep ended
    scene = field()
    ref = refiner(scene, fill=0.02)
    ctrl, law = bent(scene, 40.0)
    F0, ok0, _, _ = ref.check(ctrl, law)
    assert ok0
    point = Candidate(F0[0], F0[1], ctrl, law, "a")
    ref.found, ref.sweep_end = [point], 52.0
    assert ref.ended_copies() == []
    ref.ends = [point]
    copies = ref.ended_copies()
    T = np.array([c.T for c in copies])
    np.testing.assert_allclose(T, 40.0 + 12.0 * np.arange(1, 16) / 15, rtol=1e-12)
    assert T[-1] == pytest.approx(52.0, rel=1e-12) and np.max(np.diff(np.r_[40.0, T])) <= 0.8 + 1e-9
    np.testing.assert_allclose([c.effort for c in copies], F0[1] * (F0[0] / T) ** 3, rtol=1e-10)
    assert all(c.solution is None and c.name == "a, slowed" for c in copies) and ref.stats.n_copies == 15


def test_no_gap_is_solved_from_an_ended_tracks_copies():
    # an ended track's point at 40 s, its copies up to 52 s, and another track's member at 50 s needing
    # a tenth of the point slowed down to 50 s: without the copies the gap (40 s, 50 s) would be solved
    # in (the copy needs more than GAP_RATIO times the member's effort); with them, the gap next to the
    # member is a copy's (no solution to carry from), so no gap solve is made there
    from types import SimpleNamespace
    from wmr_pymoo.refine.starts import Start
    from wmr_pymoo.refine.tracks import Outcome, SolveStatus, Track

    scene = field()
    for with_copies in (True, False):
        ref = refiner(scene, fill=0.02)
        asked = []
        ref._solve = lambda sweep, kind, track, T=None, **kw: asked.append(T) or Outcome(SolveStatus.FAILED)
        ctrl, law = bent(scene, 40.0)
        F0 = ref.check(ctrl, law)[0]
        track = Track(Start("a", ctrl, law))
        point = Candidate(F0[0], F0[1], ctrl, law, "a", SimpleNamespace(ctrl=ctrl, law=law), track)
        other = Candidate(50.0, 0.1 * F0[1] * (F0[0] / 50.0) ** 3, ctrl, law, "b", SimpleNamespace(), Track(track.start))
        ref.found, ref.sweep_end = [point, other], 52.0
        ref.ends = [point] if with_copies else []
        extra = ref.ended_copies()
        assert (len(extra) == 15) is with_copies
        ref.split_gaps(40.0, extra)
        assert ref.stats.n_split == (0 if with_copies else 1) and asked == ([] if with_copies else [45.0, 45.0])
