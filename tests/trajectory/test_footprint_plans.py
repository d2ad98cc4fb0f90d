"""The issue-33 case for oriented footprints (slow lane): a 0.6 x 0.3 m robot through a 0.4 m corridor,
narrower than its circumscribed disc (0.671 m across) but wider than the robot, searched and refined
with the suite's light settings (14 s); the target at the default settings on seeds 1-3 is measured by
benchmarks/bench_footprint.py (84-175 members, every one verified, 0.05 m least exact clearance)."""
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.model.footprint import place
from wmr_pymoo.planner import plan, verify
from wmr_pymoo.trajectory.verification import margins
from wmr_pymoo.world.geometry import footprint_polygon_distance
from wmr_pymoo.world.scenario import load_scenario

SCENE = Path(__file__).resolve().parents[2] / "examples" / "scenes" / "rectangular_corridor.toml"


@pytest.mark.slow
def test_a_rectangular_robot_passes_a_corridor_its_disc_cannot(small_refine, compiled):  # compiled: 10 % less CPU
    scene = load_scenario(SCENE)
    assert 2 * scene.robot.radius > 0.4 > 0.3  # the disc cannot pass, the rectangle can (lengthwise)
    res = plan(scene, seed=1, pop_size=40, n_gen=40, refine_options=small_refine)
    assert res.feasible and len(res.trajectories) > 10
    assert all(t.x is None for t in res.trajectories)  # the refinement's (its NLP's exact vertex rows)
    for tr in res.trajectories:
        assert verify(tr)["feasible"]
        # the exact oriented footprint (fcl, every wall) clears on the dense re-check's grid
        assert min(v["clearance"] for k, v in margins(tr).items() if k.startswith("clearance")) >= 0.0
    # an independent check of the fastest: its corners at 20,001 times, the planar polygon distance
    tr = res.trajectories[int(np.argmin(res.F[:, 0]))]
    s = tr.sample(n=20001)
    P, th = np.column_stack([s.x, s.y]), s.theta
    for ob in scene.obstacles:
        assert footprint_polygon_distance(np.array(scene.robot.footprint), P, th, ob.vertices).min() > 0.0
    inside = (s.x > 2.4) & (s.x < 3.6)  # within the wall's 1.2 m
    assert inside.any() and np.all(np.abs(s.y[inside] - 1.5) < 0.05)  # through the corridor's middle 0.1 m
    corners = place(scene.robot.footprint, P[inside], th[inside])
    assert np.all(np.abs(corners[..., 1] - 1.5) < 0.2)  # lengthwise: every corner inside the 0.4 m corridor
