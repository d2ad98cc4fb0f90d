"""A room whose walls are the workspace's edge, planned (issue 32, item 4):
``examples/scenes/room_partition.toml``, a TurtleBot3 Waffle Pi (R = 0.22 m) beside a partition that
leaves 0.30 m to the bottom wall, start and goal 0.30 m above that wall.  The way under the partition
would put the footprint at least 0.14 m through the wall (the centre at most 0.30 - R = 0.08 m above
it); ``benchmarks/bench_walls.py`` plans the same scene at the default settings, with the edge a wall
and open (where the footprint does go through it).  Here a small search and refinement (the default
run takes about 110 s under the suite's uncompiled derivatives)."""
from pathlib import Path

import numpy as np
import pytest

from wmr_pymoo.planner import plan, verify

ROOT = Path(__file__).resolve().parent.parent
ROOM = ROOT / "examples" / "scenes" / "room_partition.toml"
R = 0.22


@pytest.mark.slow  # a planning run
def test_the_room_plans_round_the_partition_with_every_footprint_inside_the_walls(small_refine):
    r = plan(ROOM, seed=1, pop_size=40, n_gen=30, refine_options=small_refine)
    assert r.feasible and r.problem.scene.walls and r.problem.scene.robot.radius == R
    assert r.problem.constraint_names[-1] == "workspace"
    info = r.summary["stages"]["refine"]
    # the straight-line start runs under the partition: its result comes too near the wall, the NLP
    # is made again with the walls' rows
    assert info["wall_rerun"] and info["nlp_walls"] == ["x_min", "x_max", "y_min", "y_max"]
    least = np.inf
    for tr in r.trajectories:
        xy = tr.derivative(0)(np.linspace(0.0, tr.T, 4000))  # the centre: sample(n=4000)'s x, y
        gap = tr.model.wall_gap(xy)
        least = min(least, float(gap.min()))
        over = xy[np.abs(xy[:, 0] - 2.0) <= 0.05, 1]  # where the centre passes the partition's width
        assert over.size and over.min() > 2.2  # round its top, not under it
        assert verify(tr)["constraints"]["workspace"] <= 0.0
    # the ends lie 0.30 - R = 0.08 m from the bottom wall, so no member's least gap exceeds that
    assert 0.0 <= least <= 0.30 - R + 1e-12
    margin = r.summary["best"]["margins"]["workspace"]
    assert 0.0 <= margin["gap"] <= 0.30 - R + 1e-12 and margin["unit"] == "m"
