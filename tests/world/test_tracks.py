"""Obstacle tracks (issue 34 item 3): the interpolation against its closed form, the hold before the
first and after the last sample, the speed bound, a track sampled from a constant velocity against the
``velocity`` obstacle (clearances and G to 1e-12), the scenario keys and their one-line refusals, and
scene.json keeping the samples."""
import dataclasses
import json

import numpy as np
import pytest

from wmr_pymoo.cli import main
from wmr_pymoo.problems.wmr import WMRProblem
from wmr_pymoo.trajectory.model import TrajectoryModel
from wmr_pymoo.world.clearance import ClearanceModel
from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices
from wmr_pymoo.world.scenario import ScenarioError, load_scenario, scene_from_json
from wmr_pymoo.world.tracks import ObstacleTrack, TrackError, read_csv_track


def test_the_interpolation_is_piecewise_linear_and_holds_at_both_ends():
    t = np.array([1.0, 3.0, 4.0, 8.0])
    xy = np.array([[0.0, 0.0], [2.0, 1.0], [2.0, 3.0], [-2.0, 3.0]])
    tr = ObstacleTrack(t, xy)
    # on each segment the closed form a + (t - t_a) / (t_b - t_a) (b - a)
    for a in range(3):
        for w in (0.0, 0.25, 0.5, 0.9):
            tk = t[a] + w * (t[a + 1] - t[a])
            np.testing.assert_allclose(tr.position(tk), xy[a] + w * (xy[a + 1] - xy[a]), rtol=0, atol=1e-15)
    np.testing.assert_array_equal(tr.position([-5.0, 0.0, 1.0]), xy[[0, 0, 0]])  # held at the first pose
    np.testing.assert_array_equal(tr.position([8.0, 9.0, 1e6]), xy[[3, 3, 3]])  # ... and at the last
    np.testing.assert_array_equal(tr.origin, xy[0])  # t = 0 is before the first sample
    np.testing.assert_array_equal(tr.displacement(100.0), xy[3] - xy[0])
    # the fastest segment: 2 m in 1 s (the third), against sqrt(5)/2 and 4/4
    assert tr.max_speed == pytest.approx(2.0, rel=1e-15)


def test_the_speed_bound_holds_between_any_two_times():
    # |p(t) - p(s)| <= max_speed |t - s| for every t, s (the margins' argument, docs/formulation.md),
    # on a random track, at random pairs of times inside, before and after it
    rng = np.random.default_rng(3)
    t = np.cumsum(rng.uniform(0.01, 1.0, 200))
    tr = ObstacleTrack(t, np.cumsum(rng.normal(0.0, 0.3, (200, 2)), axis=0))
    a = rng.uniform(t[0] - 5, t[-1] + 5, 100_000)
    b = np.concatenate([rng.uniform(t[0] - 5, t[-1] + 5, 50_000), a[50_000:] + rng.uniform(-0.01, 0.01, 50_000)])
    gap = np.linalg.norm(tr.position(a) - tr.position(b), axis=1)
    assert np.all(gap <= tr.max_speed * np.abs(a - b) * (1 + 1e-12) + 1e-12)
    # and it is tight: close pairs on the fastest segment move at that speed
    assert np.max(gap / np.maximum(np.abs(a - b), 1e-300)) == pytest.approx(tr.max_speed, rel=1e-6)


def sampled_like(obstacle, t):
    """The obstacle with its constant velocity replaced by a track sampled from it at the times t."""
    ref = obstacle.center if obstacle.kind == "circle" else obstacle.vertices.mean(axis=0)
    return dataclasses.replace(obstacle, velocity=np.zeros(2), track=ObstacleTrack(t, ref + t[:, None] * obstacle.velocity))


def test_a_track_of_a_constant_velocity_is_the_velocity_obstacle():
    # app4's three moving obstacles (two discs and a square), each as a 1,000-sample track of its
    # velocity over [-1, 80] s (the scene's longest travel time is 56 s): the same problem
    scene = load_scenario("app4")
    t = np.linspace(-1.0, 80.0, 1000)
    tracked = dataclasses.replace(scene, obstacles=tuple(sampled_like(ob, t) for ob in scene.obstacles))
    p1, p2 = WMRProblem(scene), WMRProblem(tracked)
    rng = np.random.default_rng(0)
    X = p1.xl + rng.random((60, p1.n_var)) * (p1.xu - p1.xl)
    a, b = p1.evaluate(X, return_as_dictionary=True), p2.evaluate(X, return_as_dictionary=True)
    np.testing.assert_array_equal(a["F"], b["F"])
    np.testing.assert_allclose(b["G"], a["G"], rtol=0, atol=1e-12)
    assert np.any(a["G"][:, p1.model.clearance_columns] > -1.0)  # some trajectories meet the obstacles
    # and with the adaptive subdivision between samples (a new scene's default; app4 pins the margin)
    adaptive = [WMRProblem(dataclasses.replace(s, between_samples="adaptive")) for s in (scene, tracked)]
    a2, b2 = (p.evaluate(X, return_as_dictionary=True) for p in adaptive)
    np.testing.assert_allclose(b2["G"], a2["G"], rtol=0, atol=1e-12)
    assert np.any(a2["G"] != a["G"])  # it did subdivide somewhere
    # the brute-force per-sample clearances (fcl at every point) agree too
    P = rng.uniform([-0.6, -0.4], [2.6, 3.0], (300, 2))
    T = rng.uniform(-1.0, 80.0, 300)  # on the track's span (outside it the track holds, the velocity does not)
    c1 = ClearanceModel(scene.obstacles, scene.robot.radius).clearance(P, T)
    c2 = ClearanceModel(tracked.obstacles, scene.robot.radius).clearance(P, T)
    np.testing.assert_allclose(c2, c1, rtol=0, atol=1e-12)
    np.testing.assert_allclose(TrajectoryModel(tracked).clearance.obstacle_speeds,
                               [np.linalg.norm(ob.velocity) for ob in scene.obstacles], rtol=1e-12)


def test_after_the_last_sample_the_obstacle_stays_where_it_stopped():
    # a disc that walks 1 m in 2 s and stops at (1, 0): after t = 2 s the clearance is that of a fixed
    # disc at (1, 0) (an independent distance: |p - c| - r - R)
    tr = ObstacleTrack([0.0, 2.0], [[0.0, 0.0], [1.0, 0.0]])
    model = ClearanceModel([CircleObstacle("walker", np.zeros(2), 0.2, track=tr)], 0.1)
    P = np.array([[1.5, 0.0], [1.0, 0.7], [0.5, -0.5]])
    for t in (2.0, 3.0, 1e4):
        d = model.clearance(P, np.full(3, t))[:, 0]
        np.testing.assert_allclose(d, np.linalg.norm(P - [1.0, 0.0], axis=1) - 0.3, rtol=0, atol=1e-9)
    # and halfway, at (0.5, 0)
    np.testing.assert_allclose(model.clearance(P, np.ones(3))[:, 0], np.linalg.norm(P - [0.5, 0.0], axis=1) - 0.3,
                               atol=1e-9)
    assert model.min_clearance(P, np.full(3, 50.0)) == pytest.approx(np.linalg.norm(P - [1.0, 0.0], axis=1) - 0.3)


SCENE = """name = "walk"
length_unit = "cm"
start = [0.0, 0.0]
goal = [300.0, 0.0]

[workspace]
x = [-50.0, 350.0]
y = [-100.0, 100.0]

[robot]
preset = "paper"

[limits]
v_max = 0.3
a_max = 0.2
j_max = 0.5

[[obstacles]]
name = "walker"
kind = "{kind}"
{shape}
{motion}
"""
CIRCLE = "radius = 10.0"
SQUARE = "size = [20.0, 20.0]"


def scene_file(tmp_path, csv_text, kind="circle", shape=CIRCLE, motion='track = "walk.csv"'):
    (tmp_path / "walk.csv").write_text(csv_text)
    path = tmp_path / "scene.toml"
    path.write_text(SCENE.format(kind=kind, shape=shape, motion=motion))
    return path


def test_a_csv_track_is_read_in_the_files_length_unit_and_placed_by_its_first_sample(tmp_path):
    scene = load_scenario(scene_file(tmp_path, "t,y,x\n0,-80,150\n10,80,150\n20,80,150\n"))  # columns in any order
    (ob,) = scene.obstacles
    np.testing.assert_array_equal(ob.center, [1.5, -0.8])  # no center key: the track's p(0), in m
    np.testing.assert_allclose(ob.at(5.0), [1.5, 0.0], atol=1e-15)
    assert ob.max_speed == pytest.approx(0.16) and ob.track.source.endswith("walk.csv")
    square = load_scenario(scene_file(tmp_path, "t,x,y,heading\n0,150,-80,0.5\n10,150,80,0.5\n", "rectangle",
                                      "center = [150.0, -80.0]\n" + SQUARE))
    np.testing.assert_allclose(square.obstacles[0].at(10.0).mean(axis=0), [1.5, 0.8], atol=1e-15)


def test_scene_json_keeps_the_samples(tmp_path):
    scene = load_scenario(scene_file(tmp_path, "t,x,y\n0,150,-80\n10,150,80\n12.5,100,80\n"))
    data = json.loads(json.dumps(scene.to_json()))  # as written, as read
    (tmp_path / "walk.csv").unlink()  # not needed any more
    back = scene_from_json(data)
    tr, tr2 = scene.obstacles[0].track, back.obstacles[0].track
    np.testing.assert_array_equal(tr2.t, tr.t)
    np.testing.assert_array_equal(tr2.xy, tr.xy)  # full precision
    assert tr2.source == tr.source and back.obstacles[0].moving
    np.testing.assert_array_equal(back.obstacles[0].at(11.0), scene.obstacles[0].at(11.0))


@pytest.mark.parametrize("csv_text, message", [
    ("t,x,y\n0,150,-80\n", "walk.csv: a track needs at least 2 samples, got 1"),
    ("t,x,y\n0,150,-80\n5,150,0\n5,150,80\n", "walk.csv: row 4, column t: times must increase strictly (5.0 after 5.0)"),
    ("t,x,y\n0,150,-80\n5,150,0\n4,150,80\n", "row 4, column t: times must increase strictly"),
    ("t,x,y\n0,150,-80\n5,nan,0\n", "walk.csv: row 3, column x: expected a finite number in [-1e+07, 1e+07] cm, got nan"),
    ("t,x,y\n0,150,-80\n5,150,2e9\n", "row 3, column y: expected a finite number in [-1e+07, 1e+07] cm"),
    ("t,x,y\n0,150,-80\ninf,150,0\n", "row 3, column t: expected a finite number"),
    ("t,x,y\n0,150,-80\n5,150,abc\n", "walk.csv: row 3, column y: expected a number, got 'abc'"),
    ("t,x,y\n0,150,-80\n5,150\n", "walk.csv: row 3: expected 3 columns (t,x,y), got 2"),
    ("t,x,z\n0,150,-80\n", "walk.csv: row 1: expected the header columns t, x, y and optionally heading, got t,x,z"),
    ("", "walk.csv: empty track file"),
])
def test_a_bad_track_file_is_refused_in_one_line_naming_file_row_and_column(tmp_path, csv_text, message):
    with pytest.raises(ScenarioError) as err:
        load_scenario(scene_file(tmp_path, csv_text))
    text = str(err.value)
    assert message in text and "obstacles[0].track" in text and "scene.toml" in text and "\n" not in text


@pytest.mark.parametrize("kind, shape, motion, message", [
    ("circle", CIRCLE, 'track = "walk.csv"\nvelocity = [1.0, 0.0]', "obstacles[0].track: give either velocity or track, not both"),
    ("circle", "center = [150.0, -70.0]\n" + CIRCLE, 'track = "walk.csv"',
     "obstacles[0].center: contradicts the track, which is at [150, -80] cm at t = 0"),
    ("circle", CIRCLE, 'track = "missing.csv"', "obstacles[0].track: "),
    ("circle", CIRCLE, 'track = "walk.txt"', "obstacles[0].track: expected a .csv file"),
    ("circle", CIRCLE, 'track_topic = "/p"', "obstacles[0].track_topic: needs track"),
    ("circle", CIRCLE, 'track = "walk.csv"\ntrack_topic = "/people/0/pose"', "obstacles[0].track: "),
])
def test_contradictions_are_refused_in_one_line(tmp_path, kind, shape, motion, message):
    with pytest.raises(ScenarioError) as err:
        load_scenario(scene_file(tmp_path, "t,x,y\n0,150,-80\n10,150,80\n", kind, shape, motion))
    assert message in str(err.value) and "\n" not in str(err.value)


def test_a_turning_disc_is_fine_and_the_cli_refuses_a_bad_track_with_exit_2(tmp_path, capsys):
    scene = load_scenario(scene_file(tmp_path, "t,x,y,heading\n0,150,-80,0\n10,150,80,3\n"))
    np.testing.assert_array_equal(scene.obstacles[0].track.heading, [0.0, 3.0])  # a disc turns into itself
    path = scene_file(tmp_path, "t,x,y\n0,150,-80\n0,150,80\n")
    assert main(["run", str(path), "--pop", "10", "--gen", "1", "--quiet", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and "walk.csv: row 3, column t: times must increase strictly" in err
    assert not (tmp_path / "o").exists()


def test_read_csv_track_alone():
    with pytest.raises(TrackError, match="cannot read the track"):
        read_csv_track("/nonexistent/walk.csv")
    tr = ObstacleTrack([0.0, 1.0], [[0.0, 0.0], [3.0, 4.0]])
    assert tr.max_speed == 5.0 and "2 samples" in repr(tr)
    ob = PolygonObstacle("sq", np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]), track=tr)
    np.testing.assert_allclose(ob.at(0.5), ob.vertices + [1.5, 2.0])


def test_a_scene_refuses_a_velocity_beside_a_track():
    from wmr_pymoo.model.robot import Limits, RobotParams
    from wmr_pymoo.world.scene import Scene
    tr = ObstacleTrack([0.0, 1.0], [[1.0, 1.0], [1.0, 2.0]])
    kwargs = dict(name="s", robot=RobotParams(), limits=Limits(0.3, 0.2, 0.5), workspace=(-1.0, 3.0, -1.0, 3.0), start=np.zeros(2), goal=np.array([2.0, 0.0]))
    with pytest.raises(ValueError, match=r"obstacles\[0\]\.track: give either a velocity or a track, not both"):
        Scene(obstacles=(CircleObstacle("c", np.ones(2), 0.1, np.array([0.1, 0.0]), tr),), **kwargs)
    with pytest.raises(ValueError, match=r"obstacles\[0\]\.track: expected an ObstacleTrack"):
        Scene(obstacles=(CircleObstacle("c", np.ones(2), 0.1, track=[[0.0, 1.0, 1.0]]),), **kwargs)
    assert Scene(obstacles=(CircleObstacle("c", np.ones(2), 0.1, track=tr),), **kwargs).obstacles[0].moving


def _pose_bag(path, stamps_ns, xy, yaw, topic="/p", msgtype="geometry_msgs/msg/PoseStamped"):
    rosbags = pytest.importorskip("rosbags")  # noqa: F841  (the ros extra)
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_typestore
    store = get_typestore(Stores.ROS2_HUMBLE)
    T = store.types
    with Writer(path, version=8) as writer:
        conn = writer.add_connection(topic, msgtype, typestore=store)
        for ns, (x, y), h in zip(stamps_ns, xy, yaw):
            if msgtype == "geometry_msgs/msg/PoseStamped":
                msg = T[msgtype](T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](ns // 10**9, ns % 10**9), "map"),
                                 T["geometry_msgs/msg/Pose"](T["geometry_msgs/msg/Point"](x, y, 0.0),
                                                             T["geometry_msgs/msg/Quaternion"](0.0, 0.0, np.sin(h / 2),
                                                                                               np.cos(h / 2))))
            else:
                msg = T[msgtype](T["std_msgs/msg/Header"](T["builtin_interfaces/msg/Time"](ns // 10**9, ns % 10**9), "map"),
                                 T["geometry_msgs/msg/Point"](x, y, 0.0))
            writer.write(conn, ns, store.serialize_cdr(msg, msgtype))


def test_a_bag_track_starts_at_its_first_stamp_in_metres_with_the_quaternions_yaw(tmp_path):
    from wmr_pymoo.world.bags import read_bag_track
    ns = [1_700_000_000_900_000_000, 1_700_000_001_150_000_001, 1_700_000_003_000_000_000]
    _pose_bag(tmp_path / "b", ns, [(1.0, 2.0), (1.5, 2.0), (1.5, 3.0)], [0.0, 2.5, -3.0])
    tr = read_bag_track(tmp_path / "b", "/p")
    np.testing.assert_array_equal(tr.t, [0.0, 0.250000001, 2.1])  # exact ns differences, then seconds
    np.testing.assert_array_equal(tr.xy, [[1.0, 2.0], [1.5, 2.0], [1.5, 3.0]])
    np.testing.assert_allclose(tr.heading, [0.0, 2.5, -3.0], atol=1e-12)  # yaw of (0, 0, sin h/2, cos h/2)
    (storage,) = [p for p in (tmp_path / "b").iterdir() if p.name != "metadata.yaml"]
    np.testing.assert_array_equal(read_bag_track(storage, "/p").t, tr.t)  # the storage file names the bag too


@pytest.mark.parametrize("case, message", [
    ("topic", "topic /q: the bag has no such topic (topics: /p)"),
    ("type", "expected geometry_msgs/msg/PoseStamped messages, the topic has geometry_msgs/msg/PointStamped"),
    ("order", "row 2, column header.stamp: times must increase strictly"),
    ("missing", "no such bag"),
    ("nan", "row 2, column pose.position.x: expected a finite number"),
])
def test_a_bad_bag_track_is_refused_in_one_line(tmp_path, case, message):
    from wmr_pymoo.world.bags import read_bag_track
    ns, xy = [10**9, 2 * 10**9], [(1.0, 2.0), (1.5, 2.0)]
    if case == "type":
        _pose_bag(tmp_path / "b", ns, xy, [0, 0], msgtype="geometry_msgs/msg/PointStamped")
    elif case == "order":
        _pose_bag(tmp_path / "b", [2 * 10**9, 2 * 10**9], xy, [0, 0])
    elif case == "nan":
        _pose_bag(tmp_path / "b", ns, [(1.0, 2.0), (np.nan, 2.0)], [0, 0])
    elif case != "missing":
        _pose_bag(tmp_path / "b", ns, xy, [0, 0])
    with pytest.raises(TrackError) as err:
        read_bag_track(tmp_path / "b", "/q" if case == "topic" else "/p")
    assert message in str(err.value) and "\n" not in str(err.value) and str(tmp_path / "b") in str(err.value)


def test_a_tracked_problem_pickles(tmp_path):
    # pymoo checkpoints and Dask workers pickle the problem: the tracks come back whole
    import pickle
    scene = load_scenario(scene_file(tmp_path, "t,x,y\n0,150,-80\n10,150,80\n12.5,100,80\n"))
    p = WMRProblem(scene)
    q = pickle.loads(pickle.dumps(p))
    X = p.xl + np.random.default_rng(1).random((10, p.n_var)) * (p.xu - p.xl)
    np.testing.assert_array_equal(q.evaluate(X, return_as_dictionary=True)["G"],
                                  p.evaluate(X, return_as_dictionary=True)["G"])
    assert q.scene.obstacles[0].track.max_speed == scene.obstacles[0].track.max_speed


def rotating_square(heading=(0.0, 0.5, 0.5, -1.0)):
    """A 0.4 x 0.2 m rectangle turned by 10 deg at t = 0, its centre on a track with headings (rad)."""
    t = np.array([0.0, 2.0, 3.0, 6.0])
    xy = np.array([[1.0, 0.0], [1.5, 0.5], [1.5, 0.5], [0.5, 1.0]])
    tr = ObstacleTrack(t, xy, np.array(heading))
    return PolygonObstacle("sq", rectangle_vertices(xy[0], (0.4, 0.2), 10.0), track=tr), tr


def test_a_turning_rectangle_is_the_rectangle_turned_by_the_heading_at_each_time():
    from wmr_pymoo.world.geometry import rectangle_vertices
    ob, tr = rotating_square()
    assert ob.turning and tr.max_turn_rate == pytest.approx(0.5)  # 1.5 rad in 3 s
    rng = np.random.default_rng(4)
    model = ClearanceModel([ob], 0.1)
    for t in (0.0, 1.0, 2.5, 4.0, 6.0, 9.0):
        # independent: the rectangle built at its pose at t, centre p(t), angle 10 deg + (theta(t) - theta(0))
        theta = np.interp(t, tr.t, tr.heading) - tr.heading[0]
        centre = [np.interp(t, tr.t, tr.xy[:, 0]), np.interp(t, tr.t, tr.xy[:, 1])]
        there = PolygonObstacle("at t", rectangle_vertices(centre, (0.4, 0.2), 10.0 + np.degrees(theta)))
        np.testing.assert_allclose(ob.at(t), there.vertices, rtol=0, atol=1e-12)
        P = rng.uniform([-0.5, -1.0], [2.5, 2.0], (200, 2))
        want = there.signed_distance(P) - 0.1
        np.testing.assert_allclose(model.clearance(P, np.full(200, t))[:, 0], want, rtol=0, atol=1e-6)  # fcl's box
        # and the search's batched evaluation (exact planar distances, each point its own trajectory)
        zero = np.zeros((200, 1))
        got = -model.critical_clearance(P[:, None], np.full((200, 1), t), zero, zero, None, planar=True)[:, 0]
        np.testing.assert_allclose(got, want, rtol=0, atol=1e-12)
        # with the floor of 1 m (the broadphase on the turned-back points picks the pairs)
        floored = -model.critical_clearance(P[:, None], np.full((200, 1), t), zero, zero, 1.0, planar=True)[:, 0]
        np.testing.assert_allclose(floored, np.minimum(want, 1.0), rtol=0, atol=1e-12)


def test_no_point_of_a_turning_obstacle_moves_faster_than_its_max_speed():
    # |place(u, t) - place(u, s)| <= (V + Omega rho) |t - s| for every vertex u (the margins' bound)
    ob, tr = rotating_square()
    rng = np.random.default_rng(6)
    a = rng.uniform(-1.0, 8.0, 20_000)
    b = a + rng.uniform(-0.02, 0.02, 20_000)
    V = tr.max_speed
    assert ob.max_speed == pytest.approx(V + 0.5 * np.max(np.linalg.norm(ob.vertices - tr.xy[0], axis=1)))
    for u in ob.vertices:
        gap = np.linalg.norm(ob.place(u, a) - ob.place(u, b), axis=1)
        assert np.all(gap <= ob.max_speed * np.abs(a - b) * (1 + 1e-12) + 1e-15)
    assert ob.to_frame(ob.place(ob.vertices, 4.2), 4.2) == pytest.approx(ob.vertices, abs=1e-14)


def test_a_turning_rectangle_in_a_scenario_and_a_constant_heading_that_does_not_turn(tmp_path):
    turn = load_scenario(scene_file(tmp_path, "t,x,y,heading\n0,150,-80,0\n10,150,80,0.5\n", "rectangle",
                                    "center = [150.0, -80.0]\n" + SQUARE))
    (ob,) = turn.obstacles
    assert ob.turning and ob.track.max_turn_rate == pytest.approx(0.05)
    edge = np.diff(ob.at(10.0)[:2], axis=0)[0]
    assert np.arctan2(edge[1], edge[0]) == pytest.approx(0.5)  # turned by 0.5 rad at 10 s
    still = load_scenario(scene_file(tmp_path, "t,x,y,heading\n0,150,-80,0.3\n10,150,80,0.3\n", "rectangle",
                                     "center = [150.0, -80.0]\n" + SQUARE))
    assert not still.obstacles[0].turning  # a constant heading: the shape as given
    np.testing.assert_allclose(still.obstacles[0].at(10.0), still.obstacles[0].vertices + [0.0, 1.6], atol=1e-15)


def test_an_oriented_footprint_beside_a_tracked_obstacle_is_refused_in_one_line(tmp_path):
    """The footprint's clearance and NLP rows turn the robot in the frame of an obstacle moving at
    constant velocity only: a scene with both is refused, by the file's reader (naming the file) and
    by Scene itself, rather than planned with a frame that ignores the track."""
    import dataclasses

    path = scene_file(tmp_path, "t,x,y\n0,150,-80\n10,150,80\n")
    path.write_text(path.read_text().replace('preset = "paper"', 'preset = "paper"\nfootprint = [[-10, -5], [10, -5], [10, 5], [-10, 5]]'))
    with pytest.raises(ScenarioError) as exc:
        load_scenario(path)
    assert str(exc.value).startswith(f"{path}: robot.footprint: an oriented footprint beside an obstacle that follows "
                                     "a track ('walker') is not supported yet") and "\n" not in str(exc.value)
    scene = load_scenario(scene_file(tmp_path, "t,x,y\n0,150,-80\n10,150,80\n"))
    robot = dataclasses.replace(scene.robot, footprint=((-0.1, -0.05), (0.1, -0.05), (0.1, 0.05), (-0.1, 0.05)))
    with pytest.raises(ValueError, match="robot.footprint: an oriented footprint beside an obstacle that follows a track"):
        dataclasses.replace(scene, robot=robot)
