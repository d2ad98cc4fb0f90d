"""Flats with a door of little spare (issue 32 item 6's generality test): ``examples/maps/make_small_flat.py``'s
flat with the living room / kitchen door narrowed to 30 cm and 35 cm (4.5 and 7 cm to spare per side for
the TurtleBot3 Burger's 0.105 m footprint), and two scenes each (start-goal pairs through the door).

Usage::

    python benchmarks/make_tight_doors.py /tmp/doors
    python benchmarks/bench_sdf.py --maps-dir /tmp/doors --scenes door30_1,door30_2,door35_1,door35_2 --runs cold ...
"""
import sys
from pathlib import Path
import numpy as np
RES, SIZE, BORDER = 0.05, (8.0, 6.0), 0.25
def walls(width):
    return [(0.0, 8.0, 0.0, 0.1), (0.0, 8.0, 5.9, 6.0), (0.0, 0.1, 0.0, 6.0), (7.9, 8.0, 0.0, 6.0),
            (2.95, 3.05, 0.0, 1.0), (2.95, 3.05, 1.8, 4.0), (2.95, 3.05, 4.8, 6.0), (0.0, 3.0, 2.95, 3.05),
            (3.0, 5.5, 2.45, 2.55), (5.5 + width, 8.0, 2.45, 2.55), (5.0, 6.0, 4.0, 4.8), (6.5, 7.9, 0.1, 0.7)]
out = Path(sys.argv[1]); out.mkdir(parents=True, exist_ok=True)
for width in (0.30, 0.35):
    tag = f"door{int(round(width*100))}"
    nx, ny = int(round((SIZE[0] + 2 * BORDER) / RES)), int(round((SIZE[1] + 2 * BORDER) / RES))
    img = np.full((ny, nx), 205, dtype=np.uint8); b = int(round(BORDER / RES)); img[b:ny - b, b:nx - b] = 254
    for x0, x1, y0, y1 in walls(width):
        c0, c1 = b + int(round(x0 / RES)), b + int(round(x1 / RES)); r0, r1 = ny - b - int(round(y1 / RES)), ny - b - int(round(y0 / RES))
        img[r0:r1, c0:c1] = 0
    (out / f"{tag}.pgm").write_bytes(f"P5\n{nx} {ny}\n255\n".encode() + img.tobytes())
    (out / f"{tag}.yaml").write_text(f"image: {tag}.pgm\nresolution: {RES}\norigin: [{-BORDER}, {-BORDER}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    for k, (start, goal) in enumerate((((4.0, 4.0), (5.2, 1.2)), ((6.5, 3.5), (4.5, 1.5))), 1):
        (out / f"{tag}_{k}.toml").write_text(f'''name = "{tag}_{k}"
description = "small flat, a {width*100:.0f} cm door, TurtleBot3 Burger (R 0.105 m: {(width/2-0.105)*100:.1f} cm to spare per side)"
length_unit = "m"
start = [{start[0]}, {start[1]}]
goal = [{goal[0]}, {goal[1]}]

[workspace]
x = [0.1, 7.9]
y = [0.1, 5.9]

[robot]
preset = "turtlebot3_burger"

[[obstacles]]
name = "flat"
kind = "occupancy_grid"
file = "{tag}.yaml"
''')
