"""The tracked-obstacle example (examples/scenes/tracked_obstacle.toml) plans, and every written front
member keeps clear of the walking person in continuous time: checked independently of the planner's
own dense re-check, against the recorded samples interpolated here with np.interp, on 4,000 times
with the between-samples bound (neither robot nor person moves more than (v_max + the track's top
speed) dt / 2 from a sample).  The example at the default settings is measured by
benchmarks/bench_robot_scenes.py."""
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.planner import plan

ROOT = Path(__file__).resolve().parent.parent
N_CHECK = 4000


def centre(traj, n=N_CHECK):
    """The robot's centre at n uniform times: (t (n,) s, x (n,) m, y (n,) m).  The positions are
    ``traj.sample(n=n)``'s to the bit (its times within 1e-14 s of these), without its clearance queries
    against the tracks, which cost most of its time."""
    t = np.linspace(0.0, traj.T, n)
    x, y = traj.derivative(0)(t).T
    return t, x, y


def clear_in_continuous_time(gap, t, v_max, obstacle_speed):
    """Whether sampled gaps (m) at the uniform times t (s) keep the shapes apart between samples too."""
    dt = float(t[1] - t[0])
    return gap.min() > 0.5 * dt * (v_max + obstacle_speed)


@pytest.mark.slow  # a search and the light refinement
def test_the_tracked_obstacle_example_plans_clear_of_the_person(small_refine, compiled):
    r = plan(ROOT / "examples" / "scenes" / "tracked_obstacle.toml", seed=1, pop_size=40, n_gen=40,
             refine_options=small_refine)
    assert r.feasible and all(t.x is None for t in r.trajectories)  # refined members
    scene = r.problem.scene
    person = next(ob for ob in scene.obstacles if ob.name == "person")
    tr, R = person.track, scene.robot.radius
    for traj in r.trajectories:
        t, x, y = centre(traj)
        px, py = np.interp(t, tr.t, tr.xy[:, 0]), np.interp(t, tr.t, tr.xy[:, 1])
        gap = np.hypot(x - px, y - py) - person.radius - R
        assert clear_in_continuous_time(gap, t, scene.limits.v_max, person.max_speed)
    # the person is in the way: the fastest plan comes within a few centimetres of it
    fastest = min(r.trajectories, key=lambda t: t.T)
    t, x, y = centre(fastest)
    px, py = np.interp(t, tr.t, tr.xy[:, 0]), np.interp(t, tr.t, tr.xy[:, 1])
    assert (np.hypot(x - px, y - py) - person.radius - R).min() < 0.1


TURNING = """name = "turnstile"
length_unit = "m"
start = [0.3, 1.0]
goal = [3.7, 1.0]

[workspace]
x = [0.0, 4.0]
y = [0.0, 2.0]

[robot]
preset = "turtlebot3_burger"

[[obstacles]]
name = "arm"
kind = "rectangle"
size = [1.2, 0.1]
track = "arm.csv"  # turns about (2, 1) at 0.4 rad/s for 10 s, then stands
"""


@pytest.mark.slow  # a small search and the light refinement
def test_a_plan_past_a_turning_arm_keeps_clear_of_it_at_every_instant(tmp_path, small_refine, compiled):
    # independent of the planner: the arm's rectangle at each dense time from its samples (the angle
    # interpolated here), the robot's distance to it by the closed form of a box in its own frame
    t = np.linspace(0.0, 10.0, 21)
    (tmp_path / "arm.csv").write_text("t,x,y,heading\n" + "".join(f"{a!r},2.0,1.0,{0.4 * a!r}\n" for a in t.tolist()))
    (tmp_path / "s.toml").write_text(TURNING)
    r = plan(tmp_path / "s.toml", pop_size=30, n_gen=30, seed=1, refine_options=small_refine)
    assert r.feasible and r.problem.scene.obstacles[0].turning
    scene = r.problem.scene
    R, arm = scene.robot.radius, scene.obstacles[0]
    for traj in r.trajectories:
        ts, x, y = centre(traj)
        a = np.interp(ts, t, 0.4 * t)
        dx, dy = x - 2.0, y - 1.0
        qx = np.abs(np.cos(a) * dx + np.sin(a) * dy) - 0.6  # the arm's frame: half length 0.6 m
        qy = np.abs(-np.sin(a) * dx + np.cos(a) * dy) - 0.05  # half width 0.05 m
        gap = np.hypot(np.maximum(qx, 0.0), np.maximum(qy, 0.0)) + np.minimum(np.maximum(qx, qy), 0.0) - R
        assert clear_in_continuous_time(gap, ts, scene.limits.v_max, arm.max_speed)
