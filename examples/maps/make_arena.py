"""SLAM-like occupancy grids (ROS map_server PGM + YAML) and their scenario files, deterministic from a seed.

Two maps, drawn the way a robot's SLAM draws a room (issue 32):

* ``arena``: 400 x 400 cells of 5 cm (20 m x 20 m): an outer wall and three inner walls with doors,
  every wall a band of 2 cells whose centre line wanders by a smoothed random walk of up to 2 cells
  (the jitter of scan matching), stretches of the walls left unknown (grey: a scan that never saw
  them), round pillars rasterized (a cell is occupied when its centre is inside the disc), a few
  specks of noise (single occupied or unknown cells), and an unknown band round the room;
* ``warehouse``: 2,000 x 2,000 cells of 5 cm (100 m x 100 m): an outer wall, nine rows of shelves
  (racks 1.2 m deep with 3 m aisles and cross aisles), a grid of round pillars, the same noise.

Occupied cells are black (0), free white (254), unknown grey (205), as map_server's maps.  The robot
is the TurtleBot3 Burger preset (wheel radius 0.033 m, half track 0.08 m, footprint radius 0.105 m,
v_max 0.22 m/s), with several start/goal pairs per map, one scenario file each
(``<map>_<k>.toml``), none with ``[timing]`` (derived from the scene).

Usage::

    python examples/maps/make_arena.py                     # the arena, into examples/maps/
    python examples/maps/make_arena.py --map warehouse --out /tmp/maps
"""
from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np

RES = 0.05  # m per cell
FREE, UNKNOWN, OCCUPIED = 254, 205, 0

#: Start/goal pairs per map (m, in the map's frame), chosen in free space.
PAIRS = {
    "arena": [((2.0, 2.0), (17.5, 17.0)), ((2.0, 17.0), (16.5, 3.0)), ((9.0, 3.0), (10.5, 16.5))],
    "warehouse": [((4.0, 4.0), (95.0, 94.0)), ((4.0, 50.0), (96.0, 48.5)), ((50.5, 3.0), (49.0, 96.5))],
}


def jitter(rng, n: int, amplitude: float = 2.0) -> np.ndarray:
    """A smoothed random walk of n values within +-amplitude (cells): the wandering of a SLAM wall."""
    walk = np.cumsum(rng.normal(0.0, 0.35, n))
    walk = np.convolve(walk, np.ones(9) / 9.0, mode="same")
    walk -= np.linspace(walk[0], walk[-1], n)  # ends on the straight line
    return np.clip(walk, -amplitude, amplitude)


def draw_wall(img, rng, a, b, thickness: int = 2, gaps=(), unknown_frac: float = 0.08):
    """A jagged wall from a to b (cells, (col, row)): a band of ``thickness`` cells round a centre line
    displaced by ``jitter``; ``gaps`` (fractions (f0, f1) along the wall) are left as they are (doors);
    about ``unknown_frac`` of the wall's length is drawn unknown (stretches the scan missed)."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    length = float(np.hypot(*(b - a)))
    n = max(2, int(2 * length))
    s = np.linspace(0.0, 1.0, n)
    normal = np.array([-(b - a)[1], (b - a)[0]]) / max(length, 1e-9)
    pts = a + s[:, None] * (b - a) + jitter(rng, n)[:, None] * normal
    shade = np.full(n, OCCUPIED)
    k = 0
    while k < n:  # unknown stretches of 4-20 half-cells
        if rng.random() < unknown_frac / 10.0:
            m = int(rng.integers(4, 20))
            shade[k:k + m] = UNKNOWN
            k += m
        k += 1
    rows, cols = img.shape
    lo, hi = -(thickness // 2), thickness - thickness // 2
    for (c, r), f, sh in zip(pts, s, shade):
        if any(g0 <= f <= g1 for g0, g1 in gaps):
            continue
        c, r = int(round(c)), int(round(r))
        r0, r1, c0, c1 = max(r + lo, 0), min(r + hi, rows), max(c + lo, 0), min(c + hi, cols)
        block = img[r0:r1, c0:c1]
        img[r0:r1, c0:c1] = np.where(block == OCCUPIED, OCCUPIED, sh)


def draw_disc(img, centre, radius):
    """A round pillar: the cells whose centre is within ``radius`` (m) of ``centre`` (m, map frame)."""
    rows, cols = img.shape
    cx, cy = centre
    c0, c1 = int((cx - radius) / RES) - 1, int((cx + radius) / RES) + 2
    r_lo, r_hi = int((cy - radius) / RES) - 1, int((cy + radius) / RES) + 2
    for j in range(max(c0, 0), min(c1, cols)):
        for i in range(max(r_lo, 0), min(r_hi, rows)):
            x, y = (j + 0.5) * RES, (i + 0.5) * RES  # i counts from the bottom
            if (x - cx) ** 2 + (y - cy) ** 2 <= radius ** 2:
                img[rows - 1 - i, j] = OCCUPIED


def m2c(x, y, rows):
    """A point of the map frame (m) as (col, row) of the image (row 0 at the top)."""
    return (x / RES, rows - y / RES)


def specks(img, rng, n: int, free_only=True):
    """n single cells of noise, half occupied, half unknown, on free cells away from the start/goals."""
    rows, cols = img.shape
    for _ in range(n):
        r, c = int(rng.integers(0, rows)), int(rng.integers(0, cols))
        if img[r, c] == FREE:
            img[r, c] = OCCUPIED if rng.random() < 0.5 else UNKNOWN


def clear_around(img, points, radius=0.6):
    """Free discs round the start and goal points (the robot stood there while mapping)."""
    rows, cols = img.shape
    for x, y in points:
        c, r = x / RES, rows - y / RES
        k = int(radius / RES) + 1
        for i in range(int(r) - k, int(r) + k + 1):
            for j in range(int(c) - k, int(c) + k + 1):
                if 0 <= i < rows and 0 <= j < cols and ((j + 0.5 - c) ** 2 + (i + 0.5 - r) ** 2) * RES ** 2 <= radius ** 2:
                    img[i, j] = FREE


def arena(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n = 400
    img = np.full((n, n), UNKNOWN, dtype=np.uint8)
    b = 12  # cells of unknown outside the outer wall
    img[b:n - b, b:n - b] = FREE
    corners = [m2c(x, y, n) for x, y in ((0.7, 0.7), (19.3, 0.7), (19.3, 19.3), (0.7, 19.3))]
    for k in range(4):
        draw_wall(img, rng, corners[k], corners[(k + 1) % 4])
    # inner walls with doors (fractions along the wall)
    draw_wall(img, rng, m2c(6.0, 0.7, n), m2c(6.0, 13.0, n), gaps=[(0.35, 0.45), (0.8, 0.88)])
    draw_wall(img, rng, m2c(6.0, 13.0, n), m2c(14.0, 13.0, n), gaps=[(0.55, 0.66)])
    draw_wall(img, rng, m2c(13.0, 19.3, n), m2c(13.0, 16.0, n), gaps=[])
    draw_wall(img, rng, m2c(12.0, 0.7, n), m2c(12.0, 8.0, n), gaps=[(0.6, 0.75)])
    draw_wall(img, rng, m2c(12.0, 8.0, n), m2c(19.3, 8.0, n), gaps=[(0.3, 0.42)])
    for _ in range(14):  # round pillars
        draw_disc(img, (float(rng.uniform(1.5, 18.5)), float(rng.uniform(1.5, 18.5))), float(rng.uniform(0.12, 0.35)))
    specks(img, rng, 60)
    clear_around(img, [p for pair in PAIRS["arena"] for p in pair])
    return img


def warehouse(seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    n = 2000
    img = np.full((n, n), UNKNOWN, dtype=np.uint8)
    b = 12
    img[b:n - b, b:n - b] = FREE
    corners = [m2c(x, y, n) for x, y in ((0.7, 0.7), (99.3, 0.7), (99.3, 99.3), (0.7, 99.3))]
    for k in range(4):
        draw_wall(img, rng, corners[k], corners[(k + 1) % 4])
    # shelves: rows of racks 1.2 m deep, 3 m aisles; each rack row cut by cross aisles of 3 m
    for y0 in np.arange(10.0, 90.0, 4.2):
        for x0 in np.arange(8.0, 92.0, 15.0):
            x1 = x0 + 12.0
            r0, r1 = int(n - (y0 + 1.2) / RES), int(n - y0 / RES)
            c0, c1 = int(x0 / RES), int(x1 / RES)
            img[r0:r1, c0:c1] = OCCUPIED
            for edge_r in (r0, r1 - 1):  # noisy rack faces: cells flipped along the long edges
                flip = rng.random(c1 - c0) < 0.15
                img[edge_r + (1 if edge_r == r0 else -1), c0:c1][flip] = OCCUPIED
    for x in np.arange(5.0, 100.0, 10.0):  # pillars in the cross aisles
        for y in np.arange(6.0, 100.0, 21.0):
            draw_disc(img, (x + 1.5, y), 0.3)
    specks(img, rng, 1500)
    clear_around(img, [p for pair in PAIRS["warehouse"] for p in pair])
    return img


SCENARIO = """# {title} (generated by make_arena.py, seed {seed}): a TurtleBot3 Burger from {start} to {goal}.
name = "{name}"
description = "SLAM-like {what}, pair {k}"
length_unit = "m"
start = [{start[0]}, {start[1]}]
goal = [{goal[0]}, {goal[1]}]

[workspace]
x = [{x0}, {x1}]
y = [{y0}, {y1}]

[robot]
preset = "turtlebot3_burger"

[[obstacles]]
name = "{map}"
kind = "occupancy_grid"
file = "{map}.yaml"
"""


def write(name: str, img: np.ndarray, out: Path, seed: int) -> list:
    out.mkdir(parents=True, exist_ok=True)
    rows, cols = img.shape
    with open(out / f"{name}.pgm", "wb") as f:
        f.write(f"P5\n# {name}, {RES} m per cell, seed {seed}\n{cols} {rows}\n255\n".encode())
        f.write(img.tobytes())
    (out / f"{name}.yaml").write_text(f"image: {name}.pgm\nresolution: {RES}\norigin: [0.0, 0.0, 0.0]\n"
                                      "negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    size = cols * RES
    files = []
    for k, (s, g) in enumerate(PAIRS[name], start=1):
        path = out / f"{name}_{k}.toml"
        path.write_text(SCENARIO.format(title=f"{name}, {cols} x {rows} cells of {RES} m", seed=seed, start=s, goal=g,
                                        name=f"{name}_{k}", what=name, k=k, x0=0.7, x1=size - 0.7, y0=0.7,
                                        y1=rows * RES - 0.7, map=name))
        files.append(path)
    return files


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--map", choices=("arena", "warehouse"), default="arena")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--out", default=str(Path(__file__).resolve().parent))
    args = ap.parse_args(argv)
    img = (arena if args.map == "arena" else warehouse)(args.seed)
    for f in write(args.map, img, Path(args.out), args.seed):
        print(f)


if __name__ == "__main__":
    main()
