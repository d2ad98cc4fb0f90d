"""``[robot] preset``, overrides, the default robot's warning, and ``wmr-plan robots`` (issue 33, item 1)."""
import json
import subprocess
import sys
import warnings

import pytest

from wmr_pymoo.model.robot_presets import PRESETS
from wmr_pymoo.world.scenario import ScenarioError, ScenarioWarning, load_scenario, scene_from_json

from scenario_texts import BASE, HEADER

#: BASE without [limits]: a preset that gives them is enough
NO_LIMITS = BASE.replace("[limits]\nv_max = 0.5\na_max = 0.5\nj_max = 0.5\n", "")


def _load(tmp_path, text):
    path = tmp_path / "s.toml"
    path.write_text(text)
    return path, load_scenario(path)


def test_preset_values_are_loaded(tmp_path):
    _, s = _load(tmp_path, NO_LIMITS + '[robot]\npreset = "turtlebot3_burger"\n')
    p = PRESETS["turtlebot3_burger"]
    assert s.robot == p.robot and s.robot_preset == "turtlebot3_burger"
    assert (s.limits.v_max, s.limits.a_max, s.limits.j_max) == (0.22, 2.5, 25.0)


def test_a_key_beside_the_preset_wins(tmp_path):
    text = BASE.replace("[limits]\nv_max = 0.5\n", "[limits]\nv_max = 0.1\n") + \
        '[robot]\npreset = "turtlebot3_waffle_pi"\nradius = 0.31\nmass = 2.5\n'
    _, s = _load(tmp_path, text)
    p = PRESETS["turtlebot3_waffle_pi"].robot
    assert (s.robot.radius, s.robot.mass) == (0.31, 2.5)
    assert (s.robot.wheel_radius, s.robot.half_track, s.robot.inertia) == (p.wheel_radius, p.half_track, p.inertia)
    assert s.limits.v_max == 0.1 and s.limits.a_max == 0.5  # the file's [limits] win over the preset's too


def test_scene_json_carries_the_preset_and_its_values(tmp_path):
    _, s = _load(tmp_path, NO_LIMITS + '[robot]\npreset = "jackal"\nradius = 0.4\n')
    data = json.loads(json.dumps(s.to_json()))
    assert data["robot"]["preset"] == "jackal" and data["robot"]["radius"] == 0.4
    assert data["robot"]["mass"] == PRESETS["jackal"].robot.mass and data["limits"]["v_max"] == 2.0
    back = scene_from_json(data)
    assert back.robot == s.robot and back.robot_preset == "jackal" and back.duration_bounds == s.duration_bounds


def test_unknown_preset_is_one_line_listing_the_known(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(BASE + '[robot]\npreset = "roomba"\n')
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert msg == (f"{path}: robot.preset: unknown robot preset (known: {', '.join(PRESETS)}) (got 'roomba')")


def test_wheel_turn_and_motor_limits_are_read_and_absent_keys_give_none(tmp_path):
    # the paper's robot gives none of the three: a scene without them has no such limit
    _, s = _load(tmp_path, BASE + '[robot]\npreset = "paper"\n')
    assert (s.robot.wheel_speed_max, s.robot.motor_no_load_speed, s.limits.omega_max) == (None, None, None)
    text = BASE.replace("j_max = 0.5\n", "j_max = 0.5\nomega_max = 1.5\n") + \
        '[robot]\npreset = "paper"\nwheel_speed_max = 6.0\nmotor_no_load_speed = 9.0\n'
    _, s = _load(tmp_path, text)
    assert (s.robot.wheel_speed_max, s.robot.motor_no_load_speed, s.limits.omega_max) == (6.0, 9.0, 1.5)
    back = scene_from_json(json.loads(json.dumps(s.to_json())))  # scene.json carries them
    assert back.robot == s.robot and back.limits == s.limits


def test_a_preset_fills_the_wheel_speed_and_turn_rate_limits(tmp_path):
    _, s = _load(tmp_path, NO_LIMITS + '[robot]\npreset = "turtlebot3_burger"\n')
    # e-manual: 0.22 m/s over the 0.033 m wheel; 2.84 rad/s rotational
    assert s.robot.wheel_speed_max == pytest.approx(0.22 / 0.033) and s.limits.omega_max == 2.84
    assert s.to_json()["robot"]["wheel_speed_max"] == s.robot.wheel_speed_max


@pytest.mark.parametrize("extra,key", [("wheel_speed_max = -6.0", "robot.wheel_speed_max"),
                                      ("motor_no_load_speed = 1e9", "robot.motor_no_load_speed"),
                                      ("footprint = [[0.3, 0.1], [0.5, 0.1], [0.5, 0.3]]", "robot.footprint"),
                                      ("radios = 0.2", "robot.radios")])
def test_bad_values_and_misspelt_keys_are_refused(tmp_path, extra, key):
    path = tmp_path / "s.toml"
    path.write_text(BASE + f'[robot]\npreset = "paper"\n{extra}\n')
    with pytest.raises(ScenarioError, match=f"^{path}: {key}: ") as err:
        load_scenario(path)
    assert "\n" not in str(err.value)


def test_limits_are_required_without_a_preset_that_gives_them(tmp_path):
    path = tmp_path / "s.toml"
    path.write_text(NO_LIMITS + '[robot]\npreset = "paper"\n')
    with pytest.raises(ScenarioError, match=r": limits: missing required table$"):
        load_scenario(path)


def test_a_scene_without_robot_warns_once_that_it_plans_for_the_papers_robot(tmp_path):
    with pytest.warns(ScenarioWarning) as record:
        _, s = _load(tmp_path, BASE)
    lines = [str(w.message) for w in record if "no [robot] table" in str(w.message)]
    assert len(lines) == 1 and "\n" not in lines[0] and "paper" in lines[0] and "wmr-plan robots" in lines[0]
    assert s.robot == PRESETS["paper"].robot and s.robot_preset == "paper"
    with warnings.catch_warnings():  # a named robot: no warning
        warnings.simplefilter("error", ScenarioWarning)
        _load(tmp_path, BASE + '[robot]\npreset = "paper"\n')


def test_the_shipped_scenes_name_their_robot():
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioWarning)
        for name in ("app1", "app2", "app3", "app4", "app5"):
            assert load_scenario(name).robot_preset == "paper"


def test_cli_robots_lists_every_preset_with_values_and_sources():
    r = subprocess.run([sys.executable, "-m", "wmr_pymoo.cli", "robots"], capture_output=True, text=True)
    assert r.returncode == 0 and r.stderr == ""
    heads = [line.split(":")[0] for line in r.stdout.splitlines() if not line.startswith(" ")]
    assert heads == list(PRESETS)
    assert "  robot.half_track = 0.08 m  [OpenCR: WHEEL_SEPARATION 0.160 m / 2]" in r.stdout
    assert "  limits.v_max = 0.26 m/s  [e-manual: 0.26 m/s" in r.stdout
    assert "  robot.inertia = 0.004227 kg*m^2  [estimate: uniform box" in r.stdout
