"""Every TOML example of docs/scenes.md is a complete scene that loads (issue 32, item 5), and the
document names every key the reader accepts."""
import re
import shutil
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.world.scenario import ScenarioWarning, _ScenarioReader, load_scenario

ROOT = Path(__file__).resolve().parent.parent
DOC = (ROOT / "docs" / "scenes.md").read_text()
BLOCKS = re.findall(r"```toml\n(.*?)```", DOC, re.S)


def _files_for(text: str, folder: Path) -> None:
    """The files a block names, next to it: the shipped map, or a 0.6 x 0.4 x 0.5 m box mesh."""
    for name in re.findall(r'track = "([^"]+)"', text):  # the walk the tracked example's comment describes
        t = np.arange(0.0, 10.5, 0.5)
        (folder / name).write_text("t,x,y\n" + "".join(f"{a!r},200.0,{-150.0 + 20.0 * a!r}\n" for a in t.tolist()))
    for name in re.findall(r'(?<!track_)file = "([^"]+)"', text):
        if name.endswith(".yaml"):
            for suffix in (".yaml", ".pgm"):
                shutil.copy(ROOT / "examples" / "maps" / Path(name).with_suffix(suffix).name, folder)
        else:
            trimesh = pytest.importorskip("trimesh")
            trimesh.creation.box(extents=(0.6, 0.4, 0.5)).export(folder / name)


def test_the_document_has_one_example_per_kind():
    kinds = [k for b in BLOCKS for k in re.findall(r'kind = "(\w+)"', b)]
    assert {"polygon", "mesh", "occupancy_grid", "rectangle", "circle"} <= set(kinds)
    assert any("holes" in b for b in BLOCKS) and any("goal_velocity" in b for b in BLOCKS)
    assert any("velocity = " in b.replace("goal_velocity", "") for b in BLOCKS)  # a moving obstacle
    assert any("goal_heading" in b for b in BLOCKS) and any("preset" in b for b in BLOCKS)
    assert any("goal_approach" in b for b in BLOCKS) and any("track = " in b for b in BLOCKS)
    assert len(BLOCKS) == 9


@pytest.mark.parametrize("k", range(len(BLOCKS)))
def test_every_example_loads(tmp_path, k):
    text = BLOCKS[k]
    _files_for(text, tmp_path)
    path = tmp_path / "scene.toml"
    path.write_text(text)
    import warnings
    with warnings.catch_warnings():
        warnings.simplefilter("error", ScenarioWarning)  # an example needs no warning either
        scene = load_scenario(path)
    assert scene.obstacles and scene.segments >= 4
    lo, hi = scene.duration_bounds
    assert 0 < lo < hi


def test_the_examples_mean_what_the_text_says(tmp_path):
    by_name = {}
    for text in BLOCKS:
        _files_for(text, tmp_path)
        path = tmp_path / "scene.toml"
        path.write_text(text)
        scene = load_scenario(path)
        by_name[scene.name] = scene
    dock = by_name["dock"]  # degrees: 90 and 180 deg, a rectangle turned by 30 deg
    assert dock.start_heading == pytest.approx(np.pi / 2) and dock.goal_heading == pytest.approx(np.pi)
    edge = np.diff(dock.obstacles[0].vertices[:2], axis=0)[0]
    assert np.degrees(np.arctan2(edge[1], edge[0])) % 180 == pytest.approx(30.0)
    burger = by_name["burger in a room"]  # the preset with radius and v_max overridden
    assert burger.robot.radius == 0.15 and burger.robot.wheel_radius == 0.033
    assert (burger.limits.v_max, burger.limits.a_max) == (0.2, 2.5) and burger.duration_bounds_derived
    charger = by_name["charger"]  # 30 cm of straight approach, read in metres, facing -x (180 deg)
    assert charger.goal_approach == pytest.approx(0.3) and charger.goal_heading == pytest.approx(np.pi)
    assert charger.segments >= 5  # one span more for the stretch
    walker = by_name["walker"]  # the walk of 20 cm/s from (2, -1.5) m, then standing at (2, 0.5) m
    np.testing.assert_allclose(walker.obstacles[0].center, [2.0, -1.5])
    np.testing.assert_allclose(walker.obstacles[0].at(5.0), [2.0, -0.5], atol=1e-15)
    np.testing.assert_allclose(walker.obstacles[0].at(60.0), [2.0, 0.5], atol=1e-15)
    assert walker.obstacles[0].max_speed == pytest.approx(0.2)
    crate = by_name["crate"]  # 0.6 x 0.4 m box, scaled to cm, then to m: 0.6 x 0.4 m around (2, 1.25) m
    np.testing.assert_allclose(np.ptp(crate.obstacles[0].vertices, axis=0), [0.6, 0.4])
    np.testing.assert_allclose(crate.obstacles[0].vertices.mean(axis=0), [2.0, 1.25])


def test_every_key_the_reader_accepts_is_in_the_tables():
    keys = set(_ScenarioReader.KNOWN[""])
    for prefix, known in _ScenarioReader.KNOWN.items():
        keys |= set(known)
    for known in _ScenarioReader.OBSTACLE_KEYS.values():
        keys |= set(known)
    keys |= _ScenarioReader.COMMON_OBSTACLE_KEYS
    tables = {"robot", "limits", "workspace", "path", "timing", "obstacles"}
    missing = sorted(k for k in keys - tables if f"| `{k}` |" not in DOC)
    assert missing == []
