"""The oriented footprint where the figures, the animation and the viewer draw the robot, and in the
rosbag's footprint marker (issue 33 item 3)."""
from dataclasses import replace
from pathlib import Path

import matplotlib
matplotlib.use("Agg")
from matplotlib.patches import Circle, Polygon
import numpy as np
import pytest

from wmr_pymoo.output.ros_messages import LINE_STRIP, footprint_markers
from wmr_pymoo.trajectory.model import Trajectory, TrajectoryModel
from wmr_pymoo.viz.figures import plot_path
from wmr_pymoo.viz.scene import move_robot, robot_patch
from wmr_pymoo.world.scenario import load_scenario

SCENE = Path(__file__).resolve().parents[2] / "examples" / "scenes" / "rectangular_corridor.toml"


def test_robot_patch_is_the_turned_polygon_or_the_disc():
    sc = load_scenario(SCENE)
    p = robot_patch(sc.robot, 1.0, 2.0, np.pi / 2)
    assert isinstance(p, Polygon)
    # a quarter turn about the robot's origin: (x, y) -> (-y, x), then the position
    assert np.allclose(p.get_xy()[:4], [[1.15, 1.7], [1.15, 2.3], [0.85, 2.3], [0.85, 1.7]])
    move_robot(p, sc.robot, 0.0, 0.0, 0.0)
    assert np.allclose(p.get_xy()[:4], np.array(sc.robot.footprint))
    disc = robot_patch(replace(sc.robot, footprint=None), 1.0, 2.0, 0.3)
    assert isinstance(disc, Circle) and disc.radius == sc.robot.radius


def test_plot_path_draws_oriented_footprints():
    sc = load_scenario(SCENE)
    model = TrajectoryModel(sc)
    X = (model.xl + model.xu) / 2
    fig = plot_path(sc, Trajectory(model, X).sample(n=200), n_times=4)
    polys = [p for p in fig.axes[0].patches if isinstance(p, Polygon) and len(p.get_xy()) == 5]  # 4 corners, closed
    assert len(polys) >= 4
    assert not [p for p in fig.axes[0].patches if isinstance(p, Circle) and p.radius == sc.robot.radius]


def test_the_rosbag_marker_is_the_footprints_closed_outline_in_the_robots_pose():
    fp = ((-0.3, -0.15), (0.3, -0.15), (0.3, 0.15), (-0.3, 0.15))
    m = footprint_markers(0, "map", 1.0, 2.0, 0.5, 0.335, fp)["markers"][0]
    assert m["type"] == LINE_STRIP
    pts = [(q["x"], q["y"]) for q in m["points"]]
    assert pts == list(fp) + [fp[0]]  # in the robot's frame: the pose turns it
    assert m["pose"]["orientation"]["z"] == pytest.approx(np.sin(0.25))  # yaw 0.5 rad as a quaternion
    disc = footprint_markers(0, "map", 1.0, 2.0, 0.5, 0.335)["markers"][0]
    assert disc["type"] == 3 and disc["scale"]["x"] == pytest.approx(0.67)  # the cylinder, as before
