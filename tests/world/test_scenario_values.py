"""Scenario values outside their physical ranges or of the wrong type: one ScenarioError line naming the
file, the key and the value, never a TypeError, OverflowError, MemoryError or a silent NaN (issue 13,
items 9, 10, 14 and 15).  The ranges are those of wmr_pymoo.validation.RANGES (docs/validation.md)."""
import os

import numpy as np
import pytest

from wmr_pymoo.world import scenario as scenario_module
from wmr_pymoo.world.scenario import ScenarioError, load_scenario

from scenario_texts import BASE

ROBOT = "\n[robot]\n"


def _load(tmp_path, text, name="bad.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path, load_scenario(path)


def _error(tmp_path, text) -> tuple:
    path = tmp_path / "bad.toml"
    path.write_text(text)
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    return str(path), str(err.value)


CASES = [
    # item 9: tracebacks on scenario input
    ('kind = "rectangle"', 'kind = ["circle"]', "obstacles[0].kind", "(got ['circle'])"),
    ('length_unit = "m"', 'length_unit = ["m"]', "length_unit", "(got ['m'])"),
    ("v_max = 0.5", "v_max = 1" + "0" * 400, "limits.v_max", "expected a finite number"),
    ("j_max = 0.5\n", "j_max = 0.5\n", "path.segments", "(got 10000000000)"),  # [path] table appended
    ("segment_duration = [0.5, 10.0]", "segment_duration = [1e-300, 2e-300]", "timing.segment_duration[0]",
     "(got 1e-300)"),
    # item 10: silently accepted nonsense
    ("x = [0.0, 5.0]", "x = [0.0, 2e155]", "workspace.x[1]", "(got 2e+155)"),
    ("start = [1.0, 1.0]", "start = [1e155, 1.0]", "start[0]", "(got 1e+155)"),
    ("center = [2.5, 2.5]", "center = [2.5, 1e155]", "obstacles[0].center[1]", "(got 1e+155)"),
    ("goal = [4.0, 4.0]", "goal = [1.0, 1.0]", "goal", "nothing to plan (got [1.0, 1.0])"),
    ("goal = [4.0, 4.0]", "goal = [1.0, 1.0005]", "goal", "within 0.001 m of the start"),
    ('name = "t"', 'name = "t"\ndescription = {a = 1}', "description", "(got {'a': 1})"),
    ('name = "t"', "name = 5", "name", "expected a string (got 5)"),
    ("size = [1.0, 1.0]", "size = [1.0, 1.0]\nangle = 1e300", "obstacles[0].angle", "(got 1e+300)"),
    ("size = [1.0, 1.0]", "size = [1.0, 1e-9]", "obstacles[0].size[1]", "(got 1e-09)"),
    # item 14: the value printed plainly (main printed "(got np.float64(-1.0))")
    ("size = [1.0, 1.0]", "size = [1.0, -1.0]", "obstacles[0].size[1]", "(got -1.0)"),
    ("size = [1.0, 1.0]", "size = [1.0, 1.0]\nvelocity = [1e5, 0.0]", "obstacles[0].velocity[0]",
     "(got 100000.0)"),
]


@pytest.mark.parametrize("old,new,key,value", CASES)
def test_bad_value_is_one_line_naming_file_key_value(tmp_path, old, new, key, value):
    assert old in BASE
    text = BASE.replace(old, new)
    if key == "path.segments":
        text += "[path]\nsegments = 10000000000\n"
    path, msg = _error(tmp_path, text)
    assert msg.startswith(f"{path}: {key}: "), msg
    assert value in msg and "\n" not in msg and len(msg) < 300


@pytest.mark.parametrize("key,value", [("wheel_radius", "1e308"), ("tau_max", "1e-300"), ("tau_max", "1e308"),
                                       ("mass", "1e308"), ("inertia", "1e-300"), ("half_track", "1e-300"),
                                       ("radius", "1e3")])
def test_extreme_robot_values_are_refused(tmp_path, key, value):
    # before: accepted, and the objectives became NaN or inf (NaN rows in best.csv), or the run ended
    # in "arange: cannot compute length" while drawing a torque limit of 1e308
    path, msg = _error(tmp_path, BASE + ROBOT + f"{key} = {value}\n")
    assert msg.startswith(f"{path}: robot.{key}: expected a number in [") and f"(got {float(value)!r})" in msg


def test_range_ends_are_accepted(tmp_path):
    # the ends of RANGES themselves load: tau_max = 1e6 N*m, mass = 1e-3 kg, v_max = 100 m/s
    _, s = _load(tmp_path, BASE.replace("v_max = 0.5", "v_max = 100.0") + ROBOT + "tau_max = 1e6\nmass = 1e-3\n")
    assert s.robot.tau_max == 1e6 and s.robot.mass == 1e-3 and s.limits.v_max == 100.0


def test_length_ranges_are_stated_in_the_file_unit(tmp_path):
    # 1e5 m = 1e7 cm: a start at 2e7 cm is outside, and the message gives the range in cm
    text = BASE.replace('length_unit = "m"', 'length_unit = "cm"')
    path, msg = _error(tmp_path, text.replace("start = [1.0, 1.0]", "start = [2e7, 1.0]"))
    assert msg == f"{path}: start[0]: expected a number in [-1e+07, 1e+07] cm (got 20000000.0)"


def test_a_scene_in_millimetres_equals_the_scene_in_metres(tmp_path):
    # every length x 1000 in mm loads to the same SI scene (the ranges are checked after conversion)
    mm = (BASE.replace('length_unit = "m"', 'length_unit = "mm"').replace("[1.0, 1.0]", "[1000.0, 1000.0]")
          .replace("[4.0, 4.0]", "[4000.0, 4000.0]").replace("[0.0, 5.0]", "[0.0, 5000.0]")
          .replace("[2.5, 2.5]", "[2500.0, 2500.0]"))
    _, a = _load(tmp_path, BASE, "m.toml")
    _, b = _load(tmp_path, mm, "mm.toml")
    np.testing.assert_allclose(b.obstacles[0].vertices, a.obstacles[0].vertices)
    assert b.workspace == pytest.approx(a.workspace) and np.allclose(b.goal, a.goal)


def test_a_link_to_dev_zero_is_not_read(tmp_path):
    link = tmp_path / "zero.toml"
    os.symlink("/dev/zero", link)
    with pytest.raises(ScenarioError, match=r"zero\.toml: not a regular file$"):
        load_scenario(link)


def test_a_file_over_the_size_limit_is_refused_before_parsing(tmp_path, monkeypatch):
    monkeypatch.setattr(scenario_module, "MAX_FILE_BYTES", len(BASE) - 1)
    path = tmp_path / "big.toml"
    path.write_text(BASE)
    with pytest.raises(ScenarioError, match="larger than"):
        load_scenario(path)
    monkeypatch.setattr(scenario_module, "MAX_FILE_BYTES", len(BASE))
    assert load_scenario(path).name == "t"


def test_a_5000_vertex_polygon_gives_a_short_message(tmp_path):
    # before: the message printed all 5,000 vertices (109-169 kB).  The star polygon {4999/2} with a
    # zigzag in radius is neither convex nor simple, so it is refused whichever check sees it first.
    n = 4999
    phi = 2 * np.pi * ((2 * np.arange(n)) % n) / n
    r = np.where(np.arange(n) % 2 == 0, 0.4, 0.3)
    pts = ", ".join(f"[{2.5 + ri * np.cos(p):.6f}, {2.5 + ri * np.sin(p):.6f}]" for ri, p in zip(r, phi))
    text = BASE.replace('kind = "rectangle"\ncenter = [2.5, 2.5]\nsize = [1.0, 1.0]',
                        f'kind = "polygon"\nvertices = [{pts}]')
    path, msg = _error(tmp_path, text)
    assert msg.startswith(f"{path}: obstacles[0].vertices: ") and len(msg) < 500 and f"({n} items)" in msg


def test_duplicate_obstacle_names_are_found_in_a_large_file(tmp_path):
    obstacles = "".join(f'[[obstacles]]\nname = "c{k}"\nkind = "circle"\ncenter = [{0.2 + 0.01 * k}, 4.8]\n'
                        f"radius = 0.001\n" for k in range(300))
    text = BASE + obstacles + '[[obstacles]]\nname = "c7"\nkind = "circle"\ncenter = [4.8, 0.2]\nradius = 0.01\n'
    path, msg = _error(tmp_path, text)
    assert msg == f"{path}: obstacles: obstacle names must be unique (got 'c7')"


def test_start_overlap_uses_exact_distance_for_near_obstacles(tmp_path):
    # the bounding-disc prefilter must not hide an overlap: a thin long box whose corner is 0.1 m
    # from the start (robot radius 0.16 m) overlaps; its centre is 2 m away
    text = BASE.replace("center = [2.5, 2.5]\nsize = [1.0, 1.0]", "center = [1.0, 3.2]\nsize = [0.1, 4.2]")
    path, msg = _error(tmp_path, text)
    assert msg.startswith(f"{path}: start: robot footprint (radius 0.16 m) overlaps obstacle 'box'")


def test_scene_json_with_bad_values_is_one_line():
    from wmr_pymoo.world.scenario import scene_from_json
    scene = load_scenario("app1")
    data = scene.to_json()
    data["robot"]["tau_max"] = float("inf")
    with pytest.raises(ValueError) as err:
        scene_from_json(data, source="scene.json")
    assert "robot.tau_max" in str(err.value) and "\n" not in str(err.value)
    data = scene.to_json()
    data["obstacles"][0]["vertices"][0][0] = 1e200
    with pytest.raises(ScenarioError, match=r"^scene.json: obstacles\[0\]\.vertices: expected finite coordinates"):
        scene_from_json(data)


def test_an_unreadable_mesh_is_one_line_without_an_import_error(tmp_path):
    # before: "No module named 'charset_normalizer'" (trimesh guessing the encoding of a text file)
    (tmp_path / "noise.stl").write_bytes(bytes(range(256)) * 3)
    text = BASE.replace('kind = "rectangle"\ncenter = [2.5, 2.5]\nsize = [1.0, 1.0]', 'kind = "mesh"\nfile = "noise.stl"')
    path, msg = _error(tmp_path, text)
    assert msg.startswith(f"{path}: obstacles[0].file: cannot read mesh ") and "No module named" not in msg
    assert "\n" not in msg and len(msg) < 400
