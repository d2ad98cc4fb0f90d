"""``[robot] footprint`` in a scenario file (issue 33 item 3): the file's length unit, the preset's
polygon, the disc radius it implies, and one line per mistake."""
import numpy as np
import pytest

from wmr_pymoo.cli import main
from wmr_pymoo.model.robot_presets import PRESETS
from wmr_pymoo.world.scenario import ScenarioError, load_scenario

from scenario_texts import BASE

ROBOT = '[robot]\npreset = "paper"\n'


def _load(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return load_scenario(path)


def test_a_footprint_in_the_files_length_unit_sets_the_circumscribed_radius(tmp_path):
    text = BASE.replace('length_unit = "m"', 'length_unit = "cm"').replace("[1.0, 1.0]", "[100.0, 100.0]") \
        .replace("[4.0, 4.0]", "[400.0, 400.0]").replace("[0.0, 5.0]", "[0.0, 500.0]") \
        .replace("center = [2.5, 2.5]", "center = [250.0, 250.0]").replace("size = [1.0, 1.0]", "size = [100.0, 100.0]")
    s = _load(tmp_path, text + ROBOT + "footprint = [[-20, -10], [30, -10], [30, 10], [-20, 10]]\n")
    assert s.robot.footprint == ((-0.2, -0.1), (0.3, -0.1), (0.3, 0.1), (-0.2, 0.1))
    assert s.robot.radius == pytest.approx(np.hypot(0.3, 0.1))  # the farthest corner, not the paper's 0.16


def test_footprint_preset_takes_the_presets_polygon(tmp_path):
    s = _load(tmp_path, BASE + '[robot]\npreset = "turtlebot3_waffle_pi"\nfootprint = "preset"\n')
    p = PRESETS["turtlebot3_waffle_pi"]
    assert set(s.robot.footprint) == set(p.footprint)
    assert s.robot.radius == pytest.approx(max(np.hypot(x, y) for x, y in p.footprint))  # 0.305, not 0.220


@pytest.mark.parametrize("extra,words", [
    ('footprint = "preset"', "robot preset 'paper' gives no footprint"),
    ("footprint = [[0.1, 0.0], [0.0, 0.1]]", "at least 3 vertices"),
    ("footprint = [[-0.2, -0.1], [0.2, -0.1], [0.0, 0.0], [0.2, 0.1], [-0.2, 0.1]]", "not convex"),
    ("footprint = [[0.3, 0.1], [0.5, 0.1], [0.5, 0.3]]", "does not contain the robot's origin"),
    ("footprint = [[-0.2, -0.1], [0.2, -0.1], [0.2, 0.1], [-0.2, 0.1]]\nradius = 0.2",
     "robot.radius: with a footprint, at least its circumscribed radius 0.2236"),
    ('footprint = [["a", 0], [0.2, -0.1], [0.2, 0.1]]', "robot.footprint[0][0]"),
])
def test_a_bad_footprint_is_one_line(tmp_path, extra, words):
    path = tmp_path / "s.toml"
    path.write_text(BASE + ROBOT + extra + "\n")
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: robot.") and words in msg and "\n" not in msg, msg


def test_wmr_plan_refuses_a_bad_footprint_with_exit_2_and_one_line(tmp_path, capsys):
    path = tmp_path / "s.toml"
    path.write_text(BASE + ROBOT + "footprint = [[0.3, 0.1], [0.5, 0.1], [0.5, 0.3]]\n")
    assert main(["run", str(path), "--out", str(tmp_path / "out")]) == 2
    err = capsys.readouterr().err
    assert "robot.footprint: does not contain the robot's origin" in err and err.count("\n") == 1, err
