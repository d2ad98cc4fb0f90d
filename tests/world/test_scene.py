"""A Scene built directly is validated like a scenario file (issue 13, item 12): one ValueError line
naming the field and the value."""
import numpy as np
import pytest

from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices
from wmr_pymoo.world.scene import Scene

BASE = dict(name="s", robot=RobotParams(), limits=Limits(0.5, 0.5, 0.5), workspace=(0.0, 5.0, 0.0, 5.0),
            start=np.array([1.0, 1.0]), goal=np.array([4.0, 4.0]))


def _scene(**kw):
    return Scene(**{**BASE, **kw})


@pytest.mark.parametrize("kw,message", [
    (dict(duration_bounds=(-1.0, 2.0)), "duration_bounds[0]: expected a number in [0.001, 100000] s (got -1.0)"),
    (dict(duration_bounds=(2.0, 1.0)), "duration_bounds: expected (h_min, h_max) with h_min < h_max (s) (got (2.0, 1.0))"),
    (dict(workspace=(5.0, 0.0, 0.0, 5.0)), "workspace: expected (x_min, x_max, y_min, y_max)"),
    (dict(workspace=(0.0, 5.0, 0.0)), "workspace: expected 4 numbers (got (0.0, 5.0, 0.0))"),
    (dict(start=np.array([np.nan, 1.0])), "start[0]: expected a finite number (got nan)"),
    (dict(goal=np.array([1.0, 2.0, 3.0])), "goal: expected 2 numbers (got [1.0, 2.0, 3.0])"),
    (dict(goal_velocity=np.array([1e4, 0.0])), "goal_velocity[0]: expected a number in [-1000, 1000] m/s"),
    (dict(segments=0), "segments: expected an integer in [1, 100000] (got 0)"),
    (dict(segments=5), "weights: expected 8 numbers"),  # the default weights are for 4 segments
    (dict(weights=(1.0,) * 6 + (0.0,)), "weights[6]: expected a number in [0.001, 1000]"),
    (dict(name=""), "name: expected a non-empty string (got '')"),
    (dict(robot={"mass": 5.0}), "robot: expected a RobotParams"),
    (dict(obstacles=[CircleObstacle("c", np.array([2.0, 2.0]), 0.1)]), "obstacles: expected a tuple of obstacles"),
    (dict(obstacles=(CircleObstacle("c", np.array([2.0, 2.0]), 0.1),) * 2), "obstacles: obstacle names must be unique (got 'c')"),
    (dict(obstacles=(CircleObstacle("c", np.array([2.0, 2.0]), -0.1),)), "obstacles[0].radius: expected a number in [0.0001, 100000] m"),
    (dict(obstacles=(PolygonObstacle("p", rectangle_vertices([2.0, 1e155], [1.0, 1.0])),)),
     "obstacles[0].vertices: expected finite coordinates in [-100000, 100000] m"),
])
def test_bad_scene_fields(kw, message):
    with pytest.raises(ValueError) as err:
        _scene(**kw)
    assert str(err.value).startswith(message) and "\n" not in str(err.value)


def test_valid_scene_is_normalized_to_floats():
    s = _scene(start=[1, 1], goal=(4, 4), workspace=[0, 5, 0, 5], duration_bounds=[1, 2])
    assert isinstance(s.start, np.ndarray) and s.start.dtype == float and s.start.tolist() == [1.0, 1.0]
    assert s.workspace == (0.0, 5.0, 0.0, 5.0) and s.duration_bounds == (1.0, 2.0)
