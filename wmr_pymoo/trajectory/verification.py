"""The dense re-check: every trajectory the planner writes, and every member of the refined front,
is judged against the limits themselves on a grid ``VERIFY_FACTOR`` times denser than its model's."""
from __future__ import annotations

from functools import lru_cache

import numpy as np

from wmr_pymoo.trajectory.model import Trajectory, TrajectoryModel


#: ``verification_model`` samples every span this many times more densely than the model it checks.
VERIFY_FACTOR = 20


@lru_cache(maxsize=8)
def verification_model(model: "TrajectoryModel", factor: int = VERIFY_FACTOR) -> "TrajectoryModel":
    """The model of the dense re-check of ``model``'s trajectories: the limits themselves (no margin) on
    a grid ``factor`` times denser than ``model``'s (every span sampled at both ends), the clearance
    with the between-samples margin.  ``verify`` judges with it every trajectory the planner writes,
    and the refinement the members of its front (``refine.sweep._Refiner.exported_front``).  Built
    once per model (the members of a front share theirs): built anew for every trajectory, a check
    cost 3-4 times as much (``benchmarks/verify_cost.py``).  A map's cells are judged exactly
    (``exact_geometry``: the distance to the occupied squares, never the search's distance field)."""
    spans = model.curve.n_spans
    return TrajectoryModel(model.scene, n_samples=model.m * spans * factor, limit_margin=0.0,
                           clearance=model.clearance_layout, spans=(spans, model.curve.weights), exact_geometry=True,
                           map_fields=getattr(model, "map_fields", None))


def verify(trajectory: "Trajectory", factor: int = VERIFY_FACTOR) -> dict:
    """Re-check a trajectory against the limits themselves on a grid ``factor`` times denser than its
    model's (every span sampled at both ends), the clearance with the between-samples margin
    (``verification_model``): the number of samples, whether every constraint holds, and each
    constraint's value (<= 0: holds); where the workspace's edge is a wall, ``workspace`` judges the
    footprint inside the box on that grid.  Every trajectory the planner writes has passed it."""
    dense = verification_model(trajectory.model, factor)
    G = dense.evaluate_law(trajectory.control_points, trajectory.law).G[0]
    return {"n_samples": int(dense.m * dense.curve.n_spans), "feasible": bool(np.all(G <= 0)),
            "constraints": dict(zip(dense.constraint_names, map(float, G)))}


def margins(trajectory: "Trajectory", factor: int = VERIFY_FACTOR) -> dict:
    """The physical margins of a trajectory on the dense re-check's grid: for each limit its peak, the
    limit and the margin (limit - peak; negative: exceeded) in the limit's unit, and for each
    clearance constraint the least clearance (m; negative: overlap) and the time it occurs (s).

    The graded constraint values of ``verify`` (the log of the worst ratio to the limit, the
    clearance scaled to the floor) say whether a limit holds; these say by how much, in m/s, m/s^2,
    m/s^3, N·m and m.  Keys as ``constraint_names``: ``speed``, ``acceleration``, ``jerk``,
    ``torque``, then ``clearance:NAME`` per obstacle (or ``clearance``, the nearest obstacle), and
    ``workspace`` where the workspace's edge is a wall: the least gap (m; negative: the footprint
    crossed the edge) between the footprint and the edge, and its time.
    """
    dense = verification_model(trajectory.model, factor)
    scene = trajectory.model.scene
    t = np.linspace(0.0, trajectory.T, int(dense.m * dense.curve.n_spans))
    s = trajectory(t)
    limits, robot = scene.limits, scene.robot
    out = {}
    for key, peak, limit, unit in (("speed", s.v.max(), limits.v_max, "m/s"),
                                   ("acceleration", s.acc.max(), limits.a_max, "m/s^2"),
                                   ("jerk", s.jerk.max(), limits.j_max, "m/s^3"),
                                   ("torque", max(np.abs(s.tau_r).max(), np.abs(s.tau_l).max()), robot.tau_max, "N m")):
        out[key] = {"peak": float(peak), "limit": float(limit), "margin": float(limit - peak), "unit": unit}
    names = [n for n in dense.constraint_names if n.startswith("clearance")]
    if names == ["clearance"] or not names:
        c = s.clearance[None].T if names else np.zeros((t.size, 0))
    else:
        c = dense.clearance.clearance(np.column_stack([s.x, s.y]), t,
                                      headings=s.theta if dense.footprint is not None else None)
    for j, name in enumerate(names):
        k = int(np.argmin(c[:, j]))
        out[name] = {"clearance": float(c[k, j]), "t": float(t[k]), "unit": "m"}
    if dense.walls:
        gap = dense.wall_gap(np.column_stack([s.x, s.y]))
        k = int(np.argmin(gap))
        out["workspace"] = {"gap": float(gap[k]), "t": float(t[k]), "unit": "m"}
    return out
