"""``Scene``: everything the planner needs to know about one application, in SI units.

A scene is plain data (robot, limits, workspace, start, a possibly moving goal, obstacles, the path's
segments and weights, the duration bounds); ``scenario.py`` makes one from a TOML file or from the
``scene.json`` that ``wmr-plan run`` writes (``Scene.to_json``).
"""
from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from wmr_pymoo.model.nurbs import repeat_segment_weights
from wmr_pymoo.model.robot import Limits, RobotParams
from wmr_pymoo.validation import (MAX_SPANS, RANGES, fail, require_int, require_number, require_quantity,
                                  require_string)
from wmr_pymoo.world.tracks import ObstacleTrack


#: The straight stretches at the ends (m) and the heading each one needs.
DOCKING_KEYS = {"start_departure": "start_heading", "goal_approach": "goal_heading"}

#: Largest heading error (rad) over a straight stretch (issue 33).
DOCKING_TOLERANCE = 0.05

#: Free control points a straight stretch puts on its heading ray: those of its end span but the end.
DOCKING_POINTS = 3


@dataclass(frozen=True, eq=False)
class Scene:
    """Everything the planner needs to know about one application, in SI units.

    Attributes
    ----------
    workspace : tuple (x_min, x_max, y_min, y_max)
        Box that bounds the path's control points (so, by the convex-hull property, the path), m.
    start, goal : ndarray, shape (2,)
        Start position and goal position at t = 0, m.
    goal_velocity : ndarray, shape (2,)
        The goal moves at this velocity; the robot must reach goal + goal_velocity * T, m/s.
    segments : int
        Number of NURBS segments; each has one duration variable.
    weights : tuple of float
        Control-point weights, ``segments + 3`` of them.
    duration_bounds : tuple (h_min, h_max)
        Bounds of each segment's duration, s.
    start_heading, goal_heading : float or None
        Heading (rad, from the x axis) the robot leaves the start and reaches the goal with; None
        leaves it free.  ``TrajectoryModel`` puts the second and the second-to-last control points
        on the heading rays, so the trajectory meets them exactly.
    start_departure, goal_approach : float or None
        Length (m) of the first / last stretch of the path that runs straight along the start / goal
        heading (which it needs), its heading error within ``DOCKING_TOLERANCE``; None: no such
        stretch.  ``TrajectoryModel`` makes the first / last span straight on the heading ray.
    sampling : {"routes", "corridor", "uniform"}
        The search's initial population unless told otherwise (``WMRProblem.default_sampling``):
        ``"routes"`` (default) along the map's distinct routes, ``"corridor"`` around the straight
        start-goal segment (the shipped paper applications).
    maps : tuple of OccupancyGrid
        The occupancy grids the scenario's ``occupancy_grid`` obstacles came from (their cells are
        already among ``obstacles``): kept for the exports (a ROS 2 bag's ``/map``).
    segments_auto : bool
        True when ``segments`` was chosen from the routes (``path.segments = "auto"``).
    robot_preset : str or None
        The robot preset (``model.robot_presets``) the robot was made from, with any overrides; None
        for a robot given directly.
    duration_bounds_derived : bool
        True when ``duration_bounds`` was derived from the scene (``derived_duration_bounds``: a
        scenario file without ``[timing]``).
    between_samples : {"adaptive", "margin"}
        How the search shows a trajectory collision-free between its samples: ``"adaptive"``
        (default) subdivides the sample intervals where the margin decides, ``"margin"`` keeps the
        coarse margin at every sample (the shipped paper applications, whose results it keeps).
    """

    name: str
    robot: RobotParams
    limits: Limits
    workspace: tuple
    start: np.ndarray
    goal: np.ndarray
    goal_velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    obstacles: tuple = ()
    segments: int = 4
    weights: tuple = repeat_segment_weights(4)
    duration_bounds: tuple = (0.5, 50.0)
    description: str = ""
    source: str = ""
    start_heading: float | None = None
    goal_heading: float | None = None
    start_departure: float | None = None
    goal_approach: float | None = None
    between_samples: str = "adaptive"
    sampling: str = "routes"
    segments_auto: bool = False
    maps: tuple = ()
    robot_preset: str | None = None
    duration_bounds_derived: bool = False

    def __post_init__(self) -> None:
        """Validate a scene however it was made (a scenario file checks the same ranges first)."""
        require_string("name", self.name)
        require_string("description", self.description, allow_empty=True)
        require_string("source", self.source, allow_empty=True)
        if not isinstance(self.robot, RobotParams):
            fail("robot", "expected a RobotParams", self.robot)
        if not isinstance(self.limits, Limits):
            fail("limits", "expected a Limits", self.limits)
        _check_obstacles(self.obstacles)
        tracked = [ob.name for ob in self.obstacles if getattr(ob, "track", None) is not None]
        if getattr(self.robot, "footprint", None) is not None and tracked:
            fail("robot.footprint", FOOTPRINT_WITH_TRACK.format(name=tracked[0]), self.robot.footprint)
        if not isinstance(self.maps, tuple) or not all(hasattr(m, "ros_cells") for m in self.maps):
            fail("maps", "expected a tuple of OccupancyGrid", self.maps)
        ws = _numbers("workspace", self.workspace, 4, "coordinate")
        lo, hi, _ = RANGES["extent"]
        for key, a, b in (("workspace x", ws[0], ws[1]), ("workspace y", ws[2], ws[3])):
            if not lo <= b - a <= hi:
                fail("workspace", f"expected (x_min, x_max, y_min, y_max) with {lo:g} <= {key} extent <= {hi:g} m",
                     self.workspace)
        object.__setattr__(self, "workspace", tuple(ws))
        for key, quantity in (("start", "coordinate"), ("goal", "coordinate"), ("goal_velocity", "velocity")):
            object.__setattr__(self, key, np.array(_numbers(key, getattr(self, key), 2, quantity)))
        segments = require_int("segments", self.segments, 1, MAX_SPANS)
        weights = _numbers("weights", self.weights, segments + 3, "weight")
        object.__setattr__(self, "weights", tuple(weights))
        h = _numbers("duration_bounds", self.duration_bounds, 2, "duration")
        if not h[0] < h[1]:
            fail("duration_bounds", "expected (h_min, h_max) with h_min < h_max (s)", self.duration_bounds)
        object.__setattr__(self, "duration_bounds", tuple(h))
        for key in ("start_heading", "goal_heading"):
            value = getattr(self, key)
            if value is not None:
                require_number(key, value, -2.0 * np.pi, 2.0 * np.pi, "rad")
        for key, heading in DOCKING_KEYS.items():
            value = getattr(self, key)
            if value is None:
                continue
            lo, hi, _ = RANGES["extent"]
            require_number(key, value, lo, hi, "m")
            if getattr(self, heading) is None:
                fail(key, f"needs {heading} (the direction of the straight stretch)", value)
            if key == "goal_approach" and np.any(self.goal_velocity != 0.0):
                fail(key, "needs a goal at rest (goal_velocity = [0, 0])", value)

    def docking(self, which: str) -> float | None:
        """The straight stretch's length (m) at ``which`` end ("start" or "goal"), or None."""
        return getattr(self, "start_departure" if which == "start" else "goal_approach")

    def goal_at(self, T):
        """Goal position at time(s) T, shape (..., 2)."""
        return self.goal + np.asarray(T, dtype=float)[..., None] * self.goal_velocity

    def heading_ray(self, which: str) -> tuple[np.ndarray, float]:
        """The ray on which the heading control point of ``which`` ("start" or "goal") lies: its unit
        direction (along the start heading from the start; against the goal heading from the goal at
        t = 0) and its length inside the workspace box, m."""
        heading = getattr(self, f"{which}_heading")
        sign, p = (1.0, self.start) if which == "start" else (-1.0, self.goal)
        e = sign * np.array([np.cos(heading), np.sin(heading)])
        x0, x1, y0, y1 = self.workspace
        length = np.inf
        for k, (lo, hi) in enumerate(((x0, x1), (y0, y1))):
            if e[k] > 1e-15:
                length = min(length, (hi - p[k]) / e[k])
            elif e[k] < -1e-15:
                length = min(length, (lo - p[k]) / e[k])
        return e, float(max(length, 0.0))

    def to_json(self) -> dict:
        """The ``scene.json`` schema (SI units)."""
        obstacles = []
        for ob in self.obstacles:
            if ob.kind == "circle":
                obstacles.append({"name": ob.name, "kind": "circle", "center": ob.center.tolist(),
                                  "radius": float(ob.radius), "velocity": ob.velocity.tolist()})
            else:
                obstacles.append({"name": ob.name, "kind": "polygon", "vertices": ob.vertices.tolist(),
                                  "velocity": ob.velocity.tolist()})
                if hasattr(ob, "holes"):  # a non-convex or holed polygon: its outline and its convex parts
                    obstacles[-1]["holes"] = [h.tolist() for h in ob.holes]
                    obstacles[-1]["parts"] = [p.tolist() for p in ob.parts]
            if ob.track is not None:  # the samples themselves: the run folder needs no track file
                obstacles[-1]["track"] = ob.track.to_json()
        r = self.robot
        return {"name": self.name,
                "robot": {"preset": self.robot_preset, "mass": r.mass, "wheel_radius": r.wheel_radius,
                          "half_track": r.half_track, "inertia": r.inertia, "tau_max": r.tau_max,
                          "radius": r.radius,
                          # the optional limits only when given: a scene without them writes what it did before
                          **{k: getattr(r, k) for k in ("wheel_speed_max", "motor_no_load_speed")
                             if getattr(r, k) is not None},
                          # the oriented footprint (robot frame, counter-clockwise, m) only when given
                          **({} if getattr(r, "footprint", None) is None
                             else {"footprint": [list(p) for p in r.footprint]})},
                "limits": {"v_max": self.limits.v_max, "a_max": self.limits.a_max, "j_max": self.limits.j_max,
                           **({} if self.limits.omega_max is None else {"omega_max": self.limits.omega_max})},
                "workspace": [float(w) for w in self.workspace],
                "start": self.start.tolist(), "goal": self.goal.tolist(),
                "goal_velocity": self.goal_velocity.tolist(), "obstacles": obstacles,
                "start_heading": _optional_float(self.start_heading),
                "goal_heading": _optional_float(self.goal_heading),
                "start_departure": _optional_float(self.start_departure),
                "goal_approach": _optional_float(self.goal_approach),
                "path": {"segments": int(self.segments), "segments_auto": bool(self.segments_auto),
                         "weights": [float(w) for w in self.weights], "between_samples": self.between_samples,
                         "sampling": self.sampling},
                "timing": {"segment_duration": [float(h) for h in self.duration_bounds],
                           "derived": bool(self.duration_bounds_derived)},
                **({"maps": [m.to_json() for m in self.maps]} if self.maps else {})}


#: ``derived_duration_bounds``: the shortest segment, as a fraction of the straight line's fastest
#: time per segment, and the longest total time, in multiples of that time plus a half turn.
DERIVED_MIN_FRACTION = 0.25
DERIVED_MAX_FACTOR = 6.0


def rest_to_rest_time(distance, v_max: float, a_max: float):
    """Least time (s) to cover ``distance`` (m) from rest to rest with |v| <= v_max, |a| <= a_max.

    Accelerate at a_max, cruise at v_max, brake at a_max (bang-coast-bang): D / v_max + v_max / a_max
    when D >= v_max^2 / a_max, else the triangle 2 sqrt(D / a_max).
    """
    D = np.asarray(distance, dtype=float)
    return np.where(D >= v_max * v_max / a_max, D / v_max + v_max / a_max, 2.0 * np.sqrt(D / a_max))


def straight_line_limits(scene: "Scene") -> tuple[float, float]:
    """The top speed (m/s) and acceleration (m/s^2) of driving straight: v_max, or r wheel_speed_max
    (the wheels' top speed) if less; a_max, or the wheels' straight-line acceleration 2 tau_max / (m r)
    (eq. 20 with omegadot = 0, ``k_linear``) if less."""
    r, lim = scene.robot, scene.limits
    a = min(lim.a_max, r.tau_max / r.k_linear)
    v_top = lim.v_max if r.wheel_speed_max is None else min(lim.v_max, r.wheel_speed_max * r.wheel_radius)
    return v_top, a


def derived_duration_bounds(scene: "Scene") -> tuple[float, float]:
    """Bounds (h_min, h_max) of each of the search's segment durations, s, from the scene alone.

    The search's decision vector holds the ``scene.segments`` durations; their sum is the duration T.
    No trajectory is faster than ``T_line``, the rest-to-rest time along the straight line to the
    goal (``rest_to_rest_time``) at v_max (or at r wheel_speed_max, the wheels' top speed, if less) and at the least of a_max and the wheels' straight-line
    acceleration 2 tau_max / (m r) (eq. 20 with omegadot = 0); to a moving goal, ``T_line`` to where
    the goal is then (a fixed point, iterated).  A turn takes time of its own: ``T_turn``, a half
    turn at rest at the wheels' angular acceleration tau_max / k_angular, 2 sqrt(pi / alpha).

    * h_min = ``DERIVED_MIN_FRACTION`` T_line / S: the fastest straight path is inside the box
      (S h_min <= T_line) with room for segments four times shorter than the average.
    * h_max = ``DERIVED_MAX_FACTOR`` (T_line + T_turn) / S: room for detours and for the slow end of
      the front (the shipped scenes' boxes reach 4-5 times T_line: app2 320 s against 80 s).

    Both are clipped to the accepted range of a duration (``RANGES["duration"]``).
    """
    r, S = scene.robot, scene.segments
    v_top, a = straight_line_limits(scene)
    T = float(rest_to_rest_time(np.linalg.norm(scene.goal - scene.start), v_top, a))
    if np.any(scene.goal_velocity):
        for _ in range(100):  # the goal moves while the robot drives: T = T_line(|goal(T) - start|)
            T_next = float(rest_to_rest_time(np.linalg.norm(scene.goal_at(T) - scene.start), v_top, a))
            if abs(T_next - T) <= 1e-9 * T_next:
                break
            T = T_next
    T_turn = 2.0 * np.sqrt(np.pi / (r.tau_max / r.k_angular))
    lo, hi, _ = RANGES["duration"]
    h_min = float(np.clip(DERIVED_MIN_FRACTION * T / S, lo, hi / 2))
    h_max = float(np.clip(DERIVED_MAX_FACTOR * (T + T_turn) / S, 2 * h_min, hi))
    return h_min, h_max


def _optional_float(value):
    return None if value is None else float(value)


def _numbers(key: str, values, n: int, quantity: str) -> list:
    """``n`` numbers within ``RANGES[quantity]`` as floats; else the one-line ``ValueError``."""
    if isinstance(values, np.ndarray):
        values = values.tolist() if values.ndim == 1 else values
    if not isinstance(values, (list, tuple)) or len(values) != n:
        fail(key, f"expected {n} numbers", values)
    return [require_quantity(f"{key}[{i}]", v, quantity) for i, v in enumerate(values)]


#: Why a scene with an oriented footprint takes no tracked obstacle (the footprint's clearance and NLP
#: rows turn the robot in the obstacle's frame at constant velocity only).
FOOTPRINT_WITH_TRACK = ("an oriented footprint beside an obstacle that follows a track ('{name}') is not "
                        "supported yet: give the robot a disc (no footprint) or the obstacle a velocity")


def _check_obstacles(obstacles) -> None:
    """Obstacles as a tuple with unique names, finite coordinates and velocities in range; linear time."""
    if not isinstance(obstacles, tuple):
        fail("obstacles", "expected a tuple of obstacles", obstacles)
    repeated = [n for n, k in Counter(getattr(o, "name", None) for o in obstacles).items() if k > 1]
    if repeated:
        fail("obstacles", "obstacle names must be unique", repeated[0])
    lo, hi, _ = RANGES["coordinate"]
    vlo, vhi, _ = RANGES["velocity"]
    kinds = [getattr(ob, "kind", None) for ob in obstacles]
    for i, kind in enumerate(kinds):
        if kind not in ("polygon", "circle"):
            fail(f"obstacles[{i}]", "expected a PolygonObstacle or CircleObstacle", obstacles[i])
        if not isinstance(obstacles[i].name, str) or not obstacles[i].name:
            require_string(f"obstacles[{i}].name", obstacles[i].name)
    for i in [i for i, ob in enumerate(obstacles) if getattr(ob, "track", None) is not None]:
        if not isinstance(obstacles[i].track, ObstacleTrack):
            fail(f"obstacles[{i}].track", "expected an ObstacleTrack (world.tracks)", obstacles[i].track)
        if np.any(np.asarray(obstacles[i].velocity, dtype=float) != 0.0):
            fail(f"obstacles[{i}].track", "give either a velocity or a track, not both", obstacles[i].velocity)
    # one array check over all obstacles; the loop below only names the first offender
    points = [_floats(ob.vertices if k == "polygon" else ob.center) for ob, k in zip(obstacles, kinds)]
    vel = [_floats(ob.velocity) for ob in obstacles]
    radii = np.concatenate([_floats(ob.radius) if k == "circle" else np.ones(1) for ob, k in zip(obstacles, kinds)]
                           + [np.zeros(0)])
    rlo, rhi, _ = RANGES["size"]
    P = np.concatenate(points) if points else np.zeros(0)
    Vv = np.concatenate(vel) if vel else np.zeros(0)
    if (np.all(np.isfinite(P) & (lo <= P) & (P <= hi)) and len(Vv) == 2 * len(vel)
            and np.all(np.isfinite(Vv) & (vlo <= Vv) & (Vv <= vhi)) and len(radii) == len(kinds)
            and np.all((rlo <= radii) & (radii <= rhi))):
        return
    for i, (ob, kind) in enumerate(zip(obstacles, kinds)):
        key = f"obstacles[{i}].{'vertices' if kind == 'polygon' else 'center'}"
        if not np.all(np.isfinite(points[i]) & (lo <= points[i]) & (points[i] <= hi)):
            fail(key, f"expected finite coordinates in [{lo:g}, {hi:g}] m", points[i])
        v = vel[i]
        if v.shape != (2,) or not np.all(np.isfinite(v) & (vlo <= v) & (v <= vhi)):
            fail(f"obstacles[{i}].velocity", f"expected 2 numbers in [{vlo:g}, {vhi:g}] m/s", v)
        if kind == "circle":
            require_quantity(f"obstacles[{i}].radius", ob.radius, "size")


def _floats(value) -> np.ndarray:
    """``value`` as a flat float array; NaN (refused by the range checks) if it is not numbers."""
    try:
        return np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        return np.full(1, np.nan)
