"""A plan as a ROS 2 bag (``wmr-plan export RUN --format rosbag2``), written with ``rosbags``: the
only module that imports it (the ``ros`` extra; no ROS installation needed).

The bag holds one trajectory sampled at the export rate (``robot_formats.sample_times``: t = 0,
1/rate, 2/rate, ... and T last), stamped ``start + t`` (``ros_messages``: integer nanoseconds; every
message's record time equals its header stamp):

=====================  ===============================  ==========================================
topic                  type                             messages
=====================  ===============================  ==========================================
``/plan``              ``nav_msgs/msg/Path``            1, at the start: every sample's pose
``/map``               ``nav_msgs/msg/OccupancyGrid``   1 per map of the scene, at the start
``/cmd_vel``           ``geometry_msgs/msg/TwistStamped``  one per sample (body frame ``base_link``)
``/odom``              ``nav_msgs/msg/Odometry``        one per sample (pose in FRAME, twist in base_link)
``/joint_states``      ``sensor_msgs/msg/JointState``   one per sample: wheel speeds (rad/s), torques (N m)
``/footprint``         ``visualization_msgs/msg/MarkerArray``  one per sample: the robot's disc and heading
``/obstacles/static``  ``visualization_msgs/msg/MarkerArray``  1, at the start, if an obstacle stands still
``/obstacles/moving``  ``visualization_msgs/msg/MarkerArray``  one per sample, if an obstacle moves
=====================  ===============================  ==========================================

``/plan``, ``/map`` and ``/obstacles/static`` are offered latched (``LATCHED``).  The message
definitions are ROS 2 Humble's (``rosbags.typesys.Stores.ROS2_HUMBLE``); the types
above serialize to the same bytes with Jazzy's (the tests check both).  The folder is written as
a whole or not at all (``rundir.RunFolder``: staging folder, then a swap); an existing folder
is replaced only if it is a bag (holds ``metadata.yaml``), anything else is refused first.
"""
from __future__ import annotations

import dataclasses
import os
from pathlib import Path

import numpy as np
from rosbags.interfaces import Nodetype, Qos, QosDurability, QosHistory, QosLiveliness, QosReliability, QosTime
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from wmr_pymoo.output import ros_messages as rm
from wmr_pymoo.output.rundir import run_folder
from wmr_pymoo.validation import plain

#: The storage plugins of ``--storage``; MCAP is the default (Foxglove opens it as it is).
STORAGES = {"mcap": StoragePlugin.MCAP, "sqlite3": StoragePlugin.SQLITE3}
#: What a bag folder holds, by name pattern, and the file that makes a folder a bag.
BAG_OWNS, BAG_MARKER = ("metadata.yaml", "*.mcap", "*.db3", "*.db3-shm", "*.db3-wal"), "metadata.yaml"
#: The rosbag2 metadata version written (read by Iron, Jazzy and later; rosbags writes 8 or 9).
BAG_VERSION = 8
#: The message definitions the bag carries.
STORE = Stores.ROS2_HUMBLE

#: The topics published once, at the start: offered "latched" (reliable, transient local, depth 1), as
#: map_server offers /map, so that ``ros2 bag play`` hands them to subscribers that join later.
LATCHED = ("/plan", "/map", "/obstacles/static")
_LATCHED_QOS = Qos(QosHistory.KEEP_LAST, 1, QosReliability.RELIABLE, QosDurability.TRANSIENT_LOCAL, QosTime(0, 0),
                   QosTime(0, 0), QosLiveliness.AUTOMATIC, QosTime(0, 0), False)

_INT_RANGE = {"int8": (-2**7, 2**7 - 1), "uint8": (0, 2**8 - 1), "int16": (-2**15, 2**15 - 1),
              "uint16": (0, 2**16 - 1), "int32": (-2**31, 2**31 - 1), "uint32": (0, 2**32 - 1),
              "int64": (-2**63, 2**63 - 1), "uint64": (0, 2**64 - 1), "byte": (0, 255), "char": (0, 255)}
_FLOATS = ("float32", "float64")


def typestore(store: Stores = STORE):
    """The ``rosbags`` type store of a ROS 2 distribution's standard messages."""
    return get_typestore(store)


def to_message(store, typename: str, data: dict):
    """The ``rosbags`` message of type ``typename`` from plain data, checked strictly: exactly the
    fields of the definition (no more, none missing), integers in their type's range, floats as
    floats.  ``ValueError`` naming the field otherwise."""
    return _named(store, typename, data, typename)


def _named(store, typename, data, where):
    fields = store.fielddefs[typename][1]
    names = [name for name, _ in fields]
    if not isinstance(data, dict) or list(data) != names:
        got = list(data) if isinstance(data, dict) else type(data).__name__
        raise ValueError(f"{where}: expected the fields {names} of {typename}, got {got}")
    return store.types[typename](**{name: _value(store, desc, data[name], f"{where}.{name}") for name, desc in fields})


def _value(store, desc, value, where):
    kind, rest = desc
    if kind == Nodetype.NAME:
        return _named(store, rest, value, where)
    if kind == Nodetype.BASE:
        return _base(rest[0], value, where)
    (sub_kind, sub), n = rest
    if isinstance(value, np.ndarray) and sub_kind == Nodetype.BASE and sub[0] in _INT_RANGE:
        lo, hi = _INT_RANGE[sub[0]]  # a large integer array (a map's cells): checked at once
        if value.ndim != 1 or value.dtype.kind not in "iu" or (value.size and not lo <= value.min() <= value.max() <= hi):
            raise ValueError(f"{where}: expected a 1-d array of integers in [{lo}, {hi}] ({sub[0]})")
        if kind == Nodetype.ARRAY and value.size != n:
            raise ValueError(f"{where}: expected {n} values, got {value.size}")
        return value.astype(_dtype(sub[0]))
    if not isinstance(value, (list, tuple)) or (kind == Nodetype.ARRAY and len(value) != n):
        raise ValueError(f"{where}: expected a list{f' of {n}' if kind == Nodetype.ARRAY else ''}, got {plain(value)}")
    if sub_kind == Nodetype.BASE and sub[0] != "string":
        items = [_base(sub[0], v, f"{where}[{i}]") for i, v in enumerate(value)]
        return np.array(items, dtype=_dtype(sub[0]))
    return [_value(store, (sub_kind, sub), v, f"{where}[{i}]") for i, v in enumerate(value)]


def _dtype(name: str):
    return {"byte": np.uint8, "char": np.uint8, "bool": np.bool_}.get(name, getattr(np, name, None))


def _base(name, value, where):
    if name == "string":
        if not isinstance(value, str):
            raise ValueError(f"{where}: expected a string, got {plain(value)}")
        return value
    if name == "bool":
        if not isinstance(value, bool):
            raise ValueError(f"{where}: expected true or false, got {plain(value)}")
        return value
    if name in _FLOATS:
        if not isinstance(value, float):
            raise ValueError(f"{where}: expected a float ({name}), got {plain(value)}")
        return value
    lo, hi = _INT_RANGE[name]
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not lo <= value <= hi:
        raise ValueError(f"{where}: expected an integer in [{lo}, {hi}] ({name}), got {plain(value)}")
    return int(value)


def from_message(store, msg):
    """Plain data of a ``rosbags`` message (the inverse of ``to_message``): dicts of the definition's
    fields (its constants left out), lists, Python numbers."""
    if dataclasses.is_dataclass(msg):
        return {name: from_message(store, getattr(msg, name)) for name, _ in store.fielddefs[msg.__msgtype__][1]}
    if isinstance(msg, np.ndarray):
        return msg.tolist()
    if isinstance(msg, (list, tuple)):
        return [from_message(store, v) for v in msg]
    if isinstance(msg, np.generic):
        return msg.item()
    return msg


def bag_messages(trajectory, t: np.ndarray, frame: str, start_ns: int):
    """The bag's messages in time order, as ``(topic, type, stamp_ns, message data)``."""
    scene = trajectory.model.scene
    ns, s = rm.stamped_samples(trajectory, t, start_ns)
    right, left = trajectory.wheel_speeds(s.t)
    obstacles = scene.obstacles
    moving = any(ob.moving for ob in obstacles)
    yield "/plan", "nav_msgs/msg/Path", start_ns, rm.path_msg(ns, s, frame, start_ns)
    for grid in scene.maps:
        yield "/map", "nav_msgs/msg/OccupancyGrid", start_ns, rm.occupancy_grid(start_ns, frame, grid)
    if any(not ob.moving for ob in obstacles):
        yield ("/obstacles/static", "visualization_msgs/msg/MarkerArray", start_ns,
               rm.obstacle_markers(start_ns, frame, obstacles, 0.0, moving=False))
    for k in range(len(ns)):
        n = int(ns[k])
        yield "/cmd_vel", "geometry_msgs/msg/TwistStamped", n, rm.twist_stamped(n, s.v[k], s.omega[k])
        yield "/odom", "nav_msgs/msg/Odometry", n, rm.odometry(n, frame, s.x[k], s.y[k], s.theta[k], s.v[k], s.omega[k])
        yield "/joint_states", "sensor_msgs/msg/JointState", n, rm.joint_state(n, right[k], left[k], s.tau_r[k], s.tau_l[k])
        yield ("/footprint", "visualization_msgs/msg/MarkerArray", n,
               rm.footprint_markers(n, frame, s.x[k], s.y[k], s.theta[k], scene.robot.radius,
                                    getattr(scene.robot, "footprint", None)))
        if moving:
            yield ("/obstacles/moving", "visualization_msgs/msg/MarkerArray", n,
                   rm.obstacle_markers(n, frame, obstacles, float(s.t[k]), moving=True))


def check_bag_output(path) -> None:
    """Refuse (``ValueError`` naming ``--output``) a bag folder that cannot be written: a file, or a
    folder that is not empty and not a bag."""
    from wmr_pymoo.output.rundir import RunFolder
    RunFolder(path, BAG_OWNS, BAG_MARKER, "--output").check()


def write_bag(trajectory, path, t: np.ndarray, frame: str = "map", start_ns: int = 0, storage: str = "mcap",
              custom: dict | None = None) -> Path:
    """Write the bag folder ``path`` (replacing a bag there as a whole); return ``path``.

    Parameters
    ----------
    trajectory : Trajectory
    path : str or Path
        The bag folder; its storage file is ``NAME.mcap`` or ``NAME.db3`` inside it.
    t : ndarray, shape (n,)
        Sample times, s from the start of the motion (``robot_formats.sample_times``).
    frame : str
        The fixed frame of the poses, markers and the plan.
    start_ns : int
        The stamp of t = 0, ns.
    storage : {"mcap", "sqlite3"}
    custom : dict of str -> str, optional
        The metadata's ``custom_data``.
    """
    store = typestore()
    with run_folder(path, BAG_OWNS, BAG_MARKER, "--output") as folder:
        with folder.transaction() as staging:
            inner = staging / folder.real.name
            writer = Writer(inner, version=BAG_VERSION, storage_plugin=STORAGES[storage])
            for key, value in (custom or {}).items():
                writer.set_custom_data(key, value)
            connections = {}
            with writer:
                for topic, msgtype, n, data in bag_messages(trajectory, t, frame, start_ns):
                    if topic not in connections:
                        qos = (_LATCHED_QOS,) if topic in LATCHED else ()
                        connections[topic] = writer.add_connection(topic, msgtype, typestore=store,
                                                                   offered_qos_profiles=qos)
                    writer.write(connections[topic], n, store.serialize_cdr(to_message(store, msgtype, data), msgtype))
            for name in os.listdir(inner):
                os.replace(inner / name, staging / name)
            inner.rmdir()
    return Path(path)
