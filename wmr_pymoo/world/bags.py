"""Obstacle tracks recorded in ROS 2 bags (``track = "run.bag"``, ``track_topic = "/people/0/pose"``):
the only module of ``world`` that imports ``rosbags`` (the ``ros`` extra; ``output/rosbag.py`` writes
bags, this module reads them).

The topic is a stream of ``geometry_msgs/msg/PoseStamped``: each message one sample, its time the
header stamp minus the first message's (so the track starts at t = 0), its position the pose's x
and y (m: ROS's unit, whatever the scenario's ``length_unit``), its heading the yaw of the pose's
quaternion (``yaw``).  Samples are taken in the order of their stamps as recorded; the checks of
``tracks.check_track`` name the message (row k: the k-th message of the topic).
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from wmr_pymoo.extras import require_extra
from wmr_pymoo.world.tracks import ObstacleTrack, TrackError, check_track

#: The message type of a track topic.
POSE_TYPE = "geometry_msgs/msg/PoseStamped"


def yaw(qx, qy, qz, qw):
    """Heading (rad, in (-pi, pi]) of unit quaternions about the z axis: atan2(2 (w z + x y), 1 - 2 (y^2 + z^2))."""
    return np.arctan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))


def read_bag_track(path, topic: str, where: str | None = None) -> ObstacleTrack:
    """The track of the ``PoseStamped`` messages on ``topic`` in the bag ``path`` (a bag folder, or
    its ``.mcap``/``.db3`` file); ``TrackError`` in one line naming the bag and the topic otherwise."""
    require_extra("rosbags", "an obstacle track from a ROS 2 bag")
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    path = Path(path)
    where = f"{path} topic {topic}" if where is None else where
    if not path.exists():
        raise TrackError(f"{where}: no such bag")
    folder = path.parent if path.is_file() else path
    try:
        with AnyReader([folder], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
            topics = {c.topic: c.msgtype for c in reader.connections}
            if topic not in topics:
                raise TrackError(f"{where}: the bag has no such topic (topics: {', '.join(sorted(topics)) or 'none'})")
            if topics[topic] != POSE_TYPE:
                raise TrackError(f"{where}: expected {POSE_TYPE} messages, the topic has {topics[topic]}")
            rows = []
            for connection, _, raw in reader.messages([c for c in reader.connections if c.topic == topic]):
                msg = reader.deserialize(raw, connection.msgtype)
                p, q, s = msg.pose.position, msg.pose.orientation, msg.header.stamp
                rows.append((int(s.sec) * 10**9 + int(s.nanosec), p.x, p.y, q.x, q.y, q.z, q.w))
    except TrackError:
        raise
    except Exception as exc:  # rosbags' own errors (not a bag, unreadable storage, ...): one line
        raise TrackError(f"{where}: cannot read the bag: {type(exc).__name__}: {exc}") from None
    if not rows:
        raise TrackError(f"{where}: the topic has no messages")
    ns = np.array([r[0] for r in rows], dtype=np.int64)
    t = (ns - ns[0]).astype(float) * 1e-9  # exact differences in ns first, then seconds
    values = np.array([r[1:] for r in rows], dtype=float)
    heading = yaw(*values[:, 2:].T)
    check_track(t, values[:, :2], heading, where, columns=("header.stamp", "pose.position.x", "pose.position.y",
                                                           "pose.orientation"))
    return ObstacleTrack(t, values[:, :2], heading, where)
