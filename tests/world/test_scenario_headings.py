"""Scenario keys ``start_heading`` / ``goal_heading`` (rad) and ``path.between_samples``: read, checked, kept
through scene.json."""
import math

import pytest

from wmr_pymoo.world.scenario import ScenarioError, load_scenario, scene_from_json

from scenario_texts import HEADER as BASE  # no obstacle: only the headings decide


def _load(tmp_path, extra):
    p = tmp_path / "s.toml"
    p.write_text(extra + BASE)
    return load_scenario(p), p


def test_headings_are_read_in_radians_and_default_to_free(tmp_path):
    scene, _ = _load(tmp_path, "start_heading = 1.25\ngoal_heading = -3.0\n")
    assert (scene.start_heading, scene.goal_heading) == (1.25, -3.0)
    free, _ = _load(tmp_path, "")
    assert free.start_heading is None and free.goal_heading is None


def test_scene_json_keeps_the_headings(tmp_path):
    scene, _ = _load(tmp_path, "goal_heading = 0.5\n")
    data = scene.to_json()
    assert data["start_heading"] is None and data["goal_heading"] == 0.5
    back = scene_from_json(data)
    assert back.start_heading is None and back.goal_heading == 0.5


@pytest.mark.parametrize("extra,key,value", [
    ('start_heading = "north"\n', "start_heading", "'north'"),
    ("goal_heading = inf\n", "goal_heading", "inf"),
    # start (1, 1) facing -x in the box x >= 0 has 1 m of room; on the wall x = 0 none
    ("start_heading = 3.141592653589793\n", None, None),
])
def test_bad_headings_name_the_key(tmp_path, extra, key, value):
    if key is None:  # a valid heading with room: loads
        assert _load(tmp_path, extra)[0].heading_ray("start")[1] == pytest.approx(1.0)
        return
    p = tmp_path / "s.toml"
    p.write_text(extra + BASE)
    with pytest.raises(ScenarioError) as err:
        load_scenario(p)
    msg = str(err.value)
    assert str(p) in msg and key in msg and value in msg and "\n" not in msg


def test_a_heading_out_of_the_workspace_is_refused(tmp_path):
    # the goal (4, 4) on the workspace's edge x = 5 would be reached from outside: arriving at
    # heading pi means coming from +x, the control point behind the goal lies at x > 5
    p = tmp_path / "s.toml"
    p.write_text("goal_heading = 3.141592653589793\n" + BASE.replace("goal = [4.0, 4.0]", "goal = [5.0, 4.0]"))
    # the footprint check (the disc of radius R must fit in the workspace at the goal) refuses this
    # goal first; it implies a heading ray of at least R in every direction
    with pytest.raises(ScenarioError, match="goal: the robot footprint .* crosses the workspace's edge"):
        load_scenario(p)
    # the same heading with room behind the goal: 1 m to x = 5, as computed by hand
    p.write_text("goal_heading = 3.141592653589793\n" + BASE)
    assert load_scenario(p).heading_ray("goal")[1] == pytest.approx(1.0)
    assert math.isclose(load_scenario(p).heading_ray("goal")[0][0], 1.0)


def test_between_samples_key(tmp_path):
    assert _load(tmp_path, "")[0].between_samples == "adaptive"  # the default of a new scene
    p = tmp_path / "s.toml"
    p.write_text(BASE + '[path]\nbetween_samples = "margin"\n')
    scene = load_scenario(p)
    assert scene.between_samples == "margin"
    assert scene_from_json(scene.to_json()).between_samples == "margin"
    p.write_text(BASE + '[path]\nbetween_samples = "exact"\n')
    with pytest.raises(ScenarioError, match=r"path\.between_samples.*'exact'"):
        load_scenario(p)


@pytest.mark.parametrize("app", ["app1", "app2", "app3", "app4", "app5"])
def test_shipped_applications_pin_the_papers_check(app):
    # the paper reproduction stays comparable: the shipped scenes keep the coarse margin and 4 segments
    scene = load_scenario(app)
    assert scene.between_samples == "margin" and scene.segments == 4
