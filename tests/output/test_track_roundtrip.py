"""Issue 34 item 4, the round trip through ROS 2 bags: a person's poses recorded in a bag (written here
with ``rosbags``) become a moving obstacle's track, the scene is planned, the plan is exported as a
bag (``wmr-plan export RUN --format rosbag2``), and every message read back with ``rosbags`` is
checked against the plan's own CSV (``best.csv``) and against the recorded poses."""
import csv
import shutil

import numpy as np
import pytest

from wmr_pymoo.cli import main

rosbags = pytest.importorskip("rosbags")  # the ros extra (and the test extra)
from rosbags.highlevel import AnyReader  # noqa: E402
from rosbags.rosbag2 import Writer  # noqa: E402
from rosbags.typesys import Stores, get_typestore  # noqa: E402

STORE = get_typestore(Stores.ROS2_HUMBLE)
TOPIC = "/people/0/pose"
RECORD_NS = 1_767_225_600_123_456_789  # the person's first stamp: the track's t = 0
START = "1767225600.5"  # the exported plan's t = 0
START_NS = 1_767_225_600_500_000_000


def person(t):
    """The recorded person: from (1.2, 1.4) m south-east at 0.12 m/s for 8 s, then standing; heading
    along the walk (a disc: the heading does not change its shape)."""
    s = np.minimum(t, 8.0)
    return np.column_stack([1.2 + 0.12 * s * 0.6, 1.4 - 0.12 * s * 0.8]), np.full(len(t), np.arctan2(-0.8, 0.6))


def write_pose_bag(path, t):
    """A bag of ``geometry_msgs/msg/PoseStamped`` on ``TOPIC`` at the times t (s after RECORD_NS)."""
    Pose, Header, Time = (STORE.types[k] for k in ("geometry_msgs/msg/PoseStamped", "std_msgs/msg/Header",
                                                    "builtin_interfaces/msg/Time"))
    Point, Quat, PoseT = (STORE.types[k] for k in ("geometry_msgs/msg/Point", "geometry_msgs/msg/Quaternion",
                                                    "geometry_msgs/msg/Pose"))
    xy, heading = person(t)
    with Writer(path, version=8) as writer:
        conn = writer.add_connection(TOPIC, "geometry_msgs/msg/PoseStamped", typestore=STORE)
        for tk, p, h in zip(t, xy, heading):
            ns = RECORD_NS + int(round(tk * 1e9))
            msg = Pose(Header(Time(ns // 10**9, ns % 10**9), "map"),
                       PoseT(Point(float(p[0]), float(p[1]), 0.0), Quat(0.0, 0.0, float(np.sin(h / 2)), float(np.cos(h / 2)))))
            writer.write(conn, ns, STORE.serialize_cdr(msg, "geometry_msgs/msg/PoseStamped"))


SCENE = """name = "bag person"
length_unit = "cm"
start = [30.0, 30.0]
goal = [270.0, 170.0]

[workspace]
x = [0.0, 300.0]
y = [0.0, 200.0]

[robot]
preset = "turtlebot3_burger"

[path]
segments = 4

[[obstacles]]
name = "person"
kind = "circle"
radius = 20.0
track = "people"
track_topic = "/people/0/pose"
"""


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[k]) for r in rows[1:]]) for k, name in enumerate(rows[0])}


@pytest.mark.slow  # plans (a small search, no refinement) and writes figures: about 5 s
def test_a_bag_track_plans_and_the_exported_bag_matches_the_plans_csv(tmp_path):
    t_rec = np.linspace(0.0, 12.0, 61)  # 5 Hz for 12 s
    write_pose_bag(tmp_path / "people", t_rec)
    (tmp_path / "scene.toml").write_text(SCENE)
    run = tmp_path / "run"
    n = 401
    assert main(["run", str(tmp_path / "scene.toml"), "--pop", "20", "--gen", "4", "--refine", "none", "--quiet",
                 "--samples", "40", "--export-samples", str(n), "--out", str(run)]) == 0
    shutil.rmtree(tmp_path / "people")  # the run folder is self-contained: scene.json holds the samples
    best = read_csv(run / "best.csv")
    T = best["t"][-1]
    # a rate that puts the bag's samples at the CSV's: t_k = k T / (n - 1)
    rate = (n - 1) / T
    out = tmp_path / "plan_bag"
    assert main(["export", str(run), "--format", "rosbag2", "--rate", repr(float(rate)), "--start-time", START,
                 "--output", str(out)]) == 0
    bag = {}
    with AnyReader([out], default_typestore=STORE) as reader:
        for conn, timestamp, raw in reader.messages():
            bag.setdefault(conn.topic, []).append((timestamp, reader.deserialize(raw, conn.msgtype)))
    stamp = lambda h: h.stamp.sec * 10**9 + h.stamp.nanosec
    # times: one message per CSV row on every per-sample topic, stamped START + round(t 1e9) (the
    # stamp rule); a CSV row and its message may be one rounding of k/rate against k T/(n - 1) apart
    want_ns = START_NS + np.rint(best["t"] * 1e9).astype(np.int64)
    for topic in ("/cmd_vel", "/odom", "/joint_states", "/footprint", "/obstacles/moving"):
        got = np.array([r for r, _ in bag[topic]])
        assert len(got) == n and np.max(np.abs(got - want_ns)) <= 1, topic
    odom = [m for _, m in bag["/odom"]]
    ns = np.array([stamp(m.header) for m in odom])
    assert np.array_equal(ns, [r for r, _ in bag["/odom"]])  # record time = header stamp
    # the messages are the trajectory at their whole-nanosecond stamps, the CSV at t_k: they differ by
    # at most |stamp - t_k| (<= 0.5 ns + one rounding) times the column's rate of change, which the
    # CSV's own difference quotients bound (twice them, for the curvature between rows)
    dt = np.abs((ns - START_NS) / 1e9 - best["t"])
    assert dt.max() <= 1.01e-9

    def close(values, column):
        rate_of_change = 2 * np.max(np.abs(np.diff(best[column]) / np.diff(best["t"])))
        np.testing.assert_allclose(values, best[column], rtol=0, atol=1e-12 + dt.max() * rate_of_change)

    close([m.pose.pose.position.x for m in odom], "x")
    close([m.pose.pose.position.y for m in odom], "y")
    yaw = np.array([2 * np.arctan2(m.pose.pose.orientation.z, m.pose.pose.orientation.w) for m in odom])
    close(best["theta"] + np.angle(np.exp(1j * (yaw - best["theta"]))), "theta")
    close([m.twist.twist.linear.x for m in odom], "v")
    close([m.twist.twist.angular.z for m in odom], "omega")
    cmd = [m for _, m in bag["/cmd_vel"]]
    close([m.twist.linear.x for m in cmd], "v")
    close([m.twist.angular.z for m in cmd], "omega")
    joints = [m for _, m in bag["/joint_states"]]
    close([m.velocity[0] for m in joints], "omega_right")
    close([m.velocity[1] for m in joints], "omega_left")
    close([m.effort[0] for m in joints], "tau_r")
    close([m.effort[1] for m in joints], "tau_l")
    (_, plan), = bag["/plan"]
    close([p.pose.position.x for p in plan.poses], "x")
    close([p.pose.position.y for p in plan.poses], "y")
    # the person in the exported bag is where the recording put it: the recorded samples interpolated
    # (independently, np.interp on the written poses) at the message's time, held after the last one
    rec_xy, _ = person(t_rec)
    for (r, msg) in bag["/obstacles/moving"]:
        (m,) = msg.markers
        tk = (r - START_NS) / 1e9
        want = [np.interp(tk, t_rec, rec_xy[:, 0]), np.interp(tk, t_rec, rec_xy[:, 1])]
        np.testing.assert_allclose([m.pose.position.x, m.pose.position.y], want, rtol=0, atol=1e-12)
        assert m.scale.x == pytest.approx(0.4)
    assert "/obstacles/static" not in bag  # the person is the only obstacle, and it moves


def test_a_turning_obstacles_marker_is_its_outline_where_and_as_turned_as_it_is():
    # the LINE_LIST of a rectangle whose track turns: each edge between the vertices of the rectangle
    # built at its pose (centre and angle interpolated from the samples, independently)
    from wmr_pymoo.output import ros_messages as rm
    from wmr_pymoo.world.geometry import PolygonObstacle, rectangle_vertices
    from wmr_pymoo.world.tracks import ObstacleTrack
    tr = ObstacleTrack([0.0, 4.0], [[1.0, 1.0], [2.0, 1.0]], [0.0, 2.0])
    box = PolygonObstacle("box", rectangle_vertices([1.0, 1.0], (0.4, 0.2)), track=tr)
    for t in (0.0, 1.0, 3.5, 9.0):
        m = rm.obstacle_marker(0, "map", 0, box, t, rm.MOVING_COLOUR)
        edges = np.array([[p["x"], p["y"]] for p in m["points"]]).reshape(-1, 2, 2)
        angle = np.degrees(np.interp(t, tr.t, [0.0, 2.0]))
        want = rectangle_vertices([np.interp(t, tr.t, [1.0, 2.0]), 1.0], (0.4, 0.2), angle)
        np.testing.assert_allclose(edges[:, 0], want, rtol=0, atol=1e-12)
        np.testing.assert_allclose(edges[:, 1], np.roll(want, -1, axis=0), rtol=0, atol=1e-12)
