"""Flats with a door of little spare (issue 32 item 6's generality test): ``examples/maps/make_small_flat.py``'s
flat with the living room / kitchen door narrowed to 30 cm and 35 cm (4.5 and 7 cm to spare per side for
the TurtleBot3 Burger's 0.105 m footprint), and two scenes each (start-goal pairs through the door).

Usage::

    python benchmarks/make_tight_doors.py /tmp/doors
    python benchmarks/bench_sdf.py --maps-dir /tmp/doors --scenes door30_1,door30_2,door35_1,door35_2 --runs cold ...
"""
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "examples" / "maps"))
from make_small_flat import image, walls, write_map  # noqa: E402  (the flat, its raster and map files)

SCENE = '''name = "{name}"
description = "small flat, a {cm:.0f} cm door, TurtleBot3 Burger (R 0.105 m: {spare:.1f} cm to spare per side)"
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
'''

out = Path(sys.argv[1]); out.mkdir(parents=True, exist_ok=True)
for width in (0.30, 0.35):
    tag = f"door{int(round(width*100))}"
    write_map(out, tag, image(walls(width)))
    for k, (start, goal) in enumerate((((4.0, 4.0), (5.2, 1.2)), ((6.5, 3.5), (4.5, 1.5))), 1):
        (out / f"{tag}_{k}.toml").write_text(SCENE.format(name=f"{tag}_{k}", cm=width * 100,
                                                         spare=(width / 2 - 0.105) * 100, start=start, goal=goal,
                                                         tag=tag))
