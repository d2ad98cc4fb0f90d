"""Generated scenes: a seeded field of many small fixed obstacles in a shipped scene's workspace.

The speed benchmarks (``benchmarks/bench_scaling.py``) time the clearance against 10 to 1,000
obstacles with it, and the tests check the many-obstacle code paths (the grid broadphase, the
``"worst"`` clearance layout) on it.
"""
from __future__ import annotations

import dataclasses

import numpy as np

from wmr_pymoo.world.geometry import CircleObstacle, PolygonObstacle, rectangle_vertices
from wmr_pymoo.world.scene import Scene


def obstacle_field(base: Scene, n_obstacles: int, seed: int = 0, size=(0.3, 0.6), keep_clear: float = 1.0) -> Scene:
    """``base`` with its obstacles replaced by ``n_obstacles`` squares and discs on a jittered grid.

    The workspace is cut into a grid of at least ``n_obstacles`` cells of about the workspace's
    aspect ratio; the cells are visited in a random order and each gets one obstacle at its centre
    moved by up to 20 % of the cell in x and y, alternately a square of side ``U[size]`` rotated by
    ``U[0, 90)`` degrees and a disc of that diameter (at most 0.4 of the cell's smaller side).
    Cells whose obstacle would come within ``keep_clear`` m plus 0.6 m of the start or the goal
    stay empty.

    Parameters
    ----------
    base : Scene
        Robot, limits, workspace, start and goal are kept (app3 in the benchmarks).
    n_obstacles : int
    seed : int
        Seed of the ``numpy.random.default_rng`` that places and sizes the obstacles.
    size : (float, float)
        Range of the side (diameter) of the obstacles, m.
    keep_clear : float
        Distance kept free around the start and the goal, m, beyond 0.6 m.

    Returns
    -------
    Scene
        Named ``"generated-<n_obstacles>"``.

    Raises
    ------
    RuntimeError
        If fewer than ``n_obstacles`` cells are far enough from the start and the goal.
    """
    x0, x1, y0, y1 = (float(v) for v in base.workspace)
    rng = np.random.default_rng(seed)
    nx = int(np.ceil(np.sqrt(n_obstacles * (x1 - x0) / (y1 - y0)))) + 1
    ny = int(np.ceil(n_obstacles / nx)) + 2
    gx, gy = (x1 - x0) / nx, (y1 - y0) / ny
    cells = [(i, j) for i in range(nx) for j in range(ny)]
    rng.shuffle(cells)
    obs = []
    for i, j in cells:
        if len(obs) == n_obstacles:
            break
        c = np.array([x0 + (i + 0.5) * gx, y0 + (j + 0.5) * gy]) + rng.uniform(-0.2, 0.2, 2) * [gx, gy]
        if min(np.linalg.norm(c - base.start), np.linalg.norm(c - base.goal)) < keep_clear + 0.6:
            continue
        s = float(min(rng.uniform(*size), 0.4 * min(gx, gy)))
        if len(obs) % 2:
            obs.append(CircleObstacle(f"disc {len(obs)}", c, s / 2))
        else:
            obs.append(PolygonObstacle(f"block {len(obs)}", rectangle_vertices(c, (s, s), rng.uniform(0, 90))))
    if len(obs) < n_obstacles:
        raise RuntimeError(f"could place only {len(obs)} of {n_obstacles} obstacles")
    return dataclasses.replace(base, name=f"generated-{n_obstacles}", obstacles=tuple(obs))
