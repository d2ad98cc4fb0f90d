"""Scenario files: the five applications load; bad input is one clear line naming file, key, value."""
import subprocess
import sys

import numpy as np
import pytest

from wmr_pymoo.world.geometry import polygon_signed_distance
from wmr_pymoo.world.scenario import ScenarioError, list_scenarios, load_scenario

APPS = ["app1", "app2", "app3", "app4", "app5"]

# paper Section 5, converted to metres
GIVEN = {"app1": ((0.30, 0.40), (0.83, 0.67)), "app2": ((14, 8), (14, 18)), "app3": ((5, 5), (30, 25)),
         "app4": ((2.0, 0.0), (0.0, 2.5)), "app5": ((0.0, 0.0), (2.0, 2.0))}


def test_all_applications_are_shipped():
    assert set(APPS) <= set(list_scenarios())


@pytest.mark.parametrize("app", APPS)
def test_application_matches_the_paper_text(app):
    s = load_scenario(app)
    np.testing.assert_allclose(s.start, GIVEN[app][0])
    np.testing.assert_allclose(s.goal, GIVEN[app][1])


def test_app_details_in_si():
    a1 = load_scenario("app1")
    sizes = sorted(tuple(np.round(np.ptp(o.vertices, axis=0), 6)) for o in a1.obstacles)
    assert sizes == [(0.05, 0.5), (0.05, 0.7)]
    a4 = load_scenario("app4")
    speeds = sorted(np.round(np.linalg.norm(o.velocity), 9) for o in a4.obstacles)
    assert speeds == [0.03, 0.1, 0.1]
    assert load_scenario("app5").goal_velocity == pytest.approx([0.035, 0.0])
    assert len(load_scenario("app3").obstacles) == 9


def _segment_hits(s, t_of=None):
    """Does the straight start-goal segment (driven uniformly in T seconds if t_of) touch an obstacle?"""
    lam = np.linspace(0, 1, 2001)
    pts = s.start + lam[:, None] * (s.goal - s.start)
    times = lam * (t_of if t_of else 0.0)
    for ob in s.obstacles:
        rel = pts - times[:, None] * ob.velocity
        if np.any(ob.signed_distance(rel) < (s.robot.radius if t_of else 0.0)):
            return True
    return False


@pytest.mark.parametrize("app", ["app1", "app2", "app3", "app5"])
def test_straight_segment_crosses_an_obstacle(app):
    assert _segment_hits(load_scenario(app))


def test_app4_straight_drive_meets_a_moving_obstacle():
    # at constant speed in the paper's F_min = 36.4 s the robot meets obstacle 2
    assert _segment_hits(load_scenario("app4"), t_of=36.4)


def _write(tmp_path, text, name="bad.toml"):
    p = tmp_path / name
    p.write_text(text)
    return p


BASE = """name = "t"
length_unit = "m"
start = [1.0, 1.0]
goal = [4.0, 4.0]
[workspace]
x = [0.0, 5.0]
y = [0.0, 5.0]
[limits]
v_max = 0.5
a_max = 0.5
j_max = 0.5
[timing]
segment_duration = [0.5, 10.0]
[[obstacles]]
name = "box"
kind = "rectangle"
center = [2.5, 2.5]
size = [1.0, 1.0]
"""


@pytest.mark.parametrize("old,new,key,value", [
    ("v_max = 0.5\n", "", "limits.v_max", "missing"),
    ("v_max = 0.5", 'v_max = "fast"', "limits.v_max", "'fast'"),
    ("j_max = 0.5", "j_max = -1.0", "limits.j_max", "-1.0"),
    ("a_max = 0.5", "a_max = nan", "limits.a_max", "nan"),
    ("size = [1.0, 1.0]", "size = [1.0, 0.0]", "obstacles[0].size[1]", "0.0"),
    ("start = [1.0, 1.0]", "start = [2.5, 2.4]", "start", "[2.5, 2.4]"),
    ("goal = [4.0, 4.0]", "goal = [6.0, 4.0]", "goal", "[6.0, 4.0]"),
    ('kind = "rectangle"', 'kind = "blob"', "obstacles[0].kind", "'blob'"),
    ("segment_duration = [0.5, 10.0]", "segment_duration = [10.0, 0.5]", "timing.segment_duration", "[10.0, 0.5]"),
    ('goal = [4.0, 4.0]', 'goal = [4.0, 4.0]\ngoal_velocty = [1.0, 0.0]', "goal_velocty", "[1.0, 0.0]"),
    ("size = [1.0, 1.0]", "size = [1.0, 1.0]\nradius = 2.0", "obstacles[0].radius", "2.0"),
    ("j_max = 0.5", "j_max = 0.5\njmax = 0.5", "limits.jmax", "0.5"),
])
def test_bad_input_names_file_key_value(tmp_path, old, new, key, value):
    assert old in BASE
    path = _write(tmp_path, BASE.replace(old, new))
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert str(path) in msg and key in msg and value in msg and "\n" not in msg


def test_valid_base_loads(tmp_path):
    s = load_scenario(_write(tmp_path, BASE, "ok.toml"))
    assert s.limits.v_max == 0.5 and len(s.obstacles) == 1


def test_non_convex_polygon_is_rejected(tmp_path):
    text = BASE.replace('kind = "rectangle"\ncenter = [2.5, 2.5]\nsize = [1.0, 1.0]',
                        'kind = "polygon"\nvertices = [[2,2],[3,2],[2.5,2.2],[3,3],[2,3]]')
    with pytest.raises(ScenarioError, match="convex"):
        load_scenario(_write(tmp_path, text))


def test_mesh_obstacle_footprint(tmp_path):
    import trimesh
    box = trimesh.creation.box(extents=[1.0, 0.5, 0.3])
    box.apply_translation([2.5, 2.5, 0.15])
    box.export(tmp_path / "box.stl")
    text = BASE.replace('kind = "rectangle"\ncenter = [2.5, 2.5]\nsize = [1.0, 1.0]', 'kind = "mesh"\nfile = "box.stl"')
    s = load_scenario(_write(tmp_path, text, "mesh.toml"))
    v = s.obstacles[0].vertices
    np.testing.assert_allclose(np.ptp(v, axis=0), [1.0, 0.5], atol=1e-9)
    assert polygon_signed_distance(v, np.array([2.5, 2.5])) == pytest.approx(-0.25)


def test_cli_bad_scenario_exits_2_without_traceback(tmp_path):
    path = _write(tmp_path, BASE.replace("j_max = 0.5", "j_max = -1.0"))
    r = subprocess.run([sys.executable, "-m", "wmr_pymoo.cli", "run", str(path), "--gen", "1", "--pop", "10", "--refine", "none"],
                       capture_output=True, text=True)
    assert r.returncode == 2
    assert "Traceback" not in r.stderr and "limits.j_max" in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1


def test_unknown_scenario_name():
    with pytest.raises(ScenarioError, match="app9"):
        load_scenario("app9")
