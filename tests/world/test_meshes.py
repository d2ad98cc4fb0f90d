"""Meshes as they are: every connected component its own obstacle with its exact footprint (the
projection of the part below z_max), never a hull; a room of shelves with the goal in an aisle."""
import numpy as np
import pytest
import trimesh

from wmr_pymoo.world.geometry import PolygonObstacle, RegionObstacle
from wmr_pymoo.world.meshes import mesh_footprints
from wmr_pymoo.world.scenario import ScenarioError, load_scenario

# a room of shelves: 4 rows of 2 m x 0.5 m x 1.8 m shelves at x = 1..3, y = 1, 2, 3, 4 (centres),
# leaving 0.5 m aisles between rows
SHELVES = [(2.0, 1.0 + k) for k in range(4)]
SHELF_SIZE = (2.0, 0.5, 1.8)


def shelves_mesh():
    boxes = []
    for cx, cy in SHELVES:
        b = trimesh.creation.box(extents=SHELF_SIZE)
        b.apply_translation([cx, cy, SHELF_SIZE[2] / 2])
        boxes.append(b)
    return trimesh.util.concatenate(boxes)


def u_mesh():
    """A U-shaped wall 0.8 m high (extruded U: 3 x 3 m, arms 1 m thick, cavity 1 x 2 m)."""
    from shapely.geometry import Polygon
    u = Polygon([(0, 0), (3, 0), (3, 3), (2, 3), (2, 1), (1, 1), (1, 3), (0, 3)])
    return trimesh.creation.extrude_polygon(u, 0.8)


SCENE = """start = [0.4, 2.5]
goal = [{gx}, {gy}]
[workspace]
x = [0.0, 4.0]
y = [0.0, 5.0]
[limits]
v_max = 0.3
a_max = 0.1
j_max = 0.1
[timing]
segment_duration = [1.0, 60.0]
[[obstacles]]
name = "shelves"
kind = "mesh"
file = "{file}"
"""


def test_each_component_is_its_own_obstacle_with_its_footprint(tmp_path):
    shelves_mesh().export(tmp_path / "shelves.stl")
    fps = mesh_footprints(tmp_path / "shelves.stl")
    assert len(fps) == 4  # four shelves, not one hull
    for (shell, holes), (cx, cy) in zip(fps, SHELVES):  # ordered by their lowest corner
        assert not holes
        np.testing.assert_allclose(np.sort(shell, axis=0)[[0, -1]], [[cx - 1.0, cy - 0.25], [cx + 1.0, cy + 0.25]],
                                   atol=1e-9)


def test_goal_in_an_aisle_is_accepted_and_the_aisles_are_free(tmp_path):
    shelves_mesh().export(tmp_path / "shelves.stl")
    path = tmp_path / "s.toml"
    path.write_text(SCENE.format(gx=2.0, gy=1.5, file="shelves.stl"))  # middle of the first aisle
    s = load_scenario(path)
    assert [o.name for o in s.obstacles] == [f"shelves[{k}]" for k in range(1, 5)]
    assert all(isinstance(o, PolygonObstacle) for o in s.obstacles)  # boxes: rectangles, the fast path
    # every aisle centre line is 0.25 m from the shelves on both sides
    for y in (1.5, 2.5, 3.5):
        pts = np.column_stack([np.linspace(1.0, 3.0, 50), np.full(50, y)])
        d = np.min([o.signed_distance(pts) for o in s.obstacles], axis=0)
        np.testing.assert_allclose(d, 0.25, atol=1e-9)
    # scene.json records the four footprints
    js = s.to_json()["obstacles"]
    assert len(js) == 4 and all(len(o["vertices"]) == 4 for o in js)


def test_a_u_mesh_keeps_its_cavity(tmp_path):
    u_mesh().export(tmp_path / "u.stl")
    (shell, holes), = mesh_footprints(tmp_path / "u.stl")
    path = tmp_path / "s.toml"
    path.write_text(SCENE.format(gx=1.5, gy=2.2, file="u.stl").replace("start = [0.4, 2.5]", "start = [3.6, 4.5]"))
    (ob,) = load_scenario(path).obstacles  # the goal in the cavity is accepted
    assert isinstance(ob, RegionObstacle) and len(shell) == 8
    assert ob.signed_distance(np.array([1.5, 2.0])) == pytest.approx(0.5)  # 0.5 m from both arms


def test_z_max_leaves_out_what_is_above_the_robot(tmp_path):
    # a table: a 1 x 1 m top at 0.7-0.75 m on four 5 cm legs; one component
    parts = [trimesh.creation.box(extents=[1.0, 1.0, 0.05], transform=trimesh.transformations.translation_matrix(
        [0.5, 0.5, 0.725]))]
    for x in (0.025, 0.975):
        for y in (0.025, 0.975):
            parts.append(trimesh.creation.box(extents=[0.05, 0.05, 0.7],
                                              transform=trimesh.transformations.translation_matrix([x, y, 0.35])))
    table = trimesh.util.concatenate(parts)
    table.export(tmp_path / "table.stl")
    whole = mesh_footprints(tmp_path / "table.stl")
    assert sum(1 for _ in whole) == 5  # the top and four legs are five separate components
    low = mesh_footprints(tmp_path / "table.stl", z_max=0.5)  # a 0.5 m robot passes under the top
    assert len(low) == 4
    for shell, _ in low:
        assert np.ptp(shell, axis=0) == pytest.approx([0.05, 0.05])


def test_unreadable_or_flat_mesh_is_one_line(tmp_path):
    (tmp_path / "bad.stl").write_text("solid nothing\nendsolid nothing\n")
    path = tmp_path / "s.toml"
    path.write_text(SCENE.format(gx=2.0, gy=1.5, file="bad.stl"))
    with pytest.raises(ScenarioError) as err:
        load_scenario(path)
    assert "obstacles[0].file" in str(err.value) and "\n" not in str(err.value)


@pytest.mark.slow
@pytest.mark.parametrize("seed", [1, 2])
def test_plan_to_a_goal_in_an_aisle_is_collision_free_against_the_mesh(tmp_path, seed):
    """The search at the default settings (the refinement, tested on the U wall, is left out for
    time); every exported trajectory passes the dense re-check and keeps the footprint off the
    shelves' true boxes (distance computed from the boxes, not the obstacles)."""
    from wmr_pymoo.planner import plan, verify
    shelves_mesh().export(tmp_path / "shelves.stl")
    path = tmp_path / "s.toml"
    path.write_text(SCENE.format(gx=3.6, gy=1.5, file="shelves.stl").replace("start = [0.4, 2.5]",
                                                                               "start = [0.4, 1.5]"))
    scene = load_scenario(path)
    r = plan(scene, seed=seed, refine="none")
    assert r.feasible and r.trajectories
    for traj in r.trajectories:
        assert verify(traj)["feasible"]
        x, y = traj.derivative(0)(np.linspace(0.0, traj.T, 3000)).T  # the centre at 3,000 times
        for cx, cy in SHELVES:
            qx = np.abs(x - cx) - SHELF_SIZE[0] / 2
            qy = np.abs(y - cy) - SHELF_SIZE[1] / 2
            d = np.hypot(np.maximum(qx, 0), np.maximum(qy, 0)) + np.minimum(np.maximum(qx, qy), 0)
            assert d.min() >= scene.robot.radius - 1e-9
