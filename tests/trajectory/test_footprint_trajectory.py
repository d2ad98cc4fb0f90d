"""The oriented footprint along a trajectory (issue 33 item 3): the heading it turns with, the
between-samples margin of its corners, and the NLP's clearance rows against the exact distance."""
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.model.footprint import place
from wmr_pymoo.refine.nlp.formulation import footprint_rows
from wmr_pymoo.trajectory.model import Trajectory, TrajectoryModel, turn_bounds
from wmr_pymoo.world.geometry import (CircleObstacle, PolygonObstacle, footprint_disc_distance,
                                      footprint_polygon_distance, rectangle_vertices)
from wmr_pymoo.world.scenario import load_scenario, scene_from_json

SCENE = Path(__file__).resolve().parents[2] / "examples" / "scenes" / "rectangular_corridor.toml"


@pytest.fixture(scope="module")
def scene():
    return load_scenario(SCENE)


def _gentle(model, T=40.0):
    """A slow S-shaped path through the corridor scene's free control points (no headings)."""
    sc = model.scene
    S = sc.segments
    u = np.linspace(0.0, 1.0, S + 3)[1:-1]
    pts = sc.start + u[:, None] * (sc.goal - sc.start) + np.column_stack([np.zeros(S + 1), 0.3 * np.sin(2 * np.pi * u)])
    X = np.concatenate([pts.ravel(), np.full(S, T / S)])
    return X


def test_the_heading_at_rest_is_the_path_tangent_at_the_start(scene):
    sc = replace(scene, start_heading=None, goal_heading=None)
    model = TrajectoryModel(sc)
    X = _gentle(model)
    tr = Trajectory(model, X)
    s = tr(0.0)
    assert s.v[0] == pytest.approx(0.0, abs=1e-12)  # at rest ...
    V = tr.control_points
    # ... the heading is still defined: a clamped NURBS leaves V_0 along V_1 - V_0 (dC/du, not zero)
    assert s.theta[0] == pytest.approx(np.arctan2(*(V[1] - V[0])[::-1]), abs=1e-12)
    end = tr(tr.T)
    assert end.theta[0] == pytest.approx(np.arctan2(*(V[-1] - V[-2])[::-1]), abs=1e-12)


def test_turn_margin_adds_rho_times_the_heading_change_bound(scene):
    model = TrajectoryModel(scene)
    disc = TrajectoryModel(replace(scene, robot=replace(scene.robot, footprint=None)))
    rho, alpha, cap = turn_bounds(scene.robot, scene.limits)
    r = scene.robot
    assert rho == pytest.approx(np.hypot(0.3, 0.15)) and cap == np.inf  # no omega_max, no wheel_speed_max
    assert alpha == pytest.approx(r.tau_max * 2 * r.half_track / (r.wheel_radius * r.inertia))  # eq. 20
    m = model.m
    h = np.array([[2.0, 2.0, 2.0, 2.0]])
    v = np.full((1, 4, m), 0.5)
    w = np.zeros((1, 4, m))
    w[0, 1, 3] = 0.7  # one sample turning at 0.7 rad/s: its two intervals and their neighbouring samples
    base, _ = model.clearance_margin(h, v, w)
    base0, _ = disc.clearance_margin(h, v)
    dt = 2.0 / (m - 1)
    extra = base - base0
    assert extra[0, 1, 3] == pytest.approx(rho * (0.5 * dt * 0.7 + alpha * dt * dt / 8))
    assert extra[0, 0, 5] == pytest.approx(rho * alpha * dt * dt / 8)  # not turning: the angular acceleration term


def test_the_margin_bounds_every_corner_between_the_samples(scene):
    model = TrajectoryModel(replace(scene, start_heading=None, goal_heading=None), n_samples=40)
    X = _gentle(model)
    b = model.sample(X[None])
    assert np.all(model.evaluate(X[None]).G[0, :4] <= 0)  # the limits the bound rests on hold
    base, _ = model.clearance_margin(b.h, b.kin.v, b.kin.omega)
    tr = Trajectory(model, X)
    t_s, base = b.t.reshape(-1), base.reshape(-1)
    dense = tr.sample(np.linspace(0.0, tr.T, 20001))
    nearest = np.argmin(np.abs(dense.t[:, None] - t_s[None]), axis=1)  # within dt/2 of sample j
    s = tr.sample(t_s)
    at_sample = place(scene.robot.footprint, np.column_stack([s.x, s.y])[nearest], s.theta[nearest])
    now = place(scene.robot.footprint, np.column_stack([dense.x, dense.y]), dense.theta)
    moved = np.linalg.norm(now - at_sample, axis=-1).max(axis=1)  # the farthest corner, m
    assert np.all(moved <= base[nearest] + 1e-12)
    # and the bound is not vacuous: the corners' motion uses a fair part of it somewhere (alpha_max's
    # term, tau_max / k_angular = 9.3 rad/s^2 here, is what makes it loose)
    assert np.max(moved / base[nearest]) > 0.1


def test_nlp_rows_equal_the_exact_distance_apart_and_are_exact_for_discs():
    from wmr_pymoo.model.robot import Limits, RobotParams
    box = rectangle_vertices([0.05, 0.0], [0.6, 0.3])  # off-centre: the origin behind the middle
    robot = RobotParams(radius=0.4, footprint=box)
    tri = np.array([[0.0, 1.0], [0.5, 1.2], [0.1, 1.6]])
    obstacles = [PolygonObstacle("tri", tri), CircleObstacle("disc", np.array([-1.0, 0.5]), 0.2)]
    rng = np.random.default_rng(7)
    n_apart = 0
    for _ in range(40):
        p, th = rng.uniform(-1.0, 1.0, 2), rng.uniform(-np.pi, np.pi)
        x1, y1 = 0.7 * np.cos(th), 0.7 * np.sin(th)  # a path tangent of any length along the heading
        # no margins (dt = 0, reach = 0, extra = 0): the rows are the distances themselves
        rows = [float(r) for r in footprint_rows(robot, Limits(1.0, 1.0, 1.0), obstacles, p[0], p[1], x1, y1, 0.0,
                                                 0.0, 0.0, 0.0, [0.0, 0.0, 0.0])]
        poly, disc = rows[:len(box) + len(tri)], rows[-1]
        exact_p = footprint_polygon_distance(box, p[None], np.array([th]), tri)[0]
        exact_d = footprint_disc_distance(box, p[None], np.array([th]), np.array([[-1.0, 0.5]]), 0.2)[0]
        assert disc == pytest.approx(exact_d, abs=1e-6)  # exact apart and on overlap
        if exact_p > 1e-3:
            n_apart += 1
            assert min(poly) == pytest.approx(exact_p, abs=1e-6)
        else:  # on overlap some vertex row goes negative, unless the two cross vertex-free
            assert min(poly) <= 1e-6 or exact_p > -0.1
    assert n_apart > 20


def test_scene_json_round_trip_keeps_the_footprint(scene, tmp_path):
    data = json.loads(json.dumps(scene.to_json()))
    assert data["robot"]["footprint"] == [[-0.3, -0.15], [0.3, -0.15], [0.3, 0.15], [-0.3, 0.15]]
    back = scene_from_json(data)
    assert back.robot == scene.robot and back.robot.footprint == scene.robot.footprint
    disc = replace(scene, robot=replace(scene.robot, footprint=None))
    assert "footprint" not in disc.to_json()["robot"]  # a disc scene writes what it did before
