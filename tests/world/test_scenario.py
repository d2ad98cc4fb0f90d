"""Scenario files: the five applications load; bad input is one clear line naming file, key, value."""
import subprocess
import sys

import numpy as np
import pytest

from wmr_pymoo.world.geometry import polygon_signed_distance
from wmr_pymoo.world.scenario import ScenarioError, list_scenarios, load_scenario

from scenario_texts import BASE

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


@pytest.mark.parametrize("app", APPS)
def test_the_applications_say_their_edge_is_open(app):
    # the paper bounds only the control points: the files say so, the default (a wall) does not apply
    from wmr_pymoo.world.scenario import SCENARIO_DIR
    assert 'workspace_edge = "open"' in (SCENARIO_DIR / f"{app}.toml").read_text()
    assert load_scenario(app).workspace_edge == "open" and not load_scenario(app).walls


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


def _with_obstacle(toml: str) -> str:
    return BASE.replace('kind = "rectangle"\ncenter = [2.5, 2.5]\nsize = [1.0, 1.0]', toml)


def test_non_convex_polygon_is_accepted_with_its_exact_outline(tmp_path):
    from wmr_pymoo.world.geometry import RegionObstacle
    s = load_scenario(_write(tmp_path, _with_obstacle('kind = "polygon"\nvertices = [[2,2],[3,2],[2.5,2.2],[3,3],[2,3]]')))
    ob = s.obstacles[0]
    assert isinstance(ob, RegionObstacle)
    # (2.5, 2.1), below the notch's tip (2.5, 2.2), is inside; the notch's lower edge from (3, 2) to
    # (2.5, 2.2) is nearer than the bottom edge (0.1): |cross((-0.5, 0.2), (-0.5, 0.1))| / |(-0.5, 0.2)|
    assert ob.signed_distance(np.array([2.5, 2.1])) == pytest.approx(-0.05 / np.sqrt(0.29), abs=1e-12)
    # (2.9, 2.5) is in the notch: outside, nearest the edge from (2.5, 2.2) to (3, 3)
    assert ob.signed_distance(np.array([2.9, 2.5])) == pytest.approx(abs(0.5 * 0.3 - 0.8 * 0.4) / np.sqrt(0.89))


def test_self_intersecting_polygon_is_refused_naming_file_obstacle_key(tmp_path):
    t = np.linspace(0, 4 * np.pi, 6)[:-1]  # the pentagram: every turn to the left, twice round
    star = ", ".join(f"[{2.5 + np.cos(a + 1.0):.6f}, {2.5 + np.sin(a + 1.0):.6f}]" for a in t)
    path = _write(tmp_path, _with_obstacle(f'kind = "polygon"\nvertices = [{star}]'))
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert str(path) in msg and "obstacles[0].vertices" in msg and "'box'" in msg
    assert "self-intersecting" in msg.lower() and "\n" not in msg


def test_polygon_with_a_hole_frees_the_hole(tmp_path):
    # a 2 x 2 square ring around the goal; the goal sits in its 1 x 1 hole, 0.5 from every edge
    ring = ('kind = "polygon"\nvertices = [[3,3],[5,3],[5,5],[3,5]]\nholes = [[[3.5,3.5],[4.5,3.5],[4.5,4.5],[3.5,4.5]]]')
    text = _with_obstacle(ring).replace("x = [0.0, 5.0]", "x = [0.0, 6.0]").replace("y = [0.0, 5.0]", "y = [0.0, 6.0]")
    s = load_scenario(_write(tmp_path, text))
    assert s.obstacles[0].signed_distance(s.goal) == pytest.approx(0.5)
    # scene.json keeps the outline and the parts, and reads back to the same distances
    from wmr_pymoo.world.scenario import scene_from_json
    back = scene_from_json(s.to_json())
    pts = np.random.default_rng(0).uniform(2.5, 5.5, (200, 2))
    np.testing.assert_array_equal(back.obstacles[0].signed_distance(pts), s.obstacles[0].signed_distance(pts))


def test_obstacle_outside_the_workspace_warns(tmp_path):
    from wmr_pymoo.world.scenario import ScenarioWarning
    text = BASE + '[[obstacles]]\nname = "far"\nkind = "circle"\ncenter = [9.0, 2.0]\nradius = 0.5\n'
    with pytest.warns(ScenarioWarning, match="'far' lies wholly outside the workspace"):
        s = load_scenario(_write(tmp_path, text))
    assert len(s.obstacles) == 2
    # 0.1 m beyond the edge is within the footprint radius (0.16 m) of a path along it: no warning
    near = (BASE + '[[obstacles]]\nname = "near"\nkind = "circle"\ncenter = [5.6, 2.0]\nradius = 0.5\n'
            + '[robot]\npreset = "paper"\n')  # a named robot: no warning of the default robot either
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        load_scenario(_write(tmp_path, near, "near.toml"))


@pytest.mark.parametrize("key,point", [("start", "[0.1, 1.0]"), ("goal", "[4.0, 4.9]")])
def test_workspace_without_room_for_the_footprint_at_an_end_is_refused(tmp_path, key, point):
    # the default footprint radius is 0.16 m; 0.1 m from the workspace's edge leaves no room
    text = BASE.replace(f"{key} = [{'1.0, 1.0' if key == 'start' else '4.0, 4.0'}]", f"{key} = {point}")
    path = _write(tmp_path, text)
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert f": {key}: the robot footprint (radius 0.16 m) crosses the workspace's edge" in msg
    assert "0.1 m to the edge" in msg and "workspace_edge" in msg and str(path) in msg and "\n" not in msg
    # an open edge keeps only the centre inside the workspace: the same end loads
    scene = load_scenario(_write(tmp_path, f'workspace_edge = "open"\n{text}', "open.toml"))
    assert scene.workspace_edge == "open" and not scene.walls


def test_the_workspace_edge_is_a_wall_by_default_and_scene_json_carries_it(tmp_path):
    from wmr_pymoo.world.scenario import scene_from_json
    wall = load_scenario(_write(tmp_path, BASE, "ok.toml"))
    assert wall.workspace_edge == "wall" and wall.walls
    for scene in (wall, load_scenario(_write(tmp_path, f'workspace_edge = "open"\n{BASE}', "open.toml"))):
        data = scene.to_json()
        assert data["workspace_edge"] == scene.workspace_edge and data["workspace"] == list(scene.workspace)
        back = scene_from_json(data)
        assert back.workspace == scene.workspace and back.workspace_edge == scene.workspace_edge
    # a scene.json written before walls existed has no workspace_edge: only the centre was kept inside
    # the box then, so it reads back open (with its workspace, or without one: the made-up box)
    data = wall.to_json()
    del data["workspace_edge"]
    assert scene_from_json(data).workspace_edge == "open"
    del data["workspace"]
    assert scene_from_json(data).workspace_edge == "open"


@pytest.mark.parametrize("value", ['"walls"', "true", '["wall"]', '"Wall"'])
def test_a_bad_workspace_edge_is_one_line_naming_the_file_key_and_value(tmp_path, value):
    path = _write(tmp_path, f"workspace_edge = {value}\n{BASE}")
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert msg.startswith(f"{path}: workspace_edge: expected 'wall' or 'open'") and "\n" not in msg
    assert "got" in msg and value.strip('"[]').lower().replace('"', "") in msg.lower()


def test_a_scene_refuses_a_bad_workspace_edge_in_one_line(tmp_path):
    from wmr_pymoo.world.scene import Scene
    wall = load_scenario(_write(tmp_path, BASE, "ok.toml"))
    with pytest.raises(ValueError, match=r"^workspace_edge: expected 'wall' or 'open' \(got 'room'\)$"):
        Scene(name="s", robot=wall.robot, limits=wall.limits, workspace=wall.workspace, start=wall.start,
              goal=wall.goal, workspace_edge="room")


def test_mesh_obstacle_footprint(tmp_path):
    import trimesh
    box = trimesh.creation.box(extents=[1.0, 0.5, 0.3])
    box.apply_translation([2.5, 2.5, 0.15])
    box.export(tmp_path / "box.stl")
    s = load_scenario(_write(tmp_path, _with_obstacle('kind = "mesh"\nfile = "box.stl"'), "mesh.toml"))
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


def test_scene_json_keeps_the_workspace_and_an_older_file_gets_the_bounding_box():
    from wmr_pymoo.world.scenario import scene_from_json
    s = load_scenario("app1")
    data = s.to_json()
    assert data["workspace"] == [0.0, 1.3, 0.0, 1.3]  # app1's [workspace], 0-130 cm
    assert scene_from_json(data).workspace == s.workspace
    del data["workspace"]  # scene.json before the viewer: start, goal and obstacles' box, widened by the footprint
    box = np.vstack([s.start, s.goal] + [o.vertices for o in s.obstacles])
    r = s.robot.radius
    np.testing.assert_allclose(scene_from_json(data).workspace, [box[:, 0].min() - r, box[:, 0].max() + r,
                                                                  box[:, 1].min() - r, box[:, 1].max() + r])
