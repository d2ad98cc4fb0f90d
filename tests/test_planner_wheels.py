"""Planning under a wheel-speed limit below v_max / r (issue 33 item 2): the search alone (small
budget) and with the refinement (slow lane), every written trajectory's wheel speeds within the
limit on a dense grid; the TurtleBot3 example scene with light settings (at the default settings,
the issue's target, it is measured by benchmarks/bench_robot_scenes.py)."""
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.planner import plan, verify

ROOT = Path(__file__).resolve().parents[1]


#: The paper's robot (r = 0.15 m) at v_max = 0.3 m/s would turn its wheels at 2 rad/s; the limit is 1.5.
SCENE = """name = "slow wheels"
length_unit = "m"
start = [0.0, 0.0]
goal = [3.0, 0.0]

[workspace]
x = [-0.5, 3.5]
y = [-1.5, 1.5]

[robot]
preset = "paper"
wheel_speed_max = 1.5
inertia = 0.5            # not the paper's 26 kg*m^2: its torque limit would bind first

[limits]
v_max = 0.3
a_max = 0.1
j_max = 0.2
omega_max = 0.3

[[obstacles]]
name = "post"
kind = "circle"
center = [1.5, 0.1]
radius = 0.3
"""


def wheel_peaks(trajectory, n=4000):
    """The largest |omega_w| of both wheels (rad/s) and |omega| (rad/s) on n uniform times."""
    s = trajectory.sample(n=n)
    return np.maximum(np.abs(s.omega_right), np.abs(s.omega_left)).max(), np.abs(s.omega).max()


def check_written(result, wheel_max, omega_max):
    assert result.trajectories
    peaks = []
    for t in result.trajectories:
        check = verify(t)
        assert check["feasible"] and check["constraints"]["wheel_speed"] <= 0.0
        wheel, omega = wheel_peaks(t)
        assert wheel <= wheel_max and omega <= omega_max
        peaks.append(wheel / wheel_max)
    return max(peaks)


@pytest.mark.slow  # about 2 s of CPU
def test_the_search_keeps_the_wheels_within_a_limit_below_v_max_over_r(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(SCENE)
    r = plan(path, pop_size=40, n_gen=60, seed=1, refine="none")
    worst = check_written(r, 1.5, 0.3)
    # the search keeps LIMIT_MARGIN (1 %) at its samples: its trajectories stay below 1 / 1.01 of the limit
    # but for what the samples miss between them
    assert worst <= 1.0 / 1.01 + 1e-3


@pytest.mark.slow
def test_the_refinement_keeps_the_wheels_within_the_limit(tmp_path, small_refine, compiled):
    # compiled derivatives (tests/conftest.py's ``compiled``): this test and the TurtleBot3 one took 15.6 s
    # of CPU together against 19.2 s with CasADi evaluating them (the compile included)
    path = tmp_path / "s.toml"
    path.write_text(SCENE)
    r = plan(path, pop_size=40, n_gen=60, seed=1, refine_options=small_refine)
    assert all(t.x is None for t in r.trajectories)  # the refinement's members
    # every member within the limit on the dense grid (the NLP keeps 1 % at its samples; the fastest
    # member's wheels reached 0.991 of the limit with compiled derivatives, 0.79 with the suite's
    # CasADi-evaluated ones, whose last bits steer IPOPT elsewhere: no bound on how near it comes)
    assert check_written(r, 1.5, 0.3) <= 1.0


@pytest.mark.slow
def test_the_turtlebot3_scene_plans_within_its_motor_limit(small_refine, compiled):
    """The TurtleBot3 example with a light search and refinement (its default settings, seeds 1-3, are
    benchmarks/bench_robot_scenes.py's: peak wheel speed 0.992-0.995 of the limit)."""
    r = plan(ROOT / "examples" / "scenes" / "turtlebot3_room.toml", pop_size=40, n_gen=40, seed=1,
             refine_options=small_refine)
    sc = r.problem.scene
    assert sc.robot.wheel_speed_max == pytest.approx(0.22 / 0.033) and sc.limits.omega_max == 2.84
    check_written(r, sc.robot.wheel_speed_max, sc.limits.omega_max)
