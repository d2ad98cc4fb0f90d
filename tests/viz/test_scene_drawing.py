"""The scene as figures draw it: names where they can be read (inside their obstacle, inside the
window, a map's components named once), the headings a scene sets, the legend outside the map."""
import dataclasses

import matplotlib.pyplot as plt
import numpy as np
import pytest

from wmr_pymoo import viz
from wmr_pymoo.world.geometry import RegionObstacle
from wmr_pymoo.world.polygons import label_point
from wmr_pymoo.world.scenario import load_scenario


def arena_scenario(tmp_path):
    """A 384 x 384-cell arena (5 cm cells, 19.2 m) with a wall 8 cells thick all round and nine
    pillars of 16 x 16 cells on a 3 x 3 grid: ten connected components."""
    px = np.full((384, 384), 254, dtype=np.uint8)
    px[:8], px[-8:], px[:, :8], px[:, -8:] = 0, 0, 0, 0
    for i in (96, 192, 288):
        for j in (96, 192, 288):
            px[i - 8:i + 8, j - 8:j + 8] = 0
    (tmp_path / "arena.pgm").write_bytes(b"P5\n384 384\n255\n" + px.tobytes())
    (tmp_path / "arena.yaml").write_text("image: arena.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n"
                                        "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    (tmp_path / "arena.toml").write_text(
        'name = "arena"\nstart = [2.0, 2.0]\ngoal = [17.0, 17.0]\n[workspace]\nx = [0.5, 18.7]\ny = [0.5, 18.7]\n'
        '[limits]\nv_max = 0.5\na_max = 0.5\nj_max = 0.5\n[timing]\nsegment_duration = [0.5, 30.0]\n'
        '[[obstacles]]\nname = "arena"\nkind = "occupancy_grid"\nfile = "arena.yaml"\n')
    return load_scenario(tmp_path / "arena.toml")


def test_a_maps_components_are_named_once_in_the_legend(tmp_path):
    scene = arena_scenario(tmp_path)
    assert len(scene.obstacles) == 10  # the wall and nine pillars
    fig = viz.plot_scene(scene)
    ax = fig.axes[0]
    assert [t.get_text() for t in ax.texts] == []  # no arena[1] ... arena[10] over the map
    labels = ax.get_legend_handles_labels()[1]
    assert "arena: 10 occupied regions" in labels and "obstacle" not in labels
    plt.close(fig)


def test_a_name_lies_inside_its_obstacle_even_with_a_hole():
    # a wall 1 m thick around a 2 x 2 room: the centroid (2, 2) is in the room; the point of the wall
    # farthest from its rings is in a corner, x from the two outer sides and from the room's
    # corner, (1 - x) sqrt(2) away: x = sqrt(2) / (1 + sqrt(2)) = 0.586 m deep
    shell = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)
    hole = np.array([[1, 1], [3, 1], [3, 3], [1, 3]], float)
    ring = RegionObstacle("wall", shell, (hole,), (shell,))
    p = label_point(shell, (hole,))
    assert ring.signed_distance(p[None])[0] == pytest.approx(-np.sqrt(2) / (1 + np.sqrt(2)), abs=5e-3)
    assert label_point(shell, (hole,), window=(5, 6, 5, 6)) is None  # nothing of it in the window
    # app1's obstacles reach past the workspace: each name sits inside its obstacle and inside the window
    scene = load_scenario("app1")
    fig, ax = plt.subplots()
    viz.draw_scene(ax, scene)
    x0, x1 = ax.get_xlim()
    y0, y1 = ax.get_ylim()
    texts = {t.get_text(): np.array(t.xy) for t in ax.texts}
    assert set(texts) == {"obstacle 1", "obstacle 2"}
    for ob in scene.obstacles:
        q = texts[ob.name]
        assert ob.signed_distance(q[None])[0] < 0 and x0 < q[0] < x1 and y0 < q[1] < y1
    plt.close(fig)


def test_headings_the_scene_sets_are_drawn_as_arrows():
    scene = dataclasses.replace(load_scenario("app1"), start_heading=np.pi / 2, goal_heading=0.0)
    fig = viz.plot_scene(scene)
    ax = fig.axes[0]
    L = 2.5 * scene.robot.radius
    arrows = [t for t in ax.texts if t.arrow_patch is not None]
    heads = sorted(tuple(np.round(a.xy, 9)) for a in arrows)
    assert heads == sorted([tuple(np.round(scene.start + [0.0, L], 9)), tuple(np.round(scene.goal + [L, 0.0], 9))])
    labels = ax.get_legend_handles_labels()[1]
    assert "start heading 90°" in labels and "goal heading 0°" in labels
    plt.close(fig)


def test_a_tracked_obstacle_is_drawn_where_its_track_puts_it_with_its_track():
    # the example scene's person: its disc at each drawn time is at the track's position then (the
    # samples interpolated independently here), and the recorded path is drawn as a dotted line
    from pathlib import Path
    scene = load_scenario(Path(__file__).resolve().parents[2] / "examples" / "scenes" / "tracked_obstacle.toml")
    person = scene.obstacles[1]
    times = [0.0, 5.0, 12.0, 40.0]
    fig, ax = plt.subplots()
    viz.draw_scene(ax, scene, times)
    discs = [p for p in ax.patches if getattr(p, "radius", None) == person.radius]
    tr = person.track
    want = [[np.interp(t, tr.t, tr.xy[:, 0]), np.interp(t, tr.t, tr.xy[:, 1])] for t in times]
    np.testing.assert_allclose([d.center for d in discs], want, rtol=0, atol=1e-12)
    np.testing.assert_allclose(want[2], [1.8, 1.4], atol=1e-12)  # standing still from 10 s to 14 s
    dotted = [line for line in ax.lines if line.get_linestyle() == ":" and len(line.get_xdata()) == tr.n_samples]
    assert len(dotted) == 1
    plt.close(fig)


@pytest.mark.slow  # imports bokeh: 4 s on the shared machine
def test_the_viewer_moves_a_tracked_obstacle_by_its_tracks_samples():
    pytest.importorskip("bokeh")
    from pathlib import Path
    from wmr_pymoo.viz.viewer import _moving_data
    scene = load_scenario(Path(__file__).resolve().parents[2] / "examples" / "scenes" / "tracked_obstacle.toml")
    person = scene.obstacles[1]
    data = _moving_data(person)
    tr = person.track
    assert data["track"]["t"] == tr.t.tolist()
    # the page adds interp(t, track.t, dx) to the rings at t = 0 (at_time): the samples' displacements
    np.testing.assert_array_equal(np.column_stack([data["track"]["dx"], data["track"]["dy"]]), tr.xy - tr.xy[0])
    assert "track" not in _moving_data(dataclasses.replace(person, track=None, velocity=np.array([0.1, 0.0])))
    assert "th" not in data["track"]  # a disc does not turn
    # a turning square: the turn at the samples and its pivot, as at_time rotates the rings about it
    from wmr_pymoo.world.geometry import PolygonObstacle, rectangle_vertices
    from wmr_pymoo.world.tracks import ObstacleTrack
    tr = ObstacleTrack([0.0, 2.0, 4.0], [[1.0, 1.0], [2.0, 1.0], [2.0, 2.0]], [0.5, 1.0, 2.0])
    square = PolygonObstacle("sq", rectangle_vertices([1.0, 1.0], (0.4, 0.4)), track=tr)
    data = _moving_data(square)
    np.testing.assert_allclose(data["track"]["th"], [0.0, 0.5, 1.5])
    assert data["pivot"] == [1.0, 1.0]
    # what the page computes at t = 3 s (pivot + d + R(a)(ring - pivot), a and d interpolated) is the square there
    a, d = np.interp(3.0, tr.t, data["track"]["th"]), [np.interp(3.0, tr.t, data["track"][k]) for k in ("dx", "dy")]
    ring = np.column_stack([data["rx"][0], data["ry"][0]]) - 1.0
    page = 1.0 + np.array(d) + ring @ np.array([[np.cos(a), np.sin(a)], [-np.sin(a), np.cos(a)]])
    np.testing.assert_allclose(page, square.at(3.0), atol=1e-12)
