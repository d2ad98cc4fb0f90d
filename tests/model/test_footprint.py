"""The oriented footprint's validation and placement (``model/footprint.py``, issue 33 item 3)."""
import numpy as np
import pytest

from wmr_pymoo.model.footprint import check_footprint, footprint_radius, half_width, place
from wmr_pymoo.model.robot import RobotParams

BOX = [[-0.3, -0.15], [0.3, -0.15], [0.3, 0.15], [-0.3, 0.15]]


def test_a_clockwise_footprint_is_kept_counter_clockwise_and_collinear_vertices_dropped():
    cw = [[-0.3, 0.15], [0.0, 0.15], [0.3, 0.15], [0.3, -0.15], [-0.3, -0.15]]  # (0, 0.15) is on an edge
    V = check_footprint(cw)
    assert len(V) == 4
    area = 0.5 * np.sum(V[:, 0] * np.roll(V[:, 1], -1) - np.roll(V[:, 0], -1) * V[:, 1])
    assert area == pytest.approx(0.6 * 0.3)  # positive: counter-clockwise, the rectangle's area


@pytest.mark.parametrize("value,words", [
    ([[0.1, 0.0], [0.0, 0.1]], "at least 3 vertices"),
    ([[0.1, 0.0], [0.0, float("nan")], [-0.1, 0.0]], "finite"),
    ([[0.1, 0.0], [0.1, 0.0], [-0.1, 0.1]], "coincide"),
    ([[-0.1, 0.0], [0.0, 0.0], [0.1, 0.0]], "one line"),
    ([[-0.2, -0.1], [0.2, 0.1], [0.2, -0.1], [-0.2, 0.1]], "not simple"),  # a bow tie: edges 1 and 3 cross
    ([[-0.2, -0.1], [0.2, -0.1], [0.0, 0.0], [0.2, 0.1], [-0.2, 0.1]], "not convex"),  # a notch at the front
    ([[0.3, 0.1], [0.5, 0.1], [0.5, 0.3]], "origin"),  # e.g. a polygon in world coordinates
    ("box", "list of [x, y] points"),
])
def test_each_mistake_gives_one_line_naming_the_key_and_the_value(value, words):
    with pytest.raises(ValueError) as err:
        check_footprint(value)
    msg = str(err.value)
    assert msg.startswith("robot.footprint: ") and words in msg and "(got " in msg and "\n" not in msg


def test_radius_and_half_width():
    # the farthest vertex from the origin: hypot(0.3, 0.15); the largest |y|: 0.15
    assert footprint_radius(BOX) == pytest.approx(np.hypot(0.3, 0.15))
    assert half_width(BOX) == 0.15


def test_place_turns_the_vertices_about_the_robot_origin():
    W = place(np.array(BOX), np.array([[1.0, 2.0]]), np.array([np.pi / 2]))[0]
    # a quarter turn maps (x, y) to (-y, x), then the translation
    assert np.allclose(W, np.array([[1.15, 1.7], [1.15, 2.3], [0.85, 2.3], [0.85, 1.7]]))


def test_robot_params_require_the_disc_to_bound_the_footprint():
    r = RobotParams(radius=0.34, footprint=BOX)
    assert r.footprint_radius == pytest.approx(np.hypot(0.3, 0.15)) and len(r.footprint) == 4
    with pytest.raises(ValueError, match=r"^robot.radius: with a footprint, at least its circumscribed radius 0.33541"):
        RobotParams(radius=0.3, footprint=BOX)
    assert RobotParams().footprint is None and RobotParams().footprint_radius == 0.16
