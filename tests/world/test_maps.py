"""Occupancy-grid maps (ROS map_server): the cells read as map_server reads them, obstacles that are
exactly the occupied cells (checked against brute-force distances to every occupied cell), bad map
files refused in one line, and planning in the shipped small flat (slow)."""
from pathlib import Path

import numpy as np
import pytest
import shapely

from wmr_pymoo.world.maps import OccupancyGrid, grid_rectangles, load_occupancy_grid, map_obstacles
from wmr_pymoo.world.scenario import ScenarioError, load_scenario

MAPS = Path(__file__).resolve().parents[2] / "examples" / "maps"
FLAT_YAML = MAPS / "small_flat.yaml"


def read_pgm(path: Path) -> np.ndarray:
    """An independent reader of binary PGM (P5, 8 bit, comments allowed): rows top first."""
    data = path.read_bytes()
    tokens, pos = [], 0
    while len(tokens) < 4:
        while data[pos:pos + 1].isspace():
            pos += 1
        if data[pos:pos + 1] == b"#":
            pos = data.index(b"\n", pos) + 1
            continue
        end = pos
        while not data[end:end + 1].isspace():
            end += 1
        tokens.append(data[pos:end])
        pos = end
    assert tokens[0] == b"P5" and tokens[3] == b"255"
    w, h = int(tokens[1]), int(tokens[2])
    return np.frombuffer(data[pos + 1:pos + 1 + w * h], dtype=np.uint8).reshape(h, w)


def cell_centres(grid: OccupancyGrid, mask: np.ndarray) -> np.ndarray:
    rows, cols = np.nonzero(mask)
    n_rows = mask.shape[0]
    local = np.column_stack([cols + 0.5, n_rows - rows - 0.5]) * grid.resolution
    return grid.to_world(local)


def distance_to_cells(points: np.ndarray, centres: np.ndarray, half: float) -> np.ndarray:
    """Brute force: distance from each point to the nearest of the axis-aligned squares."""
    out = np.full(len(points), np.inf)
    for s in range(0, len(centres), 500):
        q = np.abs(points[:, None, :] - centres[None, s:s + 500, :]) - half
        out = np.minimum(out, np.hypot(*np.maximum(q, 0.0).transpose(2, 0, 1)).min(axis=1))
    return out


def min_signed_distance(obstacles, points):
    return np.min([ob.signed_distance(points) for ob in obstacles], axis=0)


def test_small_flat_cells_are_read_as_map_server_reads_them():
    pixels = read_pgm(MAPS / "small_flat.pgm").astype(float)
    occupancy = (255.0 - pixels) / 255.0  # negate: 0
    grid = load_occupancy_grid(FLAT_YAML, unknown_occupied=False)
    np.testing.assert_array_equal(grid.occupied, occupancy > 0.65)
    np.testing.assert_array_equal(grid.unknown, (occupancy <= 0.65) & (occupancy >= 0.196))
    assert grid.resolution == 0.05 and grid.origin == (-0.25, -0.25, 0.0)
    assert grid.occupied.sum() > 1000 and grid.unknown.sum() > 1000  # walls and the grey band around


@pytest.mark.parametrize("unknown_occupied", [False, True])
def test_map_obstacles_are_exactly_the_occupied_cells(unknown_occupied):
    grid = load_occupancy_grid(FLAT_YAML, unknown_occupied=unknown_occupied)
    obstacles = map_obstacles(grid, "flat")
    res = grid.resolution
    # the parts tile the occupied cells: same area, and every occupied cell centre is inside by half a cell
    rects = [p for ob in obstacles for p in getattr(ob, "parts", [ob.vertices])]
    area = sum(np.ptp(p[:, 0]) * np.ptp(p[:, 1]) for p in rects)  # axis-aligned rectangles (yaw 0)
    assert area == pytest.approx(grid.occupied.sum() * res * res, rel=1e-12)
    occ = cell_centres(grid, grid.occupied)
    assert np.all(min_signed_distance(obstacles, occ) <= -0.5 * res + 1e-12)
    # free cells: their distance to the obstacles is their brute-force distance to the occupied squares
    free = cell_centres(grid, ~grid.occupied)
    pick = free[np.random.default_rng(0).choice(len(free), 1500, replace=False)]
    np.testing.assert_allclose(min_signed_distance(obstacles, pick), distance_to_cells(pick, occ, 0.5 * res),
                               atol=1e-12, rtol=0)
    assert np.all(min_signed_distance(obstacles, free) >= 0.5 * res - 1e-12)  # every free cell stays free


def test_grid_rectangles_cover_random_cells_exactly_and_disjointly():
    rng = np.random.default_rng(1)
    for _ in range(20):
        cells = rng.uniform(size=(23, 31)) < rng.uniform(0.2, 0.8)
        for max_side in (None, 3):
            count = np.zeros(cells.shape, dtype=int)
            for r0, c0, r1, c1 in grid_rectangles(cells, max_side):
                count[r0:r1, c0:c1] += 1
                if max_side:
                    assert r1 - r0 <= max_side and c1 - c0 <= max_side
            np.testing.assert_array_equal(count, cells.astype(int))  # each True cell exactly once, no False cell


def test_origin_yaw_rotates_the_map_about_the_origin():
    # one occupied cell at row 0, col 1 of a 2 x 2 map: its unrotated square is [0.1, 0.2] x [0.1, 0.2]
    cells = np.array([[False, True], [False, False]])
    grid = OccupancyGrid(occupied=cells, unknown=np.zeros_like(cells), resolution=0.1, origin=(1.0, 2.0, np.pi / 2))
    (ob,) = map_obstacles(grid, "m")
    # rotated by +90 deg about (1, 2): x -> -y, y -> x, so the square is [0.8, 0.9] x [2.1, 2.2]
    np.testing.assert_allclose(np.sort(ob.vertices, axis=0)[[0, -1]], [[0.8, 2.1], [0.9, 2.2]], atol=1e-12)


def write_map(tmp_path, yaml_text, pixels=None):
    if pixels is not None:
        h, w = pixels.shape
        (tmp_path / "m.pgm").write_bytes(f"P5\n{w} {h}\n255\n".encode() + pixels.astype(np.uint8).tobytes())
    (tmp_path / "m.yaml").write_text(yaml_text)
    toml = f"""start = [0.5, 0.5]
goal = [2.5, 0.5]
[workspace]
x = [0.0, 3.0]
y = [0.0, 1.5]
[limits]
v_max = 0.5
a_max = 0.5
j_max = 0.5
[timing]
segment_duration = [0.5, 10.0]
[[obstacles]]
name = "map"
kind = "occupancy_grid"
file = "m.yaml"
"""
    (tmp_path / "s.toml").write_text(toml)
    return tmp_path / "s.toml"


GOOD = "image: m.pgm\nresolution: 0.1\norigin: [0.0, 0.0, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n"


def test_map_scenario_with_negate_and_a_wall(tmp_path):
    # a 15 x 30 map, a wall in column 15 (x 1.5-1.6) over rows 3.. (y 0-1.2); negate: 1 makes 255 occupied
    px = np.zeros((15, 30))
    px[3:, 15] = 255
    s = load_scenario(write_map(tmp_path, GOOD.replace("negate: 0", "negate: 1"), px))
    (ob,) = s.obstacles
    np.testing.assert_allclose(np.sort(ob.vertices, axis=0)[[0, -1]], [[1.5, 0.0], [1.6, 1.2]], atol=1e-12)
    assert ob.signed_distance(np.array([1.0, 0.5])) == pytest.approx(0.5)


@pytest.mark.parametrize("yaml_text,key", [
    (GOOD.replace("resolution: 0.1\n", ""), "resolution: missing"),
    (GOOD.replace("negate: 0", "negate: 2"), "negate"),
    (GOOD.replace("free_thresh: 0.196", "free_thresh: 0.9"), "free_thresh"),
    (GOOD.replace("origin: [0.0, 0.0, 0.0]", "origin: [0.0, 0.0]"), "origin"),
    (GOOD.replace("m.pgm", "nothere.pgm"), "image"),
    (GOOD + "mode: raw\n", "mode"),
    (GOOD + "colour: 3\n", "colour: unknown key"),
])
def test_bad_map_file_is_one_line_naming_file_and_key(tmp_path, yaml_text, key):
    path = write_map(tmp_path, yaml_text, np.full((15, 30), 254))
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert str(path) in msg and "obstacles[0].file" in msg and "m.yaml" in msg and key in msg and "\n" not in msg


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])
def test_plan_in_the_small_flat_is_collision_free_against_the_cells(seed):
    """The search at the default settings, through the door (the refinement's NLP holds one
    constraint per rectangle of the map, 48 here, and takes minutes: left out for time); every
    exported trajectory passes the dense re-check and keeps the footprint off the occupied squares."""
    from wmr_pymoo.planner import plan, verify
    scene = load_scenario(MAPS / "small_flat.toml")
    grid = load_occupancy_grid(FLAT_YAML)
    occ = cell_centres(grid, grid.occupied)
    h = 0.5 * grid.resolution
    cells = shapely.union_all(shapely.box(occ[:, 0] - h, occ[:, 1] - h, occ[:, 0] + h, occ[:, 1] + h))  # GEOS
    shapely.prepare(cells)  # dwithin on a prepared polygon: 0.01 s per trajectory, against 0.3 s for distance
    r = plan(scene, seed=seed, refine="none")
    assert r.feasible and r.trajectories
    for traj in r.trajectories:
        assert verify(traj)["feasible"]
        xy = traj.derivative(0)(np.linspace(0.0, traj.T, 3000))  # the centre at 3,000 times
        # independent of the obstacles: no sample within R of GEOS's union of the occupied squares
        assert not shapely.dwithin(cells, shapely.points(xy), scene.robot.radius - 1e-9).any()


def test_a_png_map_reads_as_the_same_pgm(tmp_path):
    from PIL import Image
    pixels = read_pgm(MAPS / "small_flat.pgm")
    Image.fromarray(pixels).convert("RGB").save(tmp_path / "flat.png")  # colour PNG: channels averaged
    (tmp_path / "flat.yaml").write_text(FLAT_YAML.read_text().replace("small_flat.pgm", "flat.png"))
    a, b = load_occupancy_grid(FLAT_YAML), load_occupancy_grid(tmp_path / "flat.yaml")
    np.testing.assert_array_equal(a.occupied, b.occupied)
    np.testing.assert_array_equal(a.unknown, b.unknown)


@pytest.mark.parametrize("unknown", ["occupied", "free"])
def test_scene_json_keeps_the_grid_for_the_exports(tmp_path, unknown):
    """The grid a map scene was made from goes into scene.json (the ROS cell codes, compressed) and
    comes back cell for cell, with the unknown cells and the policy that made them obstacles or not."""
    import json
    from wmr_pymoo.world.scenario import scene_from_json
    text = (MAPS / "small_flat.toml").read_text().replace('file = "small_flat.yaml"',
                                                          f'file = "{FLAT_YAML}"\nunknown = "{unknown}"')
    (tmp_path / "s.toml").write_text(text)
    scene = load_scenario(tmp_path / "s.toml")
    grid = load_occupancy_grid(FLAT_YAML, unknown_occupied=unknown == "occupied")
    back = scene_from_json(json.loads(json.dumps(scene.to_json())))
    (m,) = back.maps
    assert m.name == "flat" and m.origin == grid.origin and m.resolution == grid.resolution
    assert np.array_equal(m.occupied, grid.occupied) and np.array_equal(m.unknown, grid.unknown) and m.unknown.any()
    assert m.unknown_occupied == (unknown == "occupied")
    codes = m.ros_cells().reshape(m.occupied.shape)[::-1]  # ROS rows run up from the lowest
    assert np.array_equal(codes == -1, grid.unknown) and np.array_equal(codes == 100, grid.occupied & ~grid.unknown)


# --- the YAML read by a YAML library (safe_load), in every form map files come in -------------------

BLOCK = """# as yaml.dump and many tools write it: block lists, quoted strings, comments
image: "m.pgm"          # a quoted file name
resolution: 0.1
origin:
- -10.0
- 5.0
- 0.0
negate: 0
occupied_thresh: '0.65'  # a quoted number, read as map_server reads it
free_thresh: 1.96e-1     # YAML 1.1 leaves this a string; map_server reads a number
mode: 'trinary'          # ROS 2's mode key
"""


def test_block_style_yaml_with_quotes_comments_and_mode_reads_as_the_flow_style(tmp_path):
    px = np.full((15, 30), 254)
    px[4:9, 3:7] = 0
    write_map(tmp_path, GOOD.replace("origin: [0.0, 0.0, 0.0]", "origin: [-10.0, 5.0, 0.0]"), px)
    flow = load_occupancy_grid(tmp_path / "m.yaml")
    (tmp_path / "m.yaml").write_text(BLOCK)
    block = load_occupancy_grid(tmp_path / "m.yaml")
    assert block.origin == (-10.0, 5.0, 0.0) and block.resolution == 0.1
    np.testing.assert_array_equal(block.occupied, flow.occupied)
    assert block.occupied.sum() == 20
    import yaml  # what yaml.dump writes is read back
    (tmp_path / "m.yaml").write_text(yaml.dump({"image": "m.pgm", "resolution": 0.1, "origin": [-10.0, 5.0, 0.0],
                                                "negate": 0, "occupied_thresh": 0.65, "free_thresh": 0.196}))
    assert "- -10.0" in (tmp_path / "m.yaml").read_text()
    np.testing.assert_array_equal(load_occupancy_grid(tmp_path / "m.yaml").occupied, flow.occupied)


@pytest.mark.parametrize("edit,message", [
    (lambda t: t.replace("resolution: 0.1\n", ""), "resolution: missing required key"),
    (lambda t: t.replace("origin:\n- -10.0\n- 5.0\n- 0.0\n", ""), "origin: missing required key"),
    (lambda t: t.replace("occupied_thresh: '0.65'", "occupied_thresh: '1.5'"), "occupied_thresh: out of range (got 1.5)"),
    (lambda t: t.replace("resolution: 0.1", "resolution: -0.1   # negative"), "resolution: out of range (got -0.1)"),
    (lambda t: t.replace("- 0.0\n", ""), "origin: expected [x, y, yaw] (got [-10.0, 5.0])"),
    (lambda t: t.replace("negate: 0", "negate: 2"), "negate: expected 0 or 1 (got 2)"),
    (lambda t: t.replace("mode: 'trinary'", "mode: \"fancy\""), "mode: expected trinary or scale (got 'fancy')"),
    (lambda t: t + "extra:\n- 1\n", "extra: unknown key"),
])
def test_block_style_yaml_keeps_the_one_line_errors_naming_the_file_and_the_key(tmp_path, edit, message):
    # the same checks and messages as the flow style (test_bad_map_file_is_one_line_naming_file_and_key):
    # "FILE: KEY: what is wrong (got VALUE)", the value as written, quotes and comments gone
    write_map(tmp_path, edit(BLOCK), np.full((15, 30), 254))
    path = tmp_path / "m.yaml"
    with pytest.raises(ValueError) as err:
        load_occupancy_grid(path)
    assert str(err.value).startswith(f"{path}: {message}") and "\n" not in str(err.value)


def rgba_map(tmp_path, mode: str):
    """One row of RGBA pixels: opaque black, opaque white, transparent white, nearly opaque black,
    opaque mid grey; the YAML with ``mode``."""
    from PIL import Image
    px = np.array([[[0, 0, 0, 255], [255, 255, 255, 255], [255, 255, 255, 0], [0, 0, 0, 254],
                    [128, 128, 128, 255]]], dtype=np.uint8)
    Image.fromarray(px, "RGBA").save(tmp_path / "m.png")
    (tmp_path / "m.yaml").write_text(GOOD.replace("m.pgm", "m.png") + f"mode: {mode}\n")
    return load_occupancy_grid(tmp_path / "m.yaml", unknown_occupied=False), px.astype(float)


def test_trinary_averages_the_opacity_in_scale_makes_transparent_pixels_unknown(tmp_path):
    # map_server (ROS 2): trinary's shade is the mean of R, G, B and alpha; scale's of R, G, B, and
    # any pixel that is not fully opaque is unknown
    grid, px = rgba_map(tmp_path, "trinary")
    p = (255.0 - px.mean(axis=-1)) / 255.0  # shades 0, 255, 191.25, 63.5, 159.5
    np.testing.assert_array_equal(grid.occupied, p > 0.65)
    np.testing.assert_array_equal(grid.unknown, (p <= 0.65) & (p >= 0.196))
    assert grid.occupied.tolist() == [[True, False, False, True, False]]
    assert grid.unknown.tolist() == [[False, False, True, False, True]]
    grid, px = rgba_map(tmp_path, "scale")
    assert grid.occupied.tolist() == [[True, False, False, False, False]]
    assert grid.unknown.tolist() == [[False, False, True, True, True]]  # the mid grey: no graded costs here


def test_raw_mode_is_refused_in_one_line(tmp_path):
    write_map(tmp_path, GOOD + "mode: raw\n", np.full((15, 30), 254))
    with pytest.raises(ValueError) as err:
        load_occupancy_grid(tmp_path / "m.yaml")
    msg = str(err.value)
    assert "mode: raw is not supported" in msg and str(tmp_path / "m.yaml") in msg and "\n" not in msg


@pytest.mark.parametrize("yaml_text,line", [
    (GOOD.replace("resolution: 0.1", "resolution: 0.1: 2"), 2),            # a value that is a mapping again
    (GOOD.replace("origin: [0.0, 0.0, 0.0]", "origin: [0.0, 0.0, 0.0"), 4),  # an open flow list
    ("image: m.pgm\n\tresolution: 0.1\n", 2),                              # a tab as indentation
])
def test_invalid_yaml_is_one_line_naming_the_file_and_the_line(tmp_path, yaml_text, line):
    path = write_map(tmp_path, yaml_text, np.full((15, 30), 254))
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    msg = str(err.value)
    assert str(tmp_path / "m.yaml") in msg and f"line {line}: not valid YAML" in msg and "\n" not in msg


@pytest.mark.parametrize("yaml_text,message", [
    ("", "empty"),
    ("- image: m.pgm\n", "expected 'key: value' lines (a YAML mapping), got a list"),
    ("!!python/object/apply:os.system ['echo hi']\n", "not valid YAML"),  # safe loading: no objects built
    (GOOD.replace("resolution: 0.1", "resolution: fine"), "resolution: expected a number (got 'fine')"),
    (GOOD.replace("resolution: 0.1", "resolution: -0.1"), "resolution: out of range (got -0.1)"),
    (GOOD.replace("negate: 0", "negate: 0.5"), "negate: expected 0 or 1 (got 0.5)"),
    (GOOD.replace("image: m.pgm", "image: 12"), "image: expected a file name (got 12)"),
])
def test_yaml_that_is_not_a_map_file_is_one_line(tmp_path, yaml_text, message):
    write_map(tmp_path, yaml_text, np.full((15, 30), 254))
    with pytest.raises(ValueError) as err:
        load_occupancy_grid(tmp_path / "m.yaml")
    assert message in str(err.value) and "\n" not in str(err.value)


def test_negate_may_be_a_yaml_boolean(tmp_path):
    px = np.zeros((15, 30))
    px[3:, 15] = 255
    write_map(tmp_path, GOOD.replace("negate: 0", "negate: true"), px)
    a = load_occupancy_grid(tmp_path / "m.yaml")
    write_map(tmp_path, GOOD.replace("negate: 0", "negate: 1"), px)
    np.testing.assert_array_equal(a.occupied, load_occupancy_grid(tmp_path / "m.yaml").occupied)
    assert a.occupied.sum() == 12
