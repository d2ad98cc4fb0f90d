"""The tracked-obstacle example (examples/scenes/tracked_obstacle.toml) plans at the default settings,
and every written front member keeps clear of the walking person in continuous time: checked
independently of the planner's own dense re-check, on a grid 20x denser than the export, against
the recorded samples interpolated here with np.interp."""
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.planner import plan

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.slow  # a default run with the refinement: 50-170 s on the shared machine
def test_the_tracked_obstacle_example_plans_at_the_default_settings_clear_of_the_person():
    r = plan(ROOT / "examples" / "scenes" / "tracked_obstacle.toml", seed=1)
    assert r.feasible
    scene = r.problem.scene
    person = next(ob for ob in scene.obstacles if ob.name == "person")
    tr, R = person.track, scene.robot.radius
    for traj in r.trajectories:
        s = traj.sample(n=40_000)
        centre = np.column_stack([np.interp(s.t, tr.t, tr.xy[:, 0]), np.interp(s.t, tr.t, tr.xy[:, 1])])
        gap = np.hypot(s.x - centre[:, 0], s.y - centre[:, 1]) - person.radius - R
        assert gap.min() > 0.0
    # the person is in the way: the fastest plan comes within a few centimetres of it
    fastest = min(r.trajectories, key=lambda t: t.T)
    s = fastest.sample(n=40_000)
    centre = np.column_stack([np.interp(s.t, tr.t, tr.xy[:, 0]), np.interp(s.t, tr.t, tr.xy[:, 1])])
    assert (np.hypot(s.x - centre[:, 0], s.y - centre[:, 1]) - person.radius - R).min() < 0.1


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


@pytest.mark.slow  # a small search and the refinement: 60-130 s on the shared machine
def test_a_plan_past_a_turning_arm_keeps_clear_of_it_at_every_instant(tmp_path):
    # independent of the planner: the arm rebuilt at each dense time from its samples (rectangle_vertices
    # at the interpolated angle), the robot's distance to it by the exact NumPy polygon distance
    from wmr_pymoo.world.geometry import PolygonObstacle, rectangle_vertices
    t = np.linspace(0.0, 10.0, 21)
    (tmp_path / "arm.csv").write_text("t,x,y,heading\n" + "".join(f"{a!r},2.0,1.0,{0.4 * a!r}\n" for a in t.tolist()))
    (tmp_path / "s.toml").write_text(TURNING)
    r = plan(tmp_path / "s.toml", pop_size=30, n_gen=30, seed=1)
    assert r.feasible and r.problem.scene.obstacles[0].turning
    R = r.problem.scene.robot.radius
    for traj in r.trajectories:
        s = traj.sample(n=4000)
        angle = np.degrees(np.interp(s.t, t, 0.4 * t))
        gap = [PolygonObstacle("arm", rectangle_vertices([2.0, 1.0], (1.2, 0.1), a)).signed_distance(np.array([[x, y]]))[0]
               for a, x, y in zip(angle, s.x, s.y)]
        assert min(gap) > R
