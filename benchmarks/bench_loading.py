"""Time to load a scenario file with many obstacles (``load_scenario``: parse, validate, build the Scene).

Usage: python benchmarks/bench_loading.py [--obstacles 1000,5000,20000] [--repeats 3] [--json FILE]

Writes a scenario of N circles of radius 1 cm on a 0.5 m grid (no two alike, none on the start or
the goal) and reports the median over repeats of the load time, and the time per obstacle: a
linear loader keeps the time per obstacle flat as N grows.  The machine is shared: compare the
figures of one run only.
"""
from __future__ import annotations

import argparse
import json
from pathlib import Path
import statistics
import tempfile
import time

from wmr_pymoo.world.scenario import load_scenario


def scenario_text(n: int) -> str:
    """A valid scenario with ``n`` circles in a square workspace of side 0.5 m * ceil(sqrt(n)) + 2 m."""
    side = int(n ** 0.5) + 1
    size = 0.5 * side + 2.0
    lines = ['name = "many"', 'length_unit = "m"', "start = [0.1, 0.1]", f"goal = [{size - 0.1}, {size - 0.1}]",
             "[workspace]", f"x = [0.0, {size}]", f"y = [0.0, {size}]",
             "[limits]", "v_max = 0.5", "a_max = 0.5", "j_max = 1.0",
             "[timing]", "segment_duration = [0.5, 20.0]"]
    for k in range(n):
        i, j = divmod(k, side)
        lines += ["[[obstacles]]", f'name = "c{k}"', 'kind = "circle"',
                  f"center = [{1.0 + 0.5 * i}, {1.0 + 0.5 * j}]", "radius = 0.01"]
    return "\n".join(lines) + "\n"


def measure(n: int, repeats: int) -> dict:
    with tempfile.TemporaryDirectory() as tmp:
        path = Path(tmp) / f"many_{n}.toml"
        path.write_text(scenario_text(n))
        times = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            scene = load_scenario(path)
            times.append(time.perf_counter() - t0)
        assert len(scene.obstacles) == n
    t = statistics.median(times)
    return {"obstacles": n, "seconds": t, "us_per_obstacle": 1e6 * t / n}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--obstacles", default="1000,5000,20000")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--json", default=None, help="also write the rows to this JSON file")
    args = ap.parse_args()
    rows = [measure(int(n), args.repeats) for n in args.obstacles.split(",")]
    for r in rows:
        print(f"{r['obstacles']:>7d} obstacles: {r['seconds']:.3f} s ({r['us_per_obstacle']:.1f} us per obstacle)")
    if args.json:
        Path(args.json).write_text(json.dumps(rows, indent=1) + "\n")


if __name__ == "__main__":
    main()
