"""Generated obstacle fields: seeded, the requested count, inside the workspace, clear of start and goal."""
import numpy as np
import pytest

from wmr_pymoo.world.generate import obstacle_field
from wmr_pymoo.world.scenario import load_scenario


@pytest.mark.parametrize("n", [10, 100, 1000])
def test_field_is_seeded_and_keeps_start_and_goal_clear(n):
    base = load_scenario("app3")
    field = obstacle_field(base, n, seed=2)
    again = obstacle_field(base, n, seed=2)
    assert field.name == f"generated-{n}" and len(field.obstacles) == n
    assert [o.name for o in field.obstacles] == [o.name for o in again.obstacles]
    assert all(np.array_equal(o.centroid, p.centroid) for o, p in zip(field.obstacles, again.obstacles))
    assert sum(o.kind == "circle" for o in field.obstacles) == n // 2  # alternately squares and discs
    x0, x1, y0, y1 = base.workspace
    for ob in field.obstacles:
        c = ob.centroid
        assert x0 <= c[0] <= x1 and y0 <= c[1] <= y1
        # every centre is at least keep_clear + 0.6 m from start and goal, and no obstacle exceeds 0.6 m
        assert min(np.linalg.norm(c - base.start), np.linalg.norm(c - base.goal)) >= 1.6
        assert ob.bounding_radius <= 0.3 * np.sqrt(2) + 1e-12
    assert field.robot is base.robot and np.array_equal(field.start, base.start)


def test_too_many_obstacles_for_the_free_cells():
    base = load_scenario("app1")  # a 1 m x 1 m workspace: every cell is within 1.6 m of start or goal
    with pytest.raises(RuntimeError, match="could place only"):
        obstacle_field(base, 20)
