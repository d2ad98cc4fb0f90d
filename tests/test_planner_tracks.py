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
