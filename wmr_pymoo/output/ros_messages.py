"""ROS 2 messages of one trajectory, as plain data: dicts whose keys are the fields of the standard
message definitions (``builtin_interfaces/msg/Time`` is ``sec`` + ``nanosec``), in their order.

No ROS package is imported here: the dicts are what ``set_message_fields`` of a ROS 2 node, or
``wmr_pymoo.output.rosbag.to_message`` with the ``rosbags`` type store, turns into messages.

Time.  A plan's times are seconds from the start of the motion; a message's stamp is
``start + t`` in integer nanoseconds (``stamp_ns``), ``t`` rounded to the nearest nanosecond, and
``time_msg`` splits it into ``sec`` and ``nanosec`` by integer division, so ``0 <= nanosec < 10**9``
always (a fraction of 0.9999999996 s carries into ``sec``).  The values of a message are the
trajectory's at exactly the stamped time (``stamped_samples``), so a reader that takes the time from
the stamp gets the same state to the last bit.

Frames: poses in the frame the user names (``map`` by default), twists in the body frame
``base_link`` (x forward, z up).  SI units throughout, floats at full precision.
"""
from __future__ import annotations

from decimal import Decimal, InvalidOperation
import math
import re

import numpy as np

from wmr_pymoo.validation import plain

#: Nanoseconds per second.
NS = 10**9
#: The latest stamp ``builtin_interfaces/msg/Time`` holds: its ``sec`` is an int32.
MAX_STAMP_NS = (2**31 - 1) * NS + NS - 1
#: The body frame of the twists and of the odometry's child frame.
BODY_FRAME = "base_link"
#: Names of the wheel joints in ``sensor_msgs/msg/JointState`` (right, left).
WHEEL_JOINTS = ("wheel_right_joint", "wheel_left_joint")

_FRAME = re.compile(r"^[A-Za-z0-9_][A-Za-z0-9_./-]*$")


def parse_start_time(value, option: str = "--start-time") -> int:
    """A start time in seconds (a number, or its decimal text, read exactly) as integer nanoseconds,
    rounded to the nearest; ``ValueError`` naming ``option`` unless it is in [0, 2^31) s."""
    if isinstance(value, bool):
        raise ValueError(f"{option}: expected seconds (a number >= 0), got {plain(value)}")
    try:
        seconds = Decimal(str(value).strip()) if isinstance(value, str) else Decimal(value)
    except (InvalidOperation, TypeError, ValueError):
        raise ValueError(f"{option}: expected seconds (a number >= 0), got {plain(value)}") from None
    if not seconds.is_finite() or not 0 <= seconds < 2**31:
        raise ValueError(f"{option}: expected seconds in [0, 2147483648) (builtin_interfaces/Time's sec is an "
                         f"int32), got {plain(value)}")
    return int((seconds * NS).to_integral_value())  # ROUND_HALF_EVEN: to the nearest nanosecond


def check_frame(frame, option: str = "--frame") -> str:
    """``frame`` if it is a ROS frame name (letters, digits, ``_``, ``.``, ``/``, ``-``; not starting
    with ``/``, ``.`` or ``-``); else ``ValueError`` naming ``option``."""
    if not isinstance(frame, str) or not _FRAME.match(frame):
        raise ValueError(f"{option}: expected a frame name such as map or odom (letters, digits, _ . / -), "
                         f"got {plain(frame)}")
    return frame


def stamp_ns(t, start_ns: int = 0) -> np.ndarray:
    """``start_ns + round(t * 1e9)``: the stamps (int64 ns) of times ``t`` (s, >= 0) after ``start_ns``."""
    return int(start_ns) + np.rint(np.asarray(t, dtype=float) * NS).astype(np.int64)


def time_msg(ns) -> dict:
    """``builtin_interfaces/msg/Time`` of a stamp in integer nanoseconds: ``nanosec`` in [0, 10^9)."""
    sec, nanosec = divmod(int(ns), NS)
    return {"sec": sec, "nanosec": nanosec}


def header(ns, frame: str) -> dict:
    """``std_msgs/msg/Header``."""
    return {"stamp": time_msg(ns), "frame_id": frame}


def vector3(x: float = 0.0, y: float = 0.0, z: float = 0.0) -> dict:
    return {"x": float(x), "y": float(y), "z": float(z)}


def pose(x: float, y: float, theta: float) -> dict:
    """``geometry_msgs/msg/Pose`` of a planar pose (m, rad): the heading as a quaternion about z."""
    half = 0.5 * float(theta)
    return {"position": vector3(x, y),
            "orientation": {"x": 0.0, "y": 0.0, "z": math.sin(half), "w": math.cos(half)}}


def twist(v: float, omega: float) -> dict:
    """``geometry_msgs/msg/Twist`` of a differential drive in its body frame: linear.x = v (m/s),
    angular.z = omega (rad/s), the rest zero."""
    return {"linear": vector3(v), "angular": vector3(0.0, 0.0, omega)}


def stamped_samples(trajectory, t: np.ndarray, start_ns: int = 0):
    """The stamps of sample times ``t`` (s) and the trajectory at exactly those stamps.

    Returns ``(ns, samples)``: ``ns`` int64 (n,) from ``stamp_ns`` with repeated stamps dropped,
    ``samples`` the ``TrajectorySamples`` at ``(ns - start_ns) / 1e9`` s (clipped to [0, T] by the
    trajectory)."""
    rel = np.unique(stamp_ns(t))
    return rel + int(start_ns), trajectory(rel / NS)


def pose_stamped(ns, frame: str, x, y, theta) -> dict:
    """``geometry_msgs/msg/PoseStamped``."""
    return {"header": header(ns, frame), "pose": pose(x, y, theta)}


def twist_stamped(ns, v, omega, frame: str = BODY_FRAME) -> dict:
    """``geometry_msgs/msg/TwistStamped`` in the body frame."""
    return {"header": header(ns, frame), "twist": twist(v, omega)}


def path_msg(ns: np.ndarray, s, frame: str, start_ns: int) -> dict:
    """``nav_msgs/msg/Path`` stamped ``start_ns``: one ``PoseStamped`` per sample."""
    return {"header": header(start_ns, frame),
            "poses": [pose_stamped(ns[k], frame, s.x[k], s.y[k], s.theta[k]) for k in range(len(ns))]}


def odometry(ns, frame: str, x, y, theta, v, omega) -> dict:
    """``nav_msgs/msg/Odometry``: the pose in ``frame``, the twist in ``base_link``; covariances zero
    (a plan is exact)."""
    zeros = [0.0] * 36
    return {"header": header(ns, frame), "child_frame_id": BODY_FRAME,
            "pose": {"pose": pose(x, y, theta), "covariance": zeros},
            "twist": {"twist": twist(v, omega), "covariance": list(zeros)}}


def joint_state(ns, omega_right, omega_left, tau_right, tau_left) -> dict:
    """``sensor_msgs/msg/JointState`` of the two wheels: velocity in rad/s, effort the wheel torques
    in N m, no position (the plan does not track wheel angles)."""
    return {"header": header(ns, BODY_FRAME), "name": list(WHEEL_JOINTS), "position": [],
            "velocity": [float(omega_right), float(omega_left)], "effort": [float(tau_right), float(tau_left)]}


def ros_documents(trajectory, t: np.ndarray, frame: str = "map", start_ns: int = 0) -> list:
    """The messages of the YAML/JSON export, as ``[(type, message), ...]``: the ``nav_msgs/msg/Path``
    first, then one ``geometry_msgs/msg/TwistStamped`` per sample, at the same stamps as the poses."""
    ns, s = stamped_samples(trajectory, t, start_ns)
    docs = [("nav_msgs/msg/Path", path_msg(ns, s, frame, start_ns))]
    docs += [("geometry_msgs/msg/TwistStamped", twist_stamped(ns[k], s.v[k], s.omega[k])) for k in range(len(ns))]
    return docs


# --- visualization_msgs: the robot's footprint and the obstacles -------------------------------------
#: Marker types and actions (visualization_msgs/msg/Marker's constants).
ARROW, CYLINDER, LINE_STRIP, LINE_LIST, ADD = 0, 3, 4, 5, 0
#: Colours (r, g, b, a), exact in float32 so that they round-trip through a bag unchanged.
ROBOT_COLOUR, OBSTACLE_COLOUR, MOVING_COLOUR = (0.25, 0.5, 1.0, 0.75), (0.5, 0.5, 0.5, 1.0), (1.0, 0.25, 0.25, 1.0)
#: Line width of the obstacles' outlines and height of the footprint's disc, m.
LINE_WIDTH, DISC_HEIGHT = 0.03125, 0.0625


def marker(ns, frame: str, namespace: str, ident: int, kind: int, pose_: dict, scale, colour, points=()) -> dict:
    """``visualization_msgs/msg/Marker`` (every field of the Humble/Jazzy definition), added, forever."""
    r, g, b, a = colour
    return {"header": header(ns, frame), "ns": namespace, "id": int(ident), "type": int(kind), "action": ADD,
            "pose": pose_, "scale": vector3(*scale), "color": {"r": r, "g": g, "b": b, "a": a},
            "lifetime": {"sec": 0, "nanosec": 0}, "frame_locked": False,
            "points": [vector3(px, py) for px, py in points], "colors": [],
            "texture_resource": "", "texture": {"header": header(0, ""), "format": "", "data": []},
            "uv_coordinates": [], "text": "", "mesh_resource": "", "mesh_file": {"filename": "", "data": []},
            "mesh_use_embedded_materials": False}


def footprint_markers(ns, frame: str, x, y, theta, radius: float, footprint=None) -> dict:
    """``visualization_msgs/msg/MarkerArray`` of the robot at a pose: its disc footprint (a cylinder
    of diameter 2 radius), or with ``footprint`` (a polygon (F, 2) in the robot's frame, m) its
    outline as a closed ``LINE_STRIP`` in the pose's frame (so the marker's orientation turns it with
    the heading), and an arrow along its heading, one radius long."""
    p = pose(x, y, theta)
    if footprint is None:
        body = marker(ns, frame, "footprint", 0, CYLINDER, p, (2 * radius, 2 * radius, DISC_HEIGHT), ROBOT_COLOUR)
    else:
        ring = [(float(a), float(b)) for a, b in footprint]
        body = marker(ns, frame, "footprint", 0, LINE_STRIP, p, (LINE_WIDTH, 0.0, 0.0), ROBOT_COLOUR,
                      points=ring + ring[:1])
    return {"markers": [body,
                        marker(ns, frame, "heading", 0, ARROW, p, (radius, 0.25 * radius, 0.25 * radius),
                               ROBOT_COLOUR)]}


def obstacle_marker(ns, frame: str, ident: int, obstacle, t: float, colour) -> dict:
    """One obstacle at time ``t`` (s from the start of the motion): a disc as a cylinder, a polygon
    (with its holes) as the ``LINE_LIST`` of its outline's edges, in ``frame``."""
    offset = obstacle.displacement(t)
    if obstacle.kind == "circle":
        c = obstacle.center + offset
        d = 2 * float(obstacle.radius)
        return marker(ns, frame, "obstacles", ident, CYLINDER, pose(c[0], c[1], 0.0), (d, d, DISC_HEIGHT), colour)
    points = []
    for ring in (obstacle.vertices, *getattr(obstacle, "holes", ())):
        ring = obstacle.place(np.asarray(ring, dtype=float), t)  # displaced, and turned if it turns
        for a, b in zip(ring, np.roll(ring, -1, axis=0)):
            points += [a, b]
    return marker(ns, frame, "obstacles", ident, LINE_LIST, pose(0.0, 0.0, 0.0), (LINE_WIDTH, 0.0, 0.0), colour,
                  points)


def obstacle_markers(ns, frame: str, obstacles, t: float, moving: bool) -> dict:
    """``visualization_msgs/msg/MarkerArray`` of the scene's obstacles that move (``moving``) or
    stand still, at time ``t``; a marker's id is the obstacle's index in the scene."""
    colour = MOVING_COLOUR if moving else OBSTACLE_COLOUR
    return {"markers": [obstacle_marker(ns, frame, i, ob, t, colour) for i, ob in enumerate(obstacles)
                        if ob.moving == moving]}


def occupancy_grid(ns, frame: str, grid) -> dict:
    """``nav_msgs/msg/OccupancyGrid`` of a scene's map (``world.maps.OccupancyGrid``): cells row-major
    from the lowest row, 100 occupied, 0 free, -1 unknown; the origin the lower-left cell's corner.
    ``data`` is an int8 array (a list in JSON terms)."""
    rows, cols = grid.occupied.shape
    x, y, yaw = grid.origin
    return {"header": header(ns, frame),
            "info": {"map_load_time": time_msg(ns), "resolution": float(grid.resolution), "width": int(cols),
                     "height": int(rows), "origin": pose(x, y, yaw)},
            "data": grid.ros_cells()}
