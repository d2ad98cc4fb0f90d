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

    def goal_at(self, T):
        """Goal position at time(s) T, shape (..., 2)."""
        return self.goal + np.asarray(T, dtype=float)[..., None] * self.goal_velocity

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
        r = self.robot
        return {"name": self.name,
                "robot": {"mass": r.mass, "wheel_radius": r.wheel_radius, "half_track": r.half_track,
                          "inertia": r.inertia, "tau_max": r.tau_max, "radius": r.radius},
                "limits": {"v_max": self.limits.v_max, "a_max": self.limits.a_max, "j_max": self.limits.j_max},
                "start": self.start.tolist(), "goal": self.goal.tolist(),
                "goal_velocity": self.goal_velocity.tolist(), "obstacles": obstacles}
