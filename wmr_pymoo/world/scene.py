"""``Scene``: everything the planner needs to know about one application, in SI units.

A scene is plain data (robot, limits, workspace, start, a possibly moving goal, obstacles, the path's
segments and weights, the duration bounds); ``scenario.py`` makes one from a TOML file or from the
``scene.json`` that ``wmr-plan run`` writes (``Scene.to_json``).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from wmr_pymoo.model.nurbs import repeat_segment_weights
from wmr_pymoo.model.robot import Limits, RobotParams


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
    sampling : {"routes", "corridor", "uniform"}
        The search's initial population unless told otherwise (``WMRProblem.default_sampling``):
        ``"routes"`` (default) along the map's distinct routes, ``"corridor"`` around the straight
        start-goal segment (the shipped paper applications).
    segments_auto : bool
        True when ``segments`` was chosen from the routes (``path.segments = "auto"``).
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
    between_samples: str = "adaptive"
    sampling: str = "routes"
    segments_auto: bool = False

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
        r = self.robot
        return {"name": self.name,
                "robot": {"mass": r.mass, "wheel_radius": r.wheel_radius, "half_track": r.half_track,
                          "inertia": r.inertia, "tau_max": r.tau_max, "radius": r.radius},
                "limits": {"v_max": self.limits.v_max, "a_max": self.limits.a_max, "j_max": self.limits.j_max},
                "start": self.start.tolist(), "goal": self.goal.tolist(),
                "goal_velocity": self.goal_velocity.tolist(), "obstacles": obstacles,
                "start_heading": _optional_float(self.start_heading),
                "goal_heading": _optional_float(self.goal_heading),
                "path": {"segments": int(self.segments), "segments_auto": bool(self.segments_auto),
                         "weights": [float(w) for w in self.weights], "between_samples": self.between_samples,
                         "sampling": self.sampling}}


def _optional_float(value):
    return None if value is None else float(value)
